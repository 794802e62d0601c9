// Gated nearest-neighbour association of a detection to one of several candidate map elements, in measurement
// space: the candidate with the smallest Mahalanobis distance inside the gate wins; a detection with two or
// more candidates inside the gate is ambiguous and not used (docs/MODEL.md).
#pragma once

#include <vector>

namespace dkff_localization {
namespace core {

enum class AssociationStatus {
  kAssociated,   ///< exactly one candidate inside the gate
  kOutsideGate,  ///< no candidate inside the gate (but at least one could be evaluated)
  kAmbiguous,    ///< two or more candidates inside the gate
  kInvalid,      ///< no candidate could be evaluated (h undefined, non-finite, S not positive definite)
};

struct CandidateScore {
  bool valid = false;  ///< h(x) defined and S positive definite
  double d2 = 0.0;     ///< squared Mahalanobis distance of the innovation
};

struct AssociationResult {
  AssociationStatus status = AssociationStatus::kInvalid;
  int index = -1;       ///< the chosen candidate (kAssociated only)
  int inside_gate = 0;  ///< number of candidates inside the gate
};

/// Chooses among scored candidates with gate threshold `threshold` (use +inf to only pick the nearest; then
/// several valid candidates are always ambiguous).
AssociationResult associateNearest(const std::vector<CandidateScore>& scores, double threshold);

const char* toString(AssociationStatus status);

}  // namespace core
}  // namespace dkff_localization
