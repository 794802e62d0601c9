#include "dkff_localization/ros/diagnostics.h"

#include <cmath>

#include "dkff_localization/ros/input_registry.h"

namespace dkff_localization {

void fillInputDiagnostics(const LocalizerCore& core, std::size_t input, double now_s,
                          diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const InputParams& p = core.params().inputs.at(input);
  const InputStats& s = core.inputStats(input);
  const core::LocalFilterStats& f = core.filterStats(input);
  const double window_s = core.params().diagnostics_window_s;
  std::size_t recent = 0;
  for (double t : s.receive_times_s) recent += (t >= now_s - window_s && t <= now_s) ? 1 : 0;
  const double rate_hz = static_cast<double>(recent) / window_s;

  if (recent == 0) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no messages in the last " +
                                                              std::to_string(window_s) + " s");
  } else if (f.excluded) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "excluded: inconsistent with the fused estimate");
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "receiving");
  }
  stat.add("type", inputTypeName(p.type));
  stat.add("topic", p.topic);
  stat.add("rate [Hz]", rate_hz);
  stat.add("stamp lag of the last message [s]", s.last_lag_s);
  stat.add("messages", s.messages);
  stat.add("measurements used", f.used);
  stat.add("rejected by the gate", f.rejected_gate);
  stat.add("rejected as invalid", f.rejected_invalid + s.invalid);
  stat.add("dropped as late", f.dropped_late);
  stat.add("skipped (map, CameraInfo, estimate or origin missing)", s.not_ready);
  stat.add("delayed for TF", s.delayed);
  stat.add("dropped as duplicate", s.dropped_duplicate);
  stat.add("dropped as too large (robustness/max_array_size)", s.too_large);
  stat.add("waiting for association (estimate too uncertain)", s.waiting);
  stat.add("detections without a map candidate", s.no_map_candidate);
  if (inputType(p.type).traits.gps_track) stat.add("re-initializations from this input", s.reinitializations);
  stat.add("NIS average per dof", f.nis_average);
  stat.add("excluded", f.excluded ? "true" : "false");
  double offset_s = 0.0, offset_stddev_s = 0.0;
  core.timeOffset(input, offset_s, offset_stddev_s);
  stat.add("time offset [s]", offset_s);
  stat.add("time offset stddev [s] (0: fixed)", offset_stddev_s);
  double calibration = 0.0, calibration_stddev = 0.0;
  if (core.calibration(input, calibration, calibration_stddev)) {
    const bool scale = p.estimate_scale;
    stat.add(scale ? "speed scale factor (measured / true)" : "gyro bias [rad/s]", calibration);
    stat.add(scale ? "speed scale factor stddev" : "gyro bias stddev [rad/s]", calibration_stddev);
  }
  core::Vector3 bias_m, bias_stddev_m;
  if (core.positionBias(input, bias_m, bias_stddev_m)) {
    stat.add("position bias east, north, up [m]", std::to_string(bias_m(0)) + ", " + std::to_string(bias_m(1)) +
                                                     ", " + std::to_string(bias_m(2)));
    stat.add("position bias stddev [m]", std::to_string(bias_stddev_m(0)) + ", " +
                                             std::to_string(bias_stddev_m(1)) + ", " +
                                             std::to_string(bias_stddev_m(2)));
  }
  stat.add("last problem", s.last_problem);
}

void fillFilterDiagnostics(const LocalizerCore& core, double now_s,
                           diagnostic_updater::DiagnosticStatusWrapper& stat) {
  core::Vector x;
  core::Matrix P;
  if (!core.estimate(now_s, x, P)) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "not initialized");
    return;
  }
  const auto& idx = core.stateIndex();
  // A re-initialization means the estimate was wrong for a while: an ERROR for one diagnostics window.
  const double since_reinit_s = now_s - core.lastReinitializationS();
  const double extrapolated_s = now_s - core.filterTime();
  const bool reinitialized_lately = core.lastReinitializationS() >= 0.0 && since_reinit_s >= 0.0 &&
                                    since_reinit_s < core.params().diagnostics_window_s;
  if (reinitialized_lately) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "re-initialized from GPS: the estimate was inconsistent with GPS");
  } else if (extrapolated_s > core.params().time_jump_threshold_s) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "extrapolated " + std::to_string(extrapolated_s) +
                                                              " s beyond the newest measurement");
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  }
  stat.add("re-initializations from GPS", core.reinitializations());
  stat.add("extrapolated beyond the newest measurement [s]", extrapolated_s);
  stat.add("model", core.params().model);
  stat.add("vehicle profile", core.params().carProfile() ? "car" : "skid");
  stat.add("x [m]", x(idx.x));
  stat.add("y [m]", x(idx.y));
  stat.add("yaw [rad]", x(idx.yaw));
  stat.add("horizontal position stddev [m]", std::sqrt(P(idx.x, idx.x) + P(idx.y, idx.y)));
  stat.add("yaw stddev [rad]", std::sqrt(P(idx.yaw, idx.yaw)));
  const auto& d = core.dkffStatistics();
  stat.add("epochs", d.epochs);
  stat.add("re-filters (out-of-order data)", d.refilters);
  stat.add("fusion failures", d.fusion_failures);
  const auto map = core.mapCache().get();
  stat.add("map polylines", map ? map->numPolylines() : 0);
  stat.add("map landmarks", map ? map->numLandmarks() : 0);
}

}  // namespace dkff_localization
