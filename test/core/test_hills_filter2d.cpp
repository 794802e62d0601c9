// Filter 2D on a grade (docs/EVALUATION.md, hills): the flat model places the camera level at z = 0 while
// the lane lines climb with the road, so the lines the camera sees converge on a vanishing point at the
// principal point (rho near 0, either sign of the Hesse form, depending on the noise) that the flat pose puts
// about f tan(alpha) higher. Such lines reach the local filter in the flipped representation (gamma about pi
// away from h's), and their residual must still pull h towards z. Filter 2D cannot explain the grade and is
// biased, but it must keep using the lines and never jump. With the CameraLine residual before 34d7631 (the
// flipped branch had the rho row's sign reversed) the lines push the estimate away and are then gated: this
// test fails there (lines_used). It does not reproduce the single 200 m jump of the old hills figure, whose
// run no longer jumps at all on the current code (docs/EVALUATION.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/core/measurements/odometry_twist.h"

using namespace dkff_localization::core;

namespace {

constexpr double kGrade = 0.01;    // 1 % climb: the lines still pass the gate
constexpr double kSpeed = 10.0;    // [m/s] along the road
constexpr double kLaneHalf = 1.8;  // [m] lane markings left and right

std::shared_ptr<const CameraProjection> forwardCamera() {
  Isometry3 base_T_optical = Isometry3::Identity();
  base_T_optical.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  base_T_optical.translation() = Vector3(1.5, 0.0, 1.4);
  return std::make_shared<const CameraProjection>(PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720},
                                                  base_T_optical);
}

struct DriveResult {
  double max_step_m = 0.0;   // largest horizontal correction in one epoch (estimate change - true motion)
  double max_error_m = 0.0;  // largest horizontal error
  int flipped = 0;           // line measurements whose gamma was about pi away from the estimate's h
  std::uint64_t lines_used = 0;
};

// 4 s up a straight road at constant grade: odometry at 20 Hz, the two lane lines (5-35 m ahead) at 10 Hz,
// measured from the true (pitched, elevated) pose with 2 px / 0.005 rad noise.
DriveResult driveUpTheGrade(unsigned seed) {
  const auto model = std::make_shared<Filter2D>();
  const StateIndex idx2 = model->index();
  const StateIndex idx3 = StateIndex::filter3d();
  Dkff dkff(model);
  const int odom = dkff.addLocalFilter(LocalFilterConfig());
  LocalFilterConfig line_config;
  line_config.max_iterations = 2;  // as the hills experiment (experiments.py)
  const int lines = dkff.addLocalFilter(line_config);

  const double alpha = std::atan(kGrade);
  const auto truth = [&](double t) {  // Filter3D layout: the road and vehicle climb along +x
    Vector x = Vector::Zero(idx3.size);
    const double s = kSpeed * t;
    x(idx3.x) = s * std::cos(alpha), x(idx3.z) = s * std::sin(alpha), x(idx3.alpha) = alpha;
    x(idx3.vx) = kSpeed * std::cos(alpha), x(idx3.vz) = kSpeed * std::sin(alpha);
    return x;
  };
  Vector x0 = Vector::Zero(idx2.size);
  x0(idx2.vx) = kSpeed * std::cos(alpha);
  Vector d = Vector::Constant(idx2.size, 0.01);
  dkff.initialize(0.0, x0, Matrix(d.asDiagonal()));

  const auto cam = forwardCamera();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  DriveResult run;
  Vector previous = dkff.state();
  Vector previous_truth = truth(0.0);
  for (int k = 1; k <= 80; ++k) {
    const double t = 0.05 * k;
    const Vector xt = truth(t);
    Measurement o;
    o.candidates = {std::make_shared<OdometryTwist>(true, true)};
    o.z = Vector2(kSpeed + 0.05 * g(rng), 0.001 * g(rng));
    o.R = Vector2(0.05 * 0.05, 0.001 * 0.001).asDiagonal();
    dkff.addMeasurement(odom, t, std::move(o));
    if (k % 2 == 0) {
      for (double side : {-kLaneHalf, kLaneHalf}) {
        // The marking on the road surface 5 to 35 m ahead of the vehicle (map frame, climbing).
        const double s0 = kSpeed * t + 5.0, s1 = kSpeed * t + 35.0;
        const Vector3 a(s0 * std::cos(alpha), side, s0 * std::sin(alpha));
        const Vector3 b(s1 * std::cos(alpha), side, s1 * std::sin(alpha));
        const auto line = std::make_shared<CameraLine>(cam, a, b);
        Vector h_true, h_est;
        Matrix H;
        if (!line->evaluate(xt, idx3, h_true, H)) continue;
        Measurement m;
        m.candidates = {line};
        m.z = Vector2(h_true(0) + 2.0 * g(rng), h_true(1) + 0.005 * g(rng));
        if (m.z(0) < 0.0) m.z = Vector2(-m.z(0), wrapAngle(m.z(1) + M_PI));  // a detector reports rho >= 0
        m.R = Vector2(4.0, 0.005 * 0.005).asDiagonal();
        if (line->evaluate(dkff.state(), idx2, h_est, H) &&
            std::abs(wrapAngle(m.z(1) - h_est(1))) > 0.5 * M_PI) {
          ++run.flipped;
        }
        dkff.addMeasurement(lines, t, std::move(m));
      }
    }
    dkff.processUntil(t);
    const Vector& x = dkff.state();
    EXPECT_TRUE(x.allFinite());
    const double step_x = (x(idx2.x) - previous(idx2.x)) - (xt(idx3.x) - previous_truth(idx3.x));
    const double step_y = (x(idx2.y) - previous(idx2.y)) - (xt(idx3.y) - previous_truth(idx3.y));
    run.max_step_m = std::max(run.max_step_m, std::hypot(step_x, step_y));
    run.max_error_m = std::max(run.max_error_m, std::hypot(x(idx2.x) - xt(idx3.x), x(idx2.y) - xt(idx3.y)));
    previous = x;
    previous_truth = xt;
  }
  run.lines_used = dkff.stats(lines).used;
  return run;
}

TEST(HillsFilter2D, FlippedLaneLinesOnAGradeNeverThrowTheEstimateAway) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const DriveResult run = driveUpTheGrade(seed);
    SCOPED_TRACE(seed);
    std::printf("seed %u: flipped %d, lines used %llu, max error %.3f m, max step %.3f m\n", seed,
                run.flipped, static_cast<unsigned long long>(run.lines_used), run.max_error_m,
                run.max_step_m);
    EXPECT_GT(run.flipped, 0);       // the condition under test occurs
    EXPECT_GT(run.lines_used, 20u);  // and the lines are fused (not all gated)
    // Biased by the grade it cannot model, but within a metre, and no jump: the correction of one epoch
    // stays below the 0.5 m driven in it.
    EXPECT_LT(run.max_error_m, 1.0);
    EXPECT_LT(run.max_step_m, 0.5);
  }
}

}  // namespace
