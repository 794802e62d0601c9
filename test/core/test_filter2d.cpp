// Filter2D: the analytic F against central finite differences, and its equality with Filter3D on a flat road.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dkff_localization/core/filter2d.h"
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

constexpr int kFull[7] = {0, 1, 3, 4, 6, 7, 10};

TEST(Filter2D, JacobianMatchesFiniteDifferencesAtRandomStates) {
  std::mt19937 rng(17);
  for (VehicleProfile p : {VehicleProfile::kCar, VehicleProfile::kSkid}) {
    MotionParams params;
    params.profile = p;
    const Filter2D f(params);
    for (double dt : {0.005, 0.05, 0.31, 3.0}) {
      for (int trial = 0; trial < 40; ++trial) {
        const Vector x = dkff_test_motion::randomVehicleState(f.index(), rng);
        Vector x1 = x;
        Matrix F, Q;
        f.predict(x1, dt, F, Q);
        const Matrix numeric = finiteDifferenceF(f, x, dt);
        // Compared per unit of each state's typical size, where roundoff and truncation are alike.
        const auto S = stateScale(f.index()).asDiagonal();
        EXPECT_TRUE(dkff_test_motion::near(F * S, numeric * S, 1e-6)) << toString(p) << " dt " << dt;
      }
    }
  }
}

TEST(Filter2D, EqualsFilter3DOnAFlatRoad) {
  std::mt19937 rng(23);
  const Filter2D f2;
  const Filter3D f3;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector x2 = dkff_test_motion::randomVehicleState(f2.index(), rng);
    Vector x3 = Vector::Zero(13);
    for (int i = 0; i < 7; ++i) x3(kFull[i]) = x2(i);
    Vector y2 = x2, y3 = x3;
    Matrix F2, Q2, F3, Q3;
    f2.predict(y2, 0.4, F2, Q2);
    f3.predict(y3, 0.4, F3, Q3);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(y2(i), y3(kFull[i]), 1e-12);
    }
    EXPECT_NEAR(y3(2), 0.0, 1e-15);  // z stays on the plane
    EXPECT_NEAR(y3(5), 0.0, 1e-15);  // vz
    // One sub-step: the covariance blocks agree directly (several: the 3D one includes vertical couplings
    // through alpha, which the flat road holds at zero).
    Vector z2 = x2, z3 = x3;
    f2.predict(z2, 0.04, F2, Q2);
    f3.predict(z3, 0.04, F3, Q3);
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        EXPECT_NEAR(F2(i, j), F3(kFull[i], kFull[j]), 1e-12);
        EXPECT_NEAR(Q2(i, j), Q3(kFull[i], kFull[j]), 1e-15);
      }
    }
  }
}

TEST(Filter2D, ReverseDrivingTurnsTheOtherWay) {
  const Filter2D f;
  const StateIndex& i = f.index();
  Vector x = Vector::Zero(7);
  x(i.vx) = -3.0, x(i.phi) = 0.2;  // reversing with the wheels turned left
  Matrix F, Q;
  f.predict(x, 20.0 * f.params().yaw_slip_time_constant_s, F, Q);  // the yaw slip has relaxed
  EXPECT_LT(x(i.yaw_rate), 0.0);
  EXPECT_NEAR(x(i.yaw_rate), -3.0 * std::tan(0.2) / 2.7, 1e-6);
  EXPECT_LT(x(i.vx) * std::cos(x(i.yaw)) + x(i.vy) * std::sin(x(i.yaw)), 0.0);  // still backwards
}

TEST(Filter2D, ZeroDtAndWrongSizesAreHarmless) {
  const Filter2D f;
  Vector x = Vector::Ones(7);
  Matrix F, Q;
  f.predict(x, 0.0, F, Q);
  EXPECT_EQ(x, Vector::Ones(7));
  EXPECT_TRUE(F.isIdentity(0.0));
  Vector wrong = Vector::Ones(5);
  f.predict(wrong, 1.0, F, Q);
  EXPECT_EQ(wrong, Vector::Ones(5));
  EXPECT_EQ(F.rows(), 7);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
