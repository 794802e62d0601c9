// THE core property (docs/MODEL.md): in the linear Gaussian case the DKFF (local filters eq 19/20 with
// the master prior fed back, master eq 21 over the contributing filters) equals the centralized Kalman filter
// that processes the same measurements, for 1-6 local filters with random asynchronous availability.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/linear_measurement.h"
#include "linear_test_system.h"
#include "motion_test_utils.h"

namespace dkff_localization {
namespace core {
namespace {

using dkff_test_linear::CentralKf;
using dkff_test_linear::LinearMotion;
using dkff_test_linear::randomMatrix;
using dkff_test_linear::randomSpd;

struct Sensor {
  int filter;
  std::shared_ptr<LinearMeasurement> model;
  Matrix R;
  double availability;  // chance of a measurement at a tick
};

struct Fused {
  std::shared_ptr<LinearMeasurement> model;
  Vector z;
  Matrix R;
};

// Runs one random system through the DKFF and the centralized KF and compares them after every epoch.
void runRandomSystem(int n, int num_filters, int max_iterations, std::mt19937& rng, int ticks = 60) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto motion = std::make_shared<LinearMotion>(randomMatrix(n, n, rng, 0.3), randomSpd(n, rng, 0.05, 0.5));
  Dkff dkff(motion);
  std::vector<Sensor> sensors;
  for (int f = 0; f < num_filters; ++f) {
    LocalFilterConfig lc;
    lc.name = "filter" + std::to_string(f);
    lc.gate_probability = 0.0;  // no gate: both filters must use every measurement
    lc.fault_exclusion = false;
    lc.max_iterations = max_iterations;
    ASSERT_EQ(dkff.addLocalFilter(lc), f);
    const int num_models = 1 + static_cast<int>(u01(rng) * 2.0);  // a filter may own several sensors
    for (int k = 0; k < num_models; ++k) {
      const int d = 1 + static_cast<int>(u01(rng) * 3.0);
      sensors.push_back(
          Sensor{f, std::make_shared<LinearMeasurement>(randomMatrix(d, n, rng), randomMatrix(d, 1, rng)),
                 randomSpd(d, rng, 0.2, 2.0), 0.2 + 0.7 * u01(rng)});
    }
  }
  const Vector x0 = randomMatrix(n, 1, rng);
  const Matrix P0 = randomSpd(n, rng, 0.5, 5.0);
  ASSERT_TRUE(dkff.initialize(0.0, x0, P0));
  CentralKf kf{motion.get(), 0.0, x0, P0};

  Vector truth = x0 + P0.llt().matrixL() * randomMatrix(n, 1, rng);
  double t = 0.0;
  int epochs = 0;
  for (int tick = 0; tick < ticks; ++tick) {
    const double dt = 0.01 + 0.2 * u01(rng);  // asynchronous: random gaps; some ticks carry no data
    t += dt;
    truth = motion->transition(dt) * truth;
    std::vector<Fused> fused;
    for (const Sensor& s : sensors) {
      if (u01(rng) > s.availability) continue;
      const int d = s.model->dimension();
      Vector h;
      Matrix H;
      s.model->evaluate(truth, motion->index(), h, H);
      const Vector z = h + s.R.llt().matrixL() * randomMatrix(d, 1, rng);
      ASSERT_TRUE(dkff.addMeasurement(s.filter, t, Measurement{{s.model}, z, s.R}));
      fused.push_back(Fused{s.model, z, s.R});
    }
    dkff.processUntil(t);
    if (fused.empty()) continue;
    ++epochs;
    // The centralized filter: stack every measurement of the epoch, residual at its own prior.
    kf.predictTo(t);
    int rows = 0;
    for (const Fused& f : fused) rows += f.model->dimension();
    Matrix H_all = Matrix::Zero(rows, n), R_all = Matrix::Zero(rows, rows);
    Vector r_all(rows);
    int row = 0;
    for (const Fused& f : fused) {
      const int d = f.model->dimension();
      Vector h;
      Matrix H;
      f.model->evaluate(kf.x, motion->index(), h, H);
      H_all.middleRows(row, d) = H;
      R_all.block(row, row, d, d) = f.R;
      r_all.segment(row, d) = f.z - h;
      row += d;
    }
    kf.update(H_all, R_all, r_all);
    ASSERT_NEAR(dkff.time(), t, 1e-12);
    ASSERT_TRUE(dkff_test_motion::near(dkff.state(), kf.x, 1e-9)) << "n " << n << " filters " << num_filters;
    ASSERT_TRUE(dkff_test_motion::near(dkff.covariance(), kf.P, 1e-9))
        << "n " << n << " filters " << num_filters;
  }
  EXPECT_GT(epochs, ticks / 5);  // enough fused epochs to mean something
  for (int f = 0; f < num_filters; ++f) {
    EXPECT_EQ(dkff.stats(f).rejected_gate + dkff.stats(f).rejected_invalid, 0u);
  }
}

TEST(DkffEqualsKalmanFilter, RandomLinearGaussianSystemsWithOneToSixLocalFilters) {
  std::mt19937 rng(2024);
  for (int num_filters = 1; num_filters <= 6; ++num_filters) {
    for (int n : {2, 5, 7, 13}) {  // 7 and 13 take the fixed-size path, the others the dynamic one
      for (int trial = 0; trial < 3; ++trial) {
        SCOPED_TRACE(testing::Message() << "filters " << num_filters << " n " << n << " trial " << trial);
        runRandomSystem(n, num_filters, 1, rng);
        if (HasFatalFailure()) return;
      }
    }
  }
}

TEST(DkffEqualsKalmanFilter, IteratedLinearizationChangesNothingForLinearModels) {
  std::mt19937 rng(77);
  for (int num_filters : {1, 3, 6}) {
    SCOPED_TRACE(testing::Message() << "filters " << num_filters);
    runRandomSystem(7, num_filters, 4, rng);
    if (HasFatalFailure()) return;
  }
}

TEST(DkffEqualsKalmanFilter, EquationTwentyOneLiterallyForTwoFilters) {
  // The master's well-conditioned form against the paper's eq 19-21 evaluated with explicit inverses.
  std::mt19937 rng(5);
  const int n = 4;
  auto motion = std::make_shared<LinearMotion>(Matrix::Zero(n, n), Matrix::Identity(n, n) * 1e-3);
  Dkff dkff(motion);
  LocalFilterConfig lc;
  lc.gate_probability = 0.0;
  lc.fault_exclusion = false;
  dkff.addLocalFilter(lc);
  dkff.addLocalFilter(lc);
  const Vector m = randomMatrix(n, 1, rng);
  const Matrix M = randomSpd(n, rng, 0.5, 3.0);
  ASSERT_TRUE(dkff.initialize(1.0, m, M));
  auto h1 = std::make_shared<LinearMeasurement>(randomMatrix(2, n, rng));
  auto h2 = std::make_shared<LinearMeasurement>(randomMatrix(3, n, rng));
  const Matrix R1 = randomSpd(2, rng, 0.3, 1.0), R2 = randomSpd(3, rng, 0.3, 1.0);
  const Vector z1 = randomMatrix(2, 1, rng), z2 = randomMatrix(3, 1, rng);
  dkff.addMeasurement(0, 1.0, Measurement{{h1}, z1, R1});
  dkff.addMeasurement(1, 1.0, Measurement{{h2}, z2, R2});
  dkff.processUntil(1.0);
  const Matrix Mi = M.inverse();
  const Matrix P1 = (Mi + h1->H().transpose() * R1.inverse() * h1->H()).inverse();  // eq 19
  const Vector x1 = P1 * (Mi * m + h1->H().transpose() * R1.inverse() * z1);
  const Matrix P2 = (Mi + h2->H().transpose() * R2.inverse() * h2->H()).inverse();  // eq 20
  const Vector x2 = P2 * (Mi * m + h2->H().transpose() * R2.inverse() * z2);
  const Matrix P = (P1.inverse() + P2.inverse() - Mi).inverse();  // eq 21
  const Vector x = P * (P1.inverse() * x1 + P2.inverse() * x2 - Mi * m);
  EXPECT_TRUE(dkff_test_motion::near(dkff.state(), x, 1e-10));
  EXPECT_TRUE(dkff_test_motion::near(dkff.covariance(), P, 1e-10));
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
