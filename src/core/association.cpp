#include "dkff_localization/core/association.h"

#include <cmath>

namespace dkff_localization {
namespace core {

AssociationResult associateNearest(const std::vector<CandidateScore>& scores, double threshold) {
  AssociationResult result;
  bool any_valid = false;
  double best = 0.0;
  for (int i = 0; i < static_cast<int>(scores.size()); ++i) {
    const CandidateScore& s = scores[i];
    if (!s.valid || !std::isfinite(s.d2)) continue;
    any_valid = true;
    if (!(s.d2 <= threshold)) continue;
    ++result.inside_gate;
    if (result.index < 0 || s.d2 < best) result.index = i, best = s.d2;
  }
  if (!any_valid) {
    result.status = AssociationStatus::kInvalid;
    result.index = -1;
  } else if (result.inside_gate == 0) {
    result.status = AssociationStatus::kOutsideGate;
  } else if (result.inside_gate > 1) {
    result.status = AssociationStatus::kAmbiguous;  // the nearest is not trusted when another one also fits
    result.index = -1;
  } else {
    result.status = AssociationStatus::kAssociated;
  }
  return result;
}

const char* toString(AssociationStatus status) {
  switch (status) {
    case AssociationStatus::kAssociated:
      return "associated";
    case AssociationStatus::kOutsideGate:
      return "outside_gate";
    case AssociationStatus::kAmbiguous:
      return "ambiguous";
    case AssociationStatus::kInvalid:
      return "invalid";
  }
  return "unknown";
}

}  // namespace core
}  // namespace dkff_localization
