// The `motion` parameter struct -> core::MotionParams (process-noise spectral densities, docs/MODEL.md); its
// keys are in the schema (param_tables.cpp).
#include "dkff_localization/ros/param_tables.h"

namespace dkff_localization {

core::MotionParams loadMotionParams(const ParamReader& r) {
  core::MotionParams m;
  readFields(motionParams(), r, LoadContext{}, m);
  const std::string problem = m.validate();
  if (!problem.empty()) throw ParameterError(r.path("").substr(0, r.path("").size() - 1), problem);
  return m;
}

}  // namespace dkff_localization
