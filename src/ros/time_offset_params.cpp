// The time-offset seeds (docs/NODE.md): applied over the inputs' time_offset, and written by
// ~save_time_offsets. The per-input keys are in the schema (param_tables.cpp).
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
