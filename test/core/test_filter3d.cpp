// Filter3D: the analytic F against central finite differences, the process noise, and known motions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "dkff_localization/core/filter3d.h"
#include "motion_test_utils.h"

namespace dkff_localization {
namespace core {
namespace {

// Typical size of each state (c0 ~ 1e-3 1/m, c1 ~ 1e-5 1/m^2, the rest ~ 1).
Vector stateScale(const StateIndex& idx) {
  Vector scale = Vector::Ones(idx.size);
  if (StateIndex::has(idx.c0)) scale(idx.c0) = 1e-3;
  if (StateIndex::has(idx.c1)) scale(idx.c1) = 1e-5;
  return scale;
}

// Central differences with the step of each state scaled to its typical size.
template <typename Model>
Matrix finiteDifferenceF(const Model& f, const Vector& x, double dt) {
  const Vector scale = stateScale(f.index());
  Matrix J(x.size(), x.size());
  for (int j = 0; j < x.size(); ++j) {
    const double step = 1e-6 * scale(j);
    Vector xp = x, xm = x;
    xp(j) += step, xm(j) -= step;
    Matrix F, Q;
    f.predict(xp, dt, F, Q);
    f.predict(xm, dt, F, Q);
    J.col(j) = f.difference(xp, xm) / (2.0 * step);
  }
  return J;
}

MotionParams profile(VehicleProfile p) {
  MotionParams params;
  params.profile = p;
  return params;
}

TEST(Filter3D, JacobianMatchesFiniteDifferencesAtRandomStates) {
  std::mt19937 rng(7);
  const StateIndex idx = StateIndex::filter3d();
  for (VehicleProfile p : {VehicleProfile::kCar, VehicleProfile::kSkid}) {
    const Filter3D f(profile(p));
    for (double dt : {0.001, 0.02, 0.05, 0.13, 0.7, 2.5}) {
      for (int trial = 0; trial < 40; ++trial) {
        const Vector x = dkff_test_motion::randomVehicleState(idx, rng);
        Vector x1 = x;
        Matrix F, Q;
        f.predict(x1, dt, F, Q);
        const Matrix numeric = finiteDifferenceF(f, x, dt);
        // Compared per unit of each state's typical size, where roundoff and truncation are alike.
        const auto S = stateScale(f.index()).asDiagonal();
        EXPECT_TRUE(dkff_test_motion::near(F * S, numeric * S, 1e-6))
            << "profile " << toString(p) << " dt " << dt;
      }
    }
  }
}

TEST(Filter3D, ZeroAndInvalidTimeStepsChangeNothing) {
  const Filter3D f;
  std::mt19937 rng(3);
  const Vector x0 = dkff_test_motion::randomVehicleState(f.index(), rng);
  for (double dt : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    Vector x = x0;
    Matrix F, Q;
    f.predict(x, dt, F, Q);
    EXPECT_EQ(x, x0) << dt;
    EXPECT_TRUE(F.isIdentity(0.0));
    EXPECT_TRUE(Q.isZero(0.0));
  }
}

TEST(Filter3D, ProcessNoiseIsSymmetricPositiveSemidefiniteAndGrowsWithDt) {
  const Filter3D f;
  std::mt19937 rng(11);
  for (double dt : {0.01, 0.1, 1.0, 60.0}) {
    Vector x = dkff_test_motion::randomVehicleState(f.index(), rng);
    Matrix F, Q;
    f.predict(x, dt, F, Q);
    ASSERT_TRUE(x.allFinite() && F.allFinite() && Q.allFinite());
    EXPECT_TRUE(Q.isApprox(Q.transpose(), 1e-14));
    const Eigen::SelfAdjointEigenSolver<Matrix> es(Q);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff()) << dt;
  }
  // The position variance of white acceleration grows like q dt^3 / 3.
  Vector x = Vector::Zero(13);
  x(f.index().vx) = 10.0;
  Matrix F, Q1, Q2;
  Vector xa = x, xb = x;
  f.predict(xa, 1.0, F, Q1);
  f.predict(xb, 2.0, F, Q2);
  EXPECT_NEAR(Q1(0, 0), f.params().accel_psd_m2_s3 / 3.0, 0.02 * Q1(0, 0));
  EXPECT_NEAR(Q2(0, 0) / Q1(0, 0), 8.0, 0.2);
}

TEST(Filter3D, SplitPredictionsComposeExactly) {
  // Two predictions over 0.5 s use the same sub-steps as one over 1 s: F and Q must compose exactly.
  const Filter3D f;
  std::mt19937 rng(5);
  const Vector x0 = dkff_test_motion::randomVehicleState(f.index(), rng);
  Vector xa = x0, xb = x0;
  Matrix F, Q, F1, Q1, F2, Q2;
  f.predict(xa, 1.0, F, Q);
  f.predict(xb, 0.5, F1, Q1);
  f.predict(xb, 0.5, F2, Q2);
  EXPECT_LT(f.difference(xa, xb).norm(), 1e-9);
  EXPECT_TRUE(dkff_test_motion::near(F, F2 * F1, 1e-9));
  EXPECT_TRUE(dkff_test_motion::near(Q, F2 * Q1 * F2.transpose() + Q2, 1e-9));
}

TEST(Filter3D, DiscretizationConvergesWithTheSubStep) {
  MotionParams coarse, fine;
  coarse.max_step_s = 0.05;
  fine.max_step_s = 0.0025;
  const Filter3D fc(coarse), ff(fine);
  std::mt19937 rng(9);
  const Vector x0 = dkff_test_motion::randomVehicleState(fc.index(), rng);
  Vector xc = x0, xf = x0;
  Matrix Fc, Qc, Ff, Qf;
  fc.predict(xc, 1.0, Fc, Qc);
  ff.predict(xf, 1.0, Ff, Qf);
  EXPECT_LT((xc - xf).head<3>().norm(), 5e-3);  // [m] after 1 s at up to 15 m/s with 15 m/s side slip
  EXPECT_LT((Qc - Qf).norm(), 0.01 * Qf.norm());
}

TEST(Filter3D, SteadyBicycleTurnClosesTheCircle) {
  MotionParams params;
  params.max_step_s = 0.3;  // exactness does not depend on the step for a constant turn
  const Filter3D f(params);
  const StateIndex& i = f.index();
  const double u = 8.0, phi = 0.2;
  const double rate = u * std::tan(phi) / params.wheelbase_m;
  Vector x = Vector::Zero(13);
  x(i.x) = 3.0, x(i.y) = -2.0, x(i.yaw) = 0.4, x(i.phi) = phi, x(i.yaw_rate) = rate;
  x(i.vx) = u * std::cos(0.4), x(i.vy) = u * std::sin(0.4);
  const Vector x0 = x;
  // A quarter turn: the velocity has turned with the heading, the position is on the circle of radius u /
  // rate.
  Vector xq = x0;
  Matrix F, Q;
  f.predict(xq, 0.5 * M_PI / rate, F, Q);
  EXPECT_NEAR(xq(i.yaw), 0.4 + 0.5 * M_PI, 1e-9);
  EXPECT_NEAR(xq(i.vx), u * std::cos(xq(i.yaw)), 1e-9);
  EXPECT_NEAR(xq(i.vy), u * std::sin(xq(i.yaw)), 1e-9);
  const double radius = u / rate;
  const Vector2 center(3.0 - radius * std::sin(0.4), -2.0 + radius * std::cos(0.4));
  EXPECT_NEAR((Vector2(xq(i.x), xq(i.y)) - center).norm(), radius, 1e-9);
  f.predict(x, 2.0 * M_PI / rate, F, Q);
  EXPECT_NEAR(x(i.x), 3.0, 1e-8);
  EXPECT_NEAR(x(i.y), -2.0, 1e-8);
  EXPECT_NEAR(x(i.yaw_rate), rate, 1e-12);
}

TEST(Filter3D, ClimbFollowsTheVerticalClothoid) {
  const Filter3D f;
  const StateIndex& i = f.index();
  const double u = 10.0, alpha = 0.05;
  Vector x = Vector::Zero(13);
  x(i.vx) = u * std::cos(alpha), x(i.vz) = u * std::sin(alpha), x(i.alpha) = alpha;
  // Constant grade: z rises by u sin(alpha) t, the velocity keeps its direction.
  Vector xs = x;
  Matrix F, Q;
  f.predict(xs, 3.0, F, Q);
  EXPECT_NEAR(xs(i.z), 3.0 * u * std::sin(alpha), 1e-9);
  EXPECT_NEAR(xs(i.x), 3.0 * u * std::cos(alpha), 1e-9);
  EXPECT_NEAR(xs(i.alpha), alpha, 1e-12);
  // Clothoid: dc0/dt = c1 v (eq 3), and alpha_rate relaxes to c0 v (eq 4).
  x(i.c0) = 1e-3, x(i.c1) = 2e-5, x(i.alpha_rate) = 0.0;
  f.predict(x, 4.0, F, Q);
  EXPECT_NEAR(x(i.c0), 1e-3 + 2e-5 * u * 4.0, 1e-9);
  EXPECT_NEAR(x(i.alpha_rate), x(i.c0) * u, 0.02 * x(i.c0) * u);
  // The velocity stays aligned with the attitude (horizontal u cos(alpha), vertical u sin(alpha)).
  EXPECT_NEAR(std::atan2(x(i.vz), x(i.vx)), x(i.alpha), 1e-9);
}

TEST(Filter3D, CarYawRateRelaxesToTheBicycleRate) {
  const Filter3D f;
  const StateIndex& i = f.index();
  Vector x = Vector::Zero(13);
  x(i.vx) = 12.0, x(i.phi) = 0.05, x(i.yaw_rate) = 0.0;
  Matrix F, Q;
  f.predict(x, 10.0 * f.params().yaw_slip_time_constant_s, F, Q);
  EXPECT_NEAR(x(i.yaw_rate), 12.0 * std::tan(0.05) / f.params().wheelbase_m, 1e-4);
  EXPECT_NEAR(x(i.phi), 0.05, 1e-15);
}

TEST(Filter3D, SkidTurnsOnTheSpotAndIgnoresSteering) {
  const Filter3D f(profile(VehicleProfile::kSkid));
  const StateIndex& i = f.index();
  Vector x = Vector::Zero(13);
  x(i.yaw_rate) = 1.0, x(i.phi) = 0.3, x(i.x) = 1.0;
  Matrix F, Q;
  f.predict(x, 2.0, F, Q);
  EXPECT_NEAR(x(i.yaw), 2.0, 1e-12);
  EXPECT_NEAR(x(i.yaw_rate), 1.0, 1e-15);
  EXPECT_NEAR(x(i.x), 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(F(i.yaw_rate, i.phi), 0.0);
}

TEST(Filter3D, YawIsWrappedAndLongOutagesStayFinite) {
  const Filter3D f;
  const StateIndex& i = f.index();
  Vector x = Vector::Zero(13);
  x(i.vx) = 20.0, x(i.yaw) = 3.1, x(i.phi) = 0.1, x(i.yaw_rate) = 20.0 * std::tan(0.1) / 2.7;
  Matrix F, Q;
  f.predict(x, 3600.0, F, Q);  // an hour: capped sub-steps, still finite
  EXPECT_TRUE(x.allFinite() && F.allFinite() && Q.allFinite());
  EXPECT_GT(x(i.yaw), -M_PI);
  EXPECT_LE(x(i.yaw), M_PI);
  const Vector d = f.difference(x, x + Vector::Unit(13, i.yaw) * 2.0 * M_PI);
  EXPECT_NEAR(d.norm(), 0.0, 1e-12);
}

TEST(Filter3D, RejectsBadParameters) {
  MotionParams p;
  p.wheelbase_m = 0.0;
  EXPECT_THROW(Filter3D{p}, std::invalid_argument);
  p = MotionParams();
  p.accel_psd_m2_s3 = -1.0;
  EXPECT_THROW(Filter3D{p}, std::invalid_argument);
  p = MotionParams();
  p.yaw_slip_time_constant_s = std::nan("");
  EXPECT_THROW(Filter3D{p}, std::invalid_argument);
  p = MotionParams();
  p.max_climb_angle_rad = 2.0;
  EXPECT_NE(p.validate().find("max_climb_angle_rad"), std::string::npos);
  VehicleProfile vp = VehicleProfile::kCar;
  EXPECT_TRUE(vehicleProfileFromString("skid", vp));
  EXPECT_EQ(vp, VehicleProfile::kSkid);
  EXPECT_FALSE(vehicleProfileFromString("tank", vp));
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
