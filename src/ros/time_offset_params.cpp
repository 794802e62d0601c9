// Per-input time-offset parameters (docs/NODE.md). Flat keys on the input so that a misspelled
// one is reported like every other input key.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "dkff_localization/ros/parameters.h"
#include "dkff_localization/ros/time_offset_seeds.h"

namespace dkff_localization {

namespace {

// A YAML double-quoted key: an input name may be any string.
std::string yamlQuoted(const std::string& name) {
  std::string q = "\"";
  for (char c : name) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

}  // namespace

void loadTimeOffsetParams(const ParamReader& r, InputParams& p) {
  p.time_offset_s = r.getDouble("time_offset", p.time_offset_s);
  if (!std::isfinite(p.time_offset_s) || std::abs(p.time_offset_s) > 10.0) {
    r.fail("time_offset", "must be a finite number of seconds in [-10, 10]");
  }
  p.estimate_time_offset = r.getBool("estimate_time_offset", p.estimate_time_offset);
  core::TimeOffsetConfig& c = p.time_offset_estimation;
  // The estimated part d is a correction to time_offset: its prior mean is 0 (seed a run with the last
  // estimate through time_offset), so the first-order time shift is only taken over the correction.
  c.prior_s = 0.0;
  c.prior_stddev_s = r.getPositive("time_offset_stddev", c.prior_stddev_s);
  c.bound_s = r.getPositive("time_offset_bound", c.bound_s);
  c.process_noise_s2_per_s = r.getNonNegative("time_offset_process_noise", c.process_noise_s2_per_s);
  c.observability_probability = r.getDouble("time_offset_observability", c.observability_probability);
  if (!(c.observability_probability >= 0.0 && c.observability_probability < 1.0)) {
    r.fail("time_offset_observability", "must be a probability in [0, 1)");
  }
  if (c.bound_s < c.prior_stddev_s) r.fail("time_offset_bound", "must be >= time_offset_stddev");
}

void applyTimeOffsetSeeds(const ParamReader& seeds, std::vector<InputParams>& inputs) {
  for (InputParams& in : inputs) {
    if (!seeds.has(in.name)) continue;
    in.time_offset_s = seeds.getDouble(in.name, in.time_offset_s);
    if (!std::isfinite(in.time_offset_s) || std::abs(in.time_offset_s) > 10.0) {
      seeds.fail(in.name, "must be a finite number of seconds in [-10, 10] (the input's time_offset)");
    }
  }
}

std::string timeOffsetSeedsYaml(const LocalizerCore& core, double stamp_s) {
  std::ostringstream out;
  out << "# dkff_localization time offsets at t = " << std::fixed << std::setprecision(3) << stamp_s
      << " s (docs/NODE.md). Load this file over the\n"
         "# configuration (rosparam load, <rosparam file> in the node's namespace, dkff_replay --config):\n"
         "# each value replaces its input's time_offset [s]; an online estimate goes on from there.\n";
  out << std::defaultfloat << std::setprecision(6) << "time_offset_seeds:\n";
  for (std::size_t i = 0; i < core.numInputs(); ++i) {
    const InputParams& in = core.params().inputs[i];
    double offset_s = 0.0, stddev_s = 0.0;
    core.timeOffset(i, offset_s, stddev_s);
    if (!std::isfinite(offset_s)) offset_s = in.time_offset_s;  // never write a NaN seed
    out << "  " << yamlQuoted(in.name) << ": " << offset_s << "  # ";
    if (in.estimate_time_offset) {
      out << "estimated, stddev " << stddev_s << " s";
    } else {
      out << "fixed";
    }
    out << "\n";
  }
  // Calibrations (calibration_params.cpp): the odometry speed scale factor, the IMU gyro bias [rad/s].
  bool header = false;
  for (std::size_t i = 0; i < core.numInputs(); ++i) {
    double value = 0.0, stddev = 0.0;
    if (!core.calibration(i, value, stddev) || !std::isfinite(value)) continue;
    if (!header) out << "calibration_seeds:\n";
    header = true;
    const InputParams& in = core.params().inputs[i];
    out << "  " << yamlQuoted(in.name) << ": " << value << "  # "
        << (in.estimate_scale ? "speed scale factor" : "gyro bias [rad/s]") << ", stddev " << stddev << "\n";
  }
  return out.str();
}

bool writeTimeOffsetSeeds(const LocalizerCore& core, const std::string& path, double stamp_s,
                          std::string* error) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << timeOffsetSeedsYaml(core, stamp_s);
    f.close();
    if (!f) {
      if (error) *error = "cannot write " + tmp;
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename " + tmp + " to " + path;
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace dkff_localization
