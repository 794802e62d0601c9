// /diagnostics content: one status per input (rate, stamp lag, rejections, exclusion) and one for the filter.
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include <cstddef>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

/// Status of input `input` at time now_s [s]: WARN when no message arrived in the diagnostics window or the
/// local filter is excluded by fault detection, else OK.
void fillInputDiagnostics(const LocalizerCore& core, std::size_t input, double now_s,
                          diagnostic_updater::DiagnosticStatusWrapper& stat);

/// Status of the fused estimate: WARN before initialization, else OK with the position and its stddev.
void fillFilterDiagnostics(const LocalizerCore& core, double now_s, diagnostic_updater::DiagnosticStatusWrapper& stat);

}  // namespace dkff_localization
