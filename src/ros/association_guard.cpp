// The association wait of map-relative measurements (association_guard.h).
#include "dkff_localization/ros/association_guard.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <sstream>

namespace dkff_localization {

namespace {
/// Candidates evaluated: the converters order them nearest to the detection first, so the competitors of the
/// nearest are among the first few (and 30 evaluations per detection would cost more than the update).
constexpr std::size_t kMaxEvaluated = 4;
}  // namespace

std::string associationProblem(const core::Measurement& m, const core::Vector& x, const core::Matrix& P,
                               const core::StateIndex& idx, const AssociationLimits& limits) {
  if (limits.sigmas <= 0.0 || m.candidates.empty()) return std::string();
  const Eigen::Matrix2d P_xy = P.block<2, 2>(idx.x, idx.x);
  const double position_stddev_m =
      std::sqrt(std::max(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P_xy).eigenvalues().maxCoeff(), 0.0));
  if (m.candidates.size() == 1) {
    // Where the estimate may put an element at the edge of the search radius: position and heading.
    const double yaw_stddev_rad = std::sqrt(std::max(P(idx.yaw, idx.yaw), 0.0));
    const double spread_m = position_stddev_m + limits.max_range_m * yaw_stddev_rad;
    if (limits.sigmas * spread_m < 0.5 * limits.max_range_m) return std::string();
    std::ostringstream why;  // built only for a reason (a stream per measurement cost 2 % of a replay)
    why << "position stddev " << position_stddev_m << " m, heading stddev " << yaw_stddev_rad << " rad: "
        << limits.sigmas << " times their spread at the search radius reach half of it";
    return why.str();
  }
  // The candidate nearest to z under R among the first few.
  const core::Matrix R_inv = core::Matrix(m.R).inverse();
  int nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  std::vector<core::Vector> h(std::min(m.candidates.size(), kMaxEvaluated));
  core::Matrix H, H_nearest;
  for (std::size_t j = 0; j < h.size(); ++j) {
    if (!m.candidates[j]->evaluate(x, idx, h[j], H)) {
      h[j].resize(0);
      continue;
    }
    const core::Vector r = m.candidates[j]->residual(m.z, h[j]);
    const double d2 = r.dot(R_inv * r);
    if (d2 < best) best = d2, nearest = static_cast<int>(j), H_nearest = H;
  }
  if (nearest < 0) return std::string();  // nothing can be evaluated: the core counts it as invalid
  const core::Matrix S = H_nearest * P * H_nearest.transpose();
  // S is singular for a state the measurement does not see: a small floor keeps the solve defined.
  const core::Matrix S_reg = S + 1e-12 * core::Matrix::Identity(S.rows(), S.cols());
  const Eigen::LDLT<core::Matrix> ldlt(S_reg);
  double min_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < h.size(); ++j) {
    if (static_cast<int>(j) == nearest || h[j].size() == 0) continue;
    // The residual rule of the nearest candidate (angle wrap, line sign) between the two predictions.
    const core::Vector r = m.candidates[nearest]->residual(h[j], h[nearest]);
    min_d2 = std::min(min_d2, r.dot(ldlt.solve(r)));
  }
  const double needed = 2.0 * limits.sigmas;
  if (!(min_d2 < needed * needed)) return std::string();
  std::ostringstream why;
  why << "candidates " << std::sqrt(min_d2) << " predicted stddevs apart (position stddev " << position_stddev_m
      << " m): nearest-neighbour association is not safe below " << needed;
  return why.str();
}

}  // namespace dkff_localization
