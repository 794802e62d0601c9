// The `robustness` parameter struct (robustness_params.h); its keys are in the schema (param_tables.cpp).
#include "dkff_localization/ros/robustness_params.h"

#include "dkff_localization/ros/param_tables.h"

namespace dkff_localization {

RobustnessParams loadRobustnessParams(const ParamReader& r) {
  RobustnessParams p;
  readFields(robustnessParams(), r, LoadContext{}, p);
  return p;
}

}  // namespace dkff_localization
