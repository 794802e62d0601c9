// Saving the time offsets to seed the next run (docs/NODE.md): the current offset of every input
// (time_offset + its online estimate) as a YAML parameter file, `time_offset_seeds: {input: offset [s]}`,
// which the next run loads over its configuration (rosparam load, dkff_replay --config).
#pragma once

#include <string>

#include "dkff_localization/ros/localizer_core.h"

namespace dkff_localization {

// Reading the seeds back: applyTimeOffsetSeeds (parameters.h), called by loadLocalizerParams.

/// The seeds file text: every input's current offset [s], with its standard deviation and whether it was
/// estimated in a comment. stamp_s: the time the offsets refer to (in the header comment).
std::string timeOffsetSeedsYaml(const LocalizerCore& core, double stamp_s);

/// Writes timeOffsetSeedsYaml to `path` (through a temporary file and a rename, so a reader never sees half
/// a file). False with `error` set when it cannot be written.
bool writeTimeOffsetSeeds(const LocalizerCore& core, const std::string& path, double stamp_s,
                          std::string* error);

}  // namespace dkff_localization
