// dkff_localization/ImageLineArray -> CameraLine per line: a map polyline segment seen as an image line in
// Hesse normal form (rho, gamma) about the principal point (paper eq 16-18).
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "dkff_localization/core/association.h"
#include "dkff_localization/core/gating.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/core/measurements/polyline_segment.h"
#include "dkff_localization/ros/camera_common.h"
#include "dkff_localization/ros/camera_rectification.h"
#include "dkff_localization/ros/message_checks.h"

namespace dkff_localization {

namespace {

/// The CameraLine for the segment of `polyline` that the detection belongs to; nullptr when none is in view.
std::shared_ptr<core::CameraLine> lineModel(const MapPolylineElement& polyline,
                                            const std::shared_ptr<const core::CameraProjection>& cam,
                                            const InputContext& ctx, const std::array<double, 4>& endpoints) {
  const auto seg = core::selectPolylineSegment(polyline.points_m, *cam, *ctx.state, ctx.idx, endpoints);
  if (!seg) return nullptr;
  return std::make_shared<core::CameraLine>(cam, seg->a_map_m, seg->b_map_m);
}

/// With the map's error added to R, the gate of every candidate widens alike, although that error, common to
/// them all, does not tell them apart: two neighbouring segments of one marking fall inside it and the detection
/// is dropped as ambiguous (real04 seed 1: 2,959 of 4,754 lines). So the candidate is chosen here with the
/// detection's own R (S = H P H^T + R, the local filter's gate probability): when exactly one is inside that
/// gate it becomes the only candidate; otherwise the filter associates as usual, with the widened R.
void associateWithOwnCovariance(core::Measurement& m, const InputContext& ctx, double gate_probability) {
  if (m.candidates.size() < 2 || !ctx.covariance) return;
  const int n = ctx.idx.size;
  if (ctx.covariance->rows() < n) return;
  const core::Matrix P = ctx.covariance->topLeftCorner(n, n);
  std::vector<core::CandidateScore> scores;
  for (const auto& model : m.candidates) {
    core::CandidateScore score;
    core::Vector h;
    core::Matrix H;
    if (model->evaluate(*ctx.state, ctx.idx, h, H)) {
      const Eigen::Matrix2d S = H * P * H.transpose() + Eigen::Matrix2d(m.R);
      const core::Vector r = model->residual(m.z, h);
      const Eigen::LDLT<Eigen::Matrix2d> ldlt(S);
      score.valid = ldlt.info() == Eigen::Success && ldlt.isPositive() && r.allFinite();
      if (score.valid) score.d2 = r.dot(ldlt.solve(Eigen::Vector2d(r)));
    }
    scores.push_back(score);
  }
  const double q = core::chiSquareQuantile(gate_probability > 0.0 ? gate_probability : 0.999, 2);
  const core::AssociationResult a = core::associateNearest(scores, q);
  if (a.status == core::AssociationStatus::kAssociated) m.candidates = {m.candidates[a.index]};
}

}  // namespace

Conversion convertCameraLines(const ImageLineArray& msg, const InputContext& ctx) {
  const InputParams& p = *ctx.params;
  Conversion c;
  c.stamp_s = msg.header.stamp.toSec();
  if (msg.lines.empty()) return c;
  if (!ctx.map) return Conversion::notReady("no map yet");
  if (!ctx.state) return Conversion::notReady("not initialized");
  if (p.max_yaw_stddev_rad > 0.0 && ctx.covariance && ctx.idx.yaw >= 0) {
    const double yaw_stddev = std::sqrt(std::max((*ctx.covariance)(ctx.idx.yaw, ctx.idx.yaw), 0.0));
    if (yaw_stddev > p.max_yaw_stddev_rad) {
      return Conversion::notReady("heading stddev " + std::to_string(yaw_stddev) +
                                  " rad > max_yaw_stddev: the lines' map segments cannot be told apart yet");
    }
  }
  std::shared_ptr<const core::CameraProjection> cam;
  Conversion made = makeCameraProjection(msg.header.frame_id, msg.header.stamp, ctx, cam);
  if (made.status != Conversion::Status::kOk) return made;
  const core::ProjectionMatrix pm = cam->projection(*ctx.state, ctx.idx);
  const bool map_error = p.map_horizontal_stddev_m > 0.0 || p.map_vertical_stddev_m > 0.0;
  std::vector<Eigen::Matrix2d> map_covariances;  // per measurement: what the map's error adds to its R

  for (ImageLine line : msg.lines) {
    std::string why;
    if (!p.rectified && (!ctx.raw_camera || !rectifyImageLine(*ctx.raw_camera, line, &why))) {
      ++c.rejected_items;
      c.problem = ctx.raw_camera ? why : "no raw camera model";
      continue;
    }
    // (rho, gamma) and (-rho, gamma + pi) are the same line: a detector whose line passes near the principal
    // point may report a slightly negative rho; take the equivalent form, whose covariance is S R S with
    // S = diag(-1, 1) (the rho-gamma correlation changes sign).
    const bool flip = line.rho < 0.0;
    const core::Vector2 z(flip ? -line.rho : line.rho, core::wrapAngle(flip ? line.gamma + M_PI : line.gamma));
    Eigen::Matrix2d R = Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(line.covariance.data());
    if (flip) R(0, 1) = -R(0, 1), R(1, 0) = -R(1, 0);
    if (!z.allFinite() || !isSymmetricPositiveDefinite(R)) {
      ++c.rejected_items;
      c.problem = "image line with non-finite rho or gamma, or covariance not SPD";
      continue;
    }
    std::array<double, 4> endpoints;
    std::copy(line.endpoints.begin(), line.endpoints.end(), endpoints.begin());
    core::Measurement m;
    m.z = z;
    m.R = 0.5 * (R + R.transpose());
    if (line.map_id != 0) {
      const MapPolylineElement* pl = ctx.map->polyline(line.map_id);
      if (!pl) {
        ++c.rejected_items;
        c.problem = "map_id " + std::to_string(line.map_id) + " is not a polyline of the map";
        continue;
      }
      auto model = lineModel(*pl, cam, ctx, endpoints);
      if (!model) {  // no segment in front of the camera (or matching the endpoints) at the estimate
        ++c.rejected_items;
        c.problem = "map_id " + std::to_string(line.map_id) + " has no segment in view of the camera";
        continue;
      }
      m.candidates.push_back(model);
    } else {
      // Candidates: polylines in range with a segment in view, closest in (rho, gamma) first (weighted by R).
      const Eigen::Matrix2d R_inv = m.R.inverse();
      struct Near {
        double d2;
        core::Vector h;
        std::shared_ptr<core::CameraLine> model;
      };
      std::vector<Near> near;
      for (const auto* pl : ctx.map->polylinesNear(pm.camera_center_map_m, p.max_range_m, p.polyline_types)) {
        auto model = lineModel(*pl, cam, ctx, endpoints);
        core::Vector h;
        core::Matrix H;
        if (!model || !model->evaluate(*ctx.state, ctx.idx, h, H)) continue;
        const core::Vector r = model->residual(z, h);
        near.push_back({r.dot(R_inv * r), h, model});
      }
      std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) { return a.d2 < b.d2; });
      std::vector<const Near*> kept;
      for (const auto& n : near) {
        if (static_cast<int>(kept.size()) >= p.max_candidates) break;
        // Two map lines on the same paint (coincident polylines) predict one image line: a candidate whose
        // prediction lies within the detection's 1-sigma of a nearer one's is the same line, not a rival that
        // would make the association ambiguous.
        bool same = false;
        for (const Near* k : kept) {
          const core::Vector d = n.model->residual(k->h, n.h);
          same = same || d.dot(R_inv * d) < 1.0;
        }
        if (same) continue;
        kept.push_back(&n);
        m.candidates.push_back(n.model);
      }
    }
    if (m.candidates.empty()) {
      ++c.no_candidate_items;
      continue;
    }
    if (map_error) {  // at the nearest candidate: the others predict nearly the same image line
      associateWithOwnCovariance(m, ctx, p.filter.gate_probability);
      const auto& line_model = static_cast<const core::CameraLine&>(*m.candidates.front());
      map_covariances.push_back(line_model.mapErrorCovariance(*ctx.state, ctx.idx, p.map_horizontal_stddev_m,
                                                              p.map_vertical_stddev_m));
    }
    c.measurements.push_back(std::move(m));
  }
  // The map's error is smooth over tens of metres: one error d for all n lines of the frame, e_i = J_i d.
  // Fused as independent they would count d n times. Since (sum J_i d)(...)^T <= n sum J_i d d^T J_i^T, R_i + n
  // J_i S J_i^T bounds the joint covariance from above (docs/MODEL.md, "Map error of the lane lines").
  const double n = static_cast<double>(c.measurements.size());
  for (size_t i = 0; i < map_covariances.size(); ++i) {
    c.measurements[i].R = Eigen::Matrix2d(Eigen::Matrix2d(c.measurements[i].R) + n * map_covariances[i]);
  }
  return c;
}

}  // namespace dkff_localization
