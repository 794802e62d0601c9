// Online time-offset estimation (time_offset.h): the time-shifted model's first-order accuracy, the offset
// converging on a drive with turns and speed changes, staying at its prior (covariance included) where it is
// not observable, and the augmented DKFF giving the plain DKFF's estimate when no input uses an offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/core/time_offset.h"

namespace dkff_localization {
namespace core {
namespace {

constexpr double kGpsLatencyS = 0.15;  // a fix stamped t describes the vehicle at t - 0.15 s
constexpr double kGpsNoiseM = 0.3;

/// Planar truth: speed and yaw rate as functions of time, integrated finely.
struct Truth {
  bool turns = true;
  double speed(double t) const { return turns ? 10.0 + 3.0 * std::sin(0.3 * t) : 12.0; }
  double yawRate(double t) const { return turns ? 0.25 * std::sin(0.2 * t) : 0.0; }
  /// x, y, yaw at t (t >= 0), integrating from the origin heading east.
  Eigen::Vector3d pose(double t) const {
    Eigen::Vector3d p(0.0, 0.0, 0.0);
    const double dt = 1e-3;
    for (double s = 0.0; s < t - 1e-12; s += dt) {
      const double h = std::min(dt, t - s);
      const double yaw_mid = p.z() + 0.5 * h * yawRate(s);
      p.x() += h * speed(s + 0.5 * h) * std::cos(yaw_mid);
      p.y() += h * speed(s + 0.5 * h) * std::sin(yaw_mid);
      p.z() += h * yawRate(s + 0.5 * h);
    }
    return p;
  }
};

std::shared_ptr<const MotionModel> skidModel() {
  MotionParams p;
  p.profile = VehicleProfile::kSkid;
  return std::make_shared<Filter2D>(p);
}

struct RunResult {
  double offset_s = 0.0;
  double offset_stddev_s = 0.0;
  double position_rmse_m = 0.0;
  Vector x;
};

/// Drives `seconds` with GPS at 5 Hz (latency kGpsLatencyS) and odometry speed + yaw rate at 20 Hz. With
/// `estimate`, the GPS input estimates its offset with `cfg`.
RunResult drive(const Truth& truth, double seconds, bool estimate, const TimeOffsetConfig& cfg,
                double initial_position_stddev_m, double latency_s = kGpsLatencyS, unsigned seed = 7) {
  auto base = skidModel();
  auto aug = std::make_shared<TimeOffsetMotionModel>(base, std::vector<TimeOffsetConfig>{cfg});
  std::shared_ptr<const MotionModel> model = estimate ? std::shared_ptr<const MotionModel>(aug) : base;
  Dkff dkff(model);
  LocalFilterConfig gps_cfg, odo_cfg;
  gps_cfg.name = "gps";
  odo_cfg.name = "odom";
  const int gps = dkff.addLocalFilter(gps_cfg);
  const int odo = dkff.addLocalFilter(odo_cfg);
  const StateIndex idx = base->index();

  Vector x0 = Vector::Zero(idx.size);
  x0(idx.vx) = truth.speed(0.0);
  x0(idx.yaw_rate) = truth.yawRate(0.0);
  Matrix P0 = Matrix::Identity(idx.size, idx.size) * 0.01;
  P0(idx.x, idx.x) = P0(idx.y, idx.y) = initial_position_stddev_m * initial_position_stddev_m;
  P0(idx.vx, idx.vx) = P0(idx.vy, idx.vy) = 1.0;
  Vector xa;
  Matrix Pa;
  if (estimate) {
    aug->augment(x0, P0, xa, Pa);
  } else {
    xa = x0, Pa = P0;
  }
  EXPECT_TRUE(dkff.initialize(0.0, xa, Pa));

  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto gps_model = std::make_shared<GpsPosition>(Vector3::Zero(), false);
  auto odo_model = std::make_shared<OdometryTwist>(true, true);
  double sq = 0.0;
  int count = 0;
  Eigen::Vector3d pose = truth.pose(0.0);
  double t_pose = 0.0;
  for (int k = 1; k * 0.05 <= seconds + 1e-9; ++k) {
    const double t = k * 0.05;
    Measurement odo_m{{odo_model},
                      Vector2(truth.speed(t) + 0.05 * n01(rng), truth.yawRate(t) + 0.005 * n01(rng)),
                      Vector2(0.05 * 0.05, 0.005 * 0.005).asDiagonal()};
    if (estimate) wrapForTimeOffsets(odo_m, aug, -1);
    dkff.addMeasurement(odo, t, odo_m);
    if (k % 4 == 0) {
      const Eigen::Vector3d p = truth.pose(t - latency_s);
      Measurement gps_m{{gps_model},
                        Vector2(p.x() + kGpsNoiseM * n01(rng), p.y() + kGpsNoiseM * n01(rng)),
                        Matrix::Identity(2, 2) * kGpsNoiseM * kGpsNoiseM};
      if (estimate) wrapForTimeOffsets(gps_m, aug, aug->offsetIndex(0));
      dkff.addMeasurement(gps, t, gps_m);
    }
    dkff.processUntil(t);
    // Error statistics over the second half (after convergence); truth integrated incrementally.
    while (t_pose < t - 1e-12) {
      const double h = std::min(1e-3, t - t_pose);
      const double yaw_mid = pose.z() + 0.5 * h * truth.yawRate(t_pose);
      pose.x() += h * truth.speed(t_pose + 0.5 * h) * std::cos(yaw_mid);
      pose.y() += h * truth.speed(t_pose + 0.5 * h) * std::sin(yaw_mid);
      pose.z() += h * truth.yawRate(t_pose + 0.5 * h);
      t_pose += h;
    }
    if (t > 0.5 * seconds) {
      const Vector& x = dkff.state();
      sq += std::pow(x(idx.x) - pose.x(), 2) + std::pow(x(idx.y) - pose.y(), 2);
      ++count;
    }
  }
  RunResult r;
  r.x = dkff.state();
  EXPECT_TRUE(r.x.allFinite());
  if (estimate) {
    r.offset_s = dkff.state()(aug->offsetIndex(0));
    r.offset_stddev_s = std::sqrt(dkff.covariance()(aug->offsetIndex(0), aug->offsetIndex(0)));
  }
  r.position_rmse_m = std::sqrt(sq / std::max(count, 1));
  return r;
}

TEST(TimeOffset, ShiftedModelIsFirstOrderInTime) {
  auto base = skidModel();
  auto aug = std::make_shared<TimeOffsetMotionModel>(base, std::vector<TimeOffsetConfig>{TimeOffsetConfig()});
  const StateIndex& idx = base->index();
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 3.0, x(idx.y) = -2.0, x(idx.vx) = 8.0, x(idx.vy) = 6.0, x(idx.yaw) = std::atan2(6.0, 8.0);
  x(idx.yaw_rate) = 0.3;
  const double d = 0.02;
  Vector xa(idx.size + 1);
  xa << x, d;
  TimeShiftedModel shifted(std::make_shared<GpsPosition>(Vector3(1.0, 0.5, 0.0), false), aug,
                           aug->offsetIndex(0));
  Vector h;
  Matrix H;
  ASSERT_TRUE(shifted.evaluate(xa, aug->index(), h, H));
  // Exact: predict the vehicle d ahead and measure there.
  Vector x_d = x;
  Matrix F, Q;
  base->predict(x_d, d, F, Q);
  Vector h_d, h0;
  Matrix H_d, H0;
  GpsPosition plain(Vector3(1.0, 0.5, 0.0), false);
  ASSERT_TRUE(plain.evaluate(x_d, idx, h_d, H_d));
  ASSERT_TRUE(plain.evaluate(x, idx, h0, H0));
  EXPECT_GT((h_d - h0).norm(), 0.15);                     // the shift matters (10 m/s * 0.02 s)
  EXPECT_LT((h - h_d).norm(), 0.01 * (h_d - h0).norm());  // and is captured to first order
  // Jacobian: vehicle columns as the plain model, offset column = dh/dd.
  EXPECT_LT((H.leftCols(idx.size) - H0).norm(), 1e-12);
  EXPECT_LT((H.col(idx.size) - (h_d - h0) / d).norm(), 0.05);
  // Padding only: zero offset column, h unchanged.
  TimeShiftedModel padded(std::make_shared<GpsPosition>(Vector3(1.0, 0.5, 0.0), false), aug, -1);
  ASSERT_TRUE(padded.evaluate(xa, aug->index(), h, H));
  EXPECT_LT((h - h0).norm(), 1e-12);
  EXPECT_EQ(H.col(idx.size).norm(), 0.0);
  // Wrong state size: refused, not evaluated on garbage.
  EXPECT_FALSE(shifted.evaluate(x, idx, h, H));
}

TEST(TimeOffset, OffsetColumnOnlyWhereTheRateIsSignificant) {
  // A rate of change within the uncertainty the prior gives it is the estimate's rate noise: the measurement
  // must not inform d then (zero column), but h keeps the shift by the current d and its variance counts as
  // model error.
  auto base = skidModel();
  TimeOffsetConfig cfg;  // observability_probability 0.95
  auto aug = std::make_shared<TimeOffsetMotionModel>(base, std::vector<TimeOffsetConfig>{cfg});
  const StateIndex& idx = base->index();
  const int n = idx.size;
  TimeShiftedModel shifted(std::make_shared<GpsPosition>(Vector3(0.0, 0.0, 0.0), false), aug,
                           aug->offsetIndex(0));
  Vector xa = Vector::Zero(n + 1);
  xa(idx.vx) = 0.02, xa(n) = 0.1;  // creeping at 2 cm/s, d = 0.1 s
  Matrix M = Matrix::Identity(n + 1, n + 1) * 0.01;
  M(idx.vx, idx.vx) = M(idx.vy, idx.vy) = 1.0;  // velocity known to 1 m/s
  Vector h;
  Matrix H, R_model;
  ASSERT_TRUE(shifted.evaluateAtPrior(xa, M, aug->index(), h, H, R_model));
  EXPECT_EQ(H.col(n).norm(), 0.0);
  EXPECT_NEAR(h(0), 0.02 * 0.1, 1e-6);  // the shift g d stays in h
  ASSERT_EQ(R_model.rows(), 2);         // var(d) g g^T with var(d) = M(d, d) = 0.01, g = (0.02, 0)
  EXPECT_NEAR(R_model(0, 0), 0.01 * 0.02 * 0.02, 1e-9);
  EXPECT_NEAR(R_model.norm(), R_model(0, 0), 1e-9);
  // Without the prior's covariance (plain evaluate) the column is always there.
  ASSERT_TRUE(shifted.evaluate(xa, aug->index(), h, H));
  EXPECT_NEAR(H(0, n), 0.02, 1e-6);
  // Driving at 10 m/s known to 0.1 m/s: significant, column = g = the velocity.
  xa(idx.vx) = 10.0;
  M(idx.vx, idx.vx) = M(idx.vy, idx.vy) = 0.01;
  ASSERT_TRUE(shifted.evaluateAtPrior(xa, M, aug->index(), h, H, R_model));
  EXPECT_NEAR(H(0, n), 10.0, 1e-4);
  EXPECT_EQ(R_model.size(), 0);  // estimated, so no model error
  EXPECT_NEAR(H(1, n), 0.0, 1e-4);
  // observability_probability 0: the column is used however insignificant.
  cfg.observability_probability = 0.0;
  auto always = std::make_shared<TimeOffsetMotionModel>(base, std::vector<TimeOffsetConfig>{cfg});
  TimeShiftedModel unconditional(std::make_shared<GpsPosition>(Vector3(0.0, 0.0, 0.0), false), always,
                                 always->offsetIndex(0));
  xa(idx.vx) = 0.02;
  M(idx.vx, idx.vx) = M(idx.vy, idx.vy) = 1.0;
  ASSERT_TRUE(unconditional.evaluateAtPrior(xa, M, always->index(), h, H, R_model));
  EXPECT_NEAR(H(0, n), 0.02, 1e-6);
  // A prior of the wrong size is refused.
  EXPECT_FALSE(shifted.evaluateAtPrior(xa, Matrix::Identity(n, n), aug->index(), h, H, R_model));
  cfg.observability_probability = 1.0;
  EXPECT_FALSE(cfg.validate().empty());
}

TEST(TimeOffset, NormalizeClampsToBoundAndRepairsNonFinite) {
  TimeOffsetConfig c;
  c.prior_s = -0.1;
  c.bound_s = 0.2;
  TimeOffsetMotionModel m(skidModel(), {c});
  Vector x = Vector::Zero(8);
  x(7) = 1.0;
  m.normalize(x);
  EXPECT_DOUBLE_EQ(x(7), 0.1);
  x(7) = std::nan("");
  m.normalize(x);
  EXPECT_DOUBLE_EQ(x(7), -0.1);
  TimeOffsetConfig bad;
  bad.prior_stddev_s = 0.0;
  EXPECT_THROW(TimeOffsetMotionModel(skidModel(), {bad}), std::invalid_argument);
}

TEST(TimeOffset, ConvergesOnDriveWithTurnsAndSpeedChanges) {
  Truth truth;
  TimeOffsetConfig cfg;  // prior 0 +- 0.1 s
  cfg.prior_stddev_s = 0.1;
  const RunResult est = drive(truth, 120.0, true, cfg, 2.0);
  EXPECT_NEAR(est.offset_s, -kGpsLatencyS, 0.02);
  EXPECT_LT(est.offset_stddev_s, 0.02);
  EXPECT_LT(std::abs(est.offset_s + kGpsLatencyS), 3.0 * est.offset_stddev_s + 0.005);
  const RunResult plain = drive(truth, 120.0, false, cfg, 2.0);
  const RunResult no_latency = drive(truth, 120.0, false, cfg, 2.0, 0.0);
  std::printf(
      "[latency 0.15 s] offset %.4f s (stddev %.4f s); position RMSE: estimated %.3f m, not estimated %.3f "
      "m, "
      "no latency %.3f m\n",
      est.offset_s, est.offset_stddev_s, est.position_rmse_m, plain.position_rmse_m,
      no_latency.position_rmse_m);
  // Estimating the offset brings the accuracy back to within 10 % of the latency-free run; without it the
  // latency shows as an along-track error (about v * 0.15 s = 1.5 m).
  EXPECT_LT(est.position_rmse_m, 1.1 * no_latency.position_rmse_m);
  EXPECT_GT(plain.position_rmse_m, 2.0 * est.position_rmse_m);
}

TEST(TimeOffset, UnobservableOnStraightConstantSpeedKeepsPrior) {
  Truth truth;
  truth.turns = false;
  TimeOffsetConfig cfg;
  cfg.prior_stddev_s = 0.1;
  for (const double latency_s : {kGpsLatencyS, 0.0}) {
    const RunResult est = drive(truth, 60.0, true, cfg, 2.0, latency_s);
    std::printf(
        "[straight, constant speed, latency %.2f s] offset %.4f s, stddev %.4f s (prior 0 +- %.3f s)\n",
        latency_s, est.offset_s, est.offset_stddev_s, cfg.prior_stddev_s);
    // The along-track GPS shift is absorbed by the position: the offset stays inside its prior and its
    // variance does not collapse (with turns it drops to < 0.02 s). Some information still reaches it: the
    // motion model's acceleration noise lets the filter read odometry speed noise as speed changes.
    EXPECT_LT(std::abs(est.offset_s - cfg.prior_s), 1.5 * cfg.prior_stddev_s);
    EXPECT_GT(est.offset_stddev_s, 0.7 * cfg.prior_stddev_s);
    EXPECT_LE(est.offset_stddev_s, cfg.prior_stddev_s * 1.01 + 1e-3);
  }
}

TEST(TimeOffset, AugmentedFilterWithoutOffsetInputsEqualsPlainFilter) {
  // The padding model + augmented state must not change the vehicle estimate (DKFF = centralized KF kept).
  auto base = skidModel();
  auto aug = std::make_shared<TimeOffsetMotionModel>(base, std::vector<TimeOffsetConfig>{TimeOffsetConfig()});
  Dkff plain(base), augmented(aug);
  for (Dkff* f : {&plain, &augmented}) {
    f->addLocalFilter(LocalFilterConfig());
    f->addLocalFilter(LocalFilterConfig());
  }
  const StateIndex& idx = base->index();
  Vector x0 = Vector::Zero(idx.size);
  x0(idx.vx) = 5.0;
  const Matrix P0 = Matrix::Identity(idx.size, idx.size);
  Vector xa;
  Matrix Pa;
  aug->augment(x0, P0, xa, Pa);
  ASSERT_TRUE(plain.initialize(0.0, x0, P0));
  ASSERT_TRUE(augmented.initialize(0.0, xa, Pa));
  auto gps_model = std::make_shared<GpsPosition>(Vector3::Zero(), false);
  auto odo_model = std::make_shared<OdometryTwist>(true, true);
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.1 * k;
    Measurement odo{{odo_model}, Vector2(5.0 + 0.1 * std::sin(t), 0.05), Matrix::Identity(2, 2) * 0.01};
    Measurement gps{{gps_model}, Vector2(5.0 * t + 0.2 * std::cos(3 * t), 0.1 * t), Matrix::Identity(2, 2)};
    plain.addMeasurement(0, t, odo);
    plain.addMeasurement(1, t, gps);
    wrapForTimeOffsets(odo, aug, -1);
    wrapForTimeOffsets(gps, aug, -1);
    augmented.addMeasurement(0, t, odo);
    augmented.addMeasurement(1, t, gps);
    plain.processUntil(t);
    augmented.processUntil(t);
  }
  EXPECT_LT((augmented.state().head(idx.size) - plain.state()).norm(), 1e-7);
  EXPECT_LT((augmented.covariance().topLeftCorner(idx.size, idx.size) - plain.covariance()).norm(), 1e-7);
  EXPECT_NEAR(augmented.state()(idx.size), 0.0, 1e-12);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
