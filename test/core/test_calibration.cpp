// Online calibration states (calibration.h): the calibrated models' Jacobians, the DKFF with calibration
// states equal to the centralized filter, and the odometry scale error and gyro bias converging on a drive
// with GPS, with an honest covariance.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "dkff_localization/core/calibration.h"
#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/core/time_offset.h"
#include "jacobian_check.h"

namespace dkff_localization {
namespace core {
namespace {

std::shared_ptr<AugmentedMotionModel> augmented(bool filter3d) {
  MotionParams p;
  p.profile = VehicleProfile::kSkid;
  std::shared_ptr<const MotionModel> base;
  if (filter3d) {
    base = std::make_shared<Filter3D>(p);
  } else {
    base = std::make_shared<Filter2D>(p);
  }
  CalibrationConfig scale, bias;
  scale.kind = CalibrationKind::kSpeedScale;
  bias.kind = CalibrationKind::kBias;
  bias.prior_stddev = 0.01;
  bias.bound = 0.1;
  return std::make_shared<AugmentedMotionModel>(base, std::vector<TimeOffsetConfig>{},
                                                std::vector<CalibrationConfig>{scale, bias});
}

// A measurement model of the augmented state: the vehicle model padded, then calibrated.
MeasurementModelPtr calibrated(MeasurementModelPtr inner, const std::shared_ptr<AugmentedMotionModel>& aug,
                               CalibrationKind kind, std::uint32_t rows) {
  Measurement m{{std::move(inner)}, Vector::Zero(1), Matrix::Identity(1, 1)};
  wrapForTimeOffsets(m, aug, -1);
  wrapForCalibration(m, kind, aug->calibrationIndex(kind == CalibrationKind::kSpeedScale ? 0 : 1), rows);
  return m.candidates.front();
}

TEST(Calibration, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(3);
  for (bool filter3d : {true, false}) {
    const auto aug = augmented(filter3d);
    const StateIndex& idx = aug->index();
    const auto odo = calibrated(std::make_shared<OdometryTwist>(true, true, true), aug,
                                CalibrationKind::kSpeedScale, 0b101u);
    const auto imu = calibrated(std::make_shared<Imu>(true, filter3d, false), aug, CalibrationKind::kBias,
                                0b1u);
    for (int trial = 0; trial < 20; ++trial) {
      Vector x = Vector::Zero(idx.size);
      x.head(aug->baseSize()) = dkff_test::randomState(aug->base().index(), rng);
      x(aug->calibrationIndex(0)) = std::uniform_real_distribution<double>(-0.05, 0.05)(rng);
      x(aug->calibrationIndex(1)) = std::uniform_real_distribution<double>(-0.01, 0.01)(rng);
      EXPECT_TRUE(dkff_test::jacobianMatchesFiniteDifferences(*odo, x, idx));
      EXPECT_TRUE(dkff_test::jacobianMatchesFiniteDifferences(*imu, x, idx));
    }
  }
}

TEST(Calibration, ModelsApplyScaleAndBiasToTheirRowsOnly) {
  const auto aug = augmented(false);
  const StateIndex& idx = aug->index();
  Vector x = Vector::Zero(idx.size);
  x(idx.vx) = 10.0;
  x(idx.vy) = 0.5;  // heading 0: 0.5 m/s lateral
  x(idx.yaw_rate) = 0.2;
  x(aug->calibrationIndex(0)) = -0.01;  // reads 1 % slow
  x(aug->calibrationIndex(1)) = 0.003;
  const auto odo = calibrated(std::make_shared<OdometryTwist>(true, true, true), aug, CalibrationKind::kSpeedScale,
                              0b101u);
  const auto gyro = calibrated(std::make_shared<OdometryTwist>(false, true), aug, CalibrationKind::kBias,
                               0b1u);
  Vector h;
  Matrix H;
  ASSERT_TRUE(odo->evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 9.9, 1e-12);    // speed scaled
  EXPECT_NEAR(h(1), 0.2, 1e-12);    // yaw rate not
  EXPECT_NEAR(h(2), 0.495, 1e-12);  // lateral velocity scaled
  EXPECT_NEAR(H(0, aug->calibrationIndex(0)), 10.0, 1e-12);
  EXPECT_EQ(H(1, aug->calibrationIndex(0)), 0.0);
  ASSERT_TRUE(gyro->evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 0.203, 1e-12);
  EXPECT_EQ(H(0, aug->calibrationIndex(1)), 1.0);
  EXPECT_THROW(CalibratedModel(nullptr, CalibrationKind::kSpeedScale, 0, 1u), std::invalid_argument);
  EXPECT_THROW(CalibratedModel(odo, CalibrationKind::kSpeedScale, 0, 0u), std::invalid_argument);
  CalibrationConfig bad;
  bad.prior_stddev = 0.0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(AugmentedMotionModel(aug->basePtr(), {}, {bad}), std::invalid_argument);
}

TEST(Calibration, GaussMarkovStateRelaxesToItsPriorWithStationaryVariance) {
  MotionParams mp;
  CalibrationConfig gm;
  gm.kind = CalibrationKind::kBias;
  gm.prior = 0.2;
  gm.prior_stddev = 0.5;
  gm.bound = 5.0;
  gm.time_constant_s = 60.0;
  const AugmentedMotionModel aug(std::make_shared<Filter2D>(mp), {}, {gm});
  const int i = aug.calibrationIndex(0);
  Vector x = Vector::Zero(aug.size());
  x(aug.index().vx) = 5.0;
  x(i) = 1.2;
  Matrix F, Q;
  aug.predict(x, 30.0, F, Q);
  const double lambda = std::exp(-0.5);
  EXPECT_NEAR(x(i), 0.2 + lambda * 1.0, 1e-12);
  EXPECT_NEAR(F(i, i), lambda, 1e-12);
  EXPECT_NEAR(Q(i, i), 0.25 * (1.0 - lambda * lambda), 1e-12);
  // From the stationary variance the variance stays stationary: F P F + Q = P.
  EXPECT_NEAR(F(i, i) * 0.25 * F(i, i) + Q(i, i), 0.25, 1e-12);
  CalibrationConfig bad = gm;
  bad.time_constant_s = 0.0;
  EXPECT_FALSE(bad.validate().empty());
}

/// A planar drive with turns and speed changes: GPS 0.5 m at 5 Hz, odometry speed (1 % slow) at 20 Hz,
/// a gyro (0.003 rad/s bias) at 50 Hz.
struct Drive {
  double speed(double t) const { return 8.0 + 3.0 * std::sin(0.15 * t); }
  double yawRate(double t) const { return 0.3 * std::sin(0.25 * t); }
  static constexpr double kScaleError = -0.01;
  static constexpr double kGyroBias = 0.003;
};

struct Result {
  Vector x;
  Matrix P;
  double scale_nees = 0.0, bias_nees = 0.0;
};

// centralized: all inputs in one local filter (the centralized EKF of the augmented system).
Result run(bool centralized, double seconds, unsigned seed) {
  const auto aug = augmented(false);
  const StateIndex& idx = aug->index();
  Dkff dkff(aug);
  LocalFilterConfig c;
  c.name = "gps";
  const int gps = dkff.addLocalFilter(c);
  c.name = "odom";
  const int odo = centralized ? gps : dkff.addLocalFilter(c);
  c.name = "gyro";
  const int gyro = centralized ? gps : dkff.addLocalFilter(c);
  Vector x0 = Vector::Zero(aug->baseSize());
  x0(idx.vx) = 8.0;
  Matrix P0 = Matrix::Identity(aug->baseSize(), aug->baseSize()) * 0.01;
  P0(idx.x, idx.x) = P0(idx.y, idx.y) = 1.0;
  Vector xa;
  Matrix Pa;
  aug->augment(x0, P0, xa, Pa);
  EXPECT_TRUE(dkff.initialize(0.0, xa, Pa));

  const Drive d;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Measurement pad{{std::make_shared<GpsPosition>(Vector3::Zero(), false)}, Vector2::Zero(), Matrix::Identity(2, 2)};
  wrapForTimeOffsets(pad, aug, -1);
  const MeasurementModelPtr gps_m = pad.candidates.front();
  const auto odo_m = calibrated(std::make_shared<OdometryTwist>(true, false), aug, CalibrationKind::kSpeedScale, 1u);
  const auto gyro_m =
      calibrated(std::make_shared<OdometryTwist>(false, true), aug, CalibrationKind::kBias, 1u);
  double px = 0.0, py = 0.0, yaw = 0.0, t_truth = 0.0;
  for (int k = 1; k * 0.02 <= seconds + 1e-9; ++k) {
    const double t = k * 0.02;
    while (t_truth < t - 1e-12) {  // truth integrated at 1 ms
      const double h = 1e-3, ym = yaw + 0.5 * h * d.yawRate(t_truth);
      px += h * d.speed(t_truth + 0.5 * h) * std::cos(ym);
      py += h * d.speed(t_truth + 0.5 * h) * std::sin(ym);
      yaw += h * d.yawRate(t_truth + 0.5 * h);
      t_truth += h;
    }
    dkff.addMeasurement(gyro, t, Measurement{{gyro_m}, Vector::Constant(1, d.yawRate(t) + Drive::kGyroBias + 0.002 * n01(rng)),
                                             Matrix::Identity(1, 1) * 4e-6});
    if (k % 2 == 0) {
      dkff.addMeasurement(odo, t, Measurement{{odo_m}, Vector::Constant(1, (1.0 + Drive::kScaleError) * d.speed(t) +
                                                               0.02 * n01(rng)),
                                              Matrix::Identity(1, 1) * 4e-4});
    }
    if (k % 10 == 0) {
      dkff.addMeasurement(gps, t, Measurement{{gps_m}, Vector2(px + 0.5 * n01(rng), py + 0.5 * n01(rng)),
                                              Matrix::Identity(2, 2) * 0.25});
    }
    dkff.processUntil(t);
  }
  Result r;
  r.x = dkff.state();
  r.P = dkff.covariance();
  const int s = aug->calibrationIndex(0), b = aug->calibrationIndex(1);
  r.scale_nees = std::pow(r.x(s) - Drive::kScaleError, 2) / r.P(s, s);
  r.bias_nees = std::pow(r.x(b) - Drive::kGyroBias, 2) / r.P(b, b);
  return r;
}

TEST(Calibration, DkffWithCalibrationStatesEqualsTheCentralizedFilter) {
  const Result dkff = run(false, 20.0, 5), central = run(true, 20.0, 5);
  EXPECT_LT((dkff.x - central.x).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((dkff.P - central.P).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Calibration, ScaleErrorAndGyroBiasConvergeWithHonestCovariance) {
  const auto aug = augmented(false);
  double scale_nees = 0.0, bias_nees = 0.0;
  const int runs = 5;
  for (int seed = 1; seed <= runs; ++seed) {
    const Result r = run(false, 90.0, seed);
    EXPECT_NEAR(r.x(aug->calibrationIndex(0)), Drive::kScaleError, 0.002) << "seed " << seed;
    EXPECT_NEAR(r.x(aug->calibrationIndex(1)), Drive::kGyroBias, 0.001) << "seed " << seed;
    scale_nees += r.scale_nees / runs;
    bias_nees += r.bias_nees / runs;
  }
  // Mean NEES of a scalar over 5 runs: chi2(5)/5, below 3.0 with probability 0.99.
  EXPECT_LT(scale_nees, 3.0);
  EXPECT_LT(bias_nees, 3.0);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
