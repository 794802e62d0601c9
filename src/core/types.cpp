#include "dkff_localization/core/types.h"

#include <cmath>

namespace dkff_localization {
namespace core {

double wrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * M_PI);  // in [-pi, pi]
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

}  // namespace core
}  // namespace dkff_localization
