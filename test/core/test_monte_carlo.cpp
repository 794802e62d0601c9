// A small Monte Carlo drive: the truth follows Filter2D/Filter3D with the model's own process noise, linear
// position/velocity/attitude sensors observe it; the DKFF's time-averaged NEES must lie in its 99% chi-square
// band, and a 20-sigma outlier must be rejected by the gate.
#include <gtest/gtest.h>

#include <memory>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/core/gating.h"
#include "vehicle_sim.h"

namespace dkff_localization {
namespace core {
namespace {

struct Sensor {
  std::shared_ptr<LinearMeasurement> model;
  Matrix R;
  int every;  // truth steps of 10 ms between measurements
};

std::vector<Sensor> sensorsFor(const StateIndex& i) {
  const int n = i.size;
  std::vector<Sensor> s;
  const bool is3d = StateIndex::has(i.z);
  std::vector<int> pos = {i.x, i.y}, vel = {i.vx, i.vy};
  if (is3d) pos.push_back(i.z), vel.push_back(i.vz);
  const int dp = static_cast<int>(pos.size());
  s.push_back({std::make_shared<LinearMeasurement>(LinearMeasurement::selection(n, pos)),
               Matrix::Identity(dp, dp) * 0.25, 10});  // GPS, 0.5 m, 10 Hz
  s.push_back({std::make_shared<LinearMeasurement>(LinearMeasurement::selection(n, vel)),
               Matrix::Identity(dp, dp) * 0.01, 5});  // velocity, 0.1 m/s, 20 Hz
  s.push_back({std::make_shared<LinearMeasurement>(LinearMeasurement::selection(n, {i.yaw}, {0})),
               Matrix::Identity(1, 1) * 4e-4, 10});  // heading, 0.02 rad
  s.push_back({std::make_shared<LinearMeasurement>(LinearMeasurement::selection(n, {i.phi})),
               Matrix::Identity(1, 1) * 1e-4, 10});  // steering angle, 0.01 rad
  if (is3d) {
    s.push_back({std::make_shared<LinearMeasurement>(LinearMeasurement::selection(n, {i.alpha})),
                 Matrix::Identity(1, 1) * 1e-4, 10});  // climb angle, 0.01 rad
    Matrix H = Matrix::Zero(1, n);                     // road height 20 m ahead, eq 10
    H(0, i.c0) = 20.0 * 20.0 / 2.0, H(0, i.c1) = 20.0 * 20.0 * 20.0 / 6.0;
    s.push_back({std::make_shared<LinearMeasurement>(H), Matrix::Identity(1, 1) * 0.0025, 10});
  }
  return s;
}

Vector startState(const StateIndex& i) {
  Vector x = Vector::Zero(i.size);
  x(i.vx) = 12.0 * std::cos(0.5), x(i.vy) = 12.0 * std::sin(0.5), x(i.yaw) = 0.5;
  x(i.phi) = 0.02, x(i.yaw_rate) = 12.0 * std::tan(0.02) / 2.7;
  if (StateIndex::has(i.alpha)) {
    x(i.alpha) = 0.03, x(i.c0) = 2e-4, x(i.alpha_rate) = 12.0 * 2e-4;
    x(i.vx) *= std::cos(0.03), x(i.vy) *= std::cos(0.03), x(i.vz) = 12.0 * std::sin(0.03);
  }
  return x;
}

Matrix startCovariance(const StateIndex& i) {
  Vector d = Vector::Constant(i.size, 0.01);
  if (StateIndex::has(i.c0)) d(i.c0) = 1e-8, d(i.c1) = 1e-12;
  return d.asDiagonal();
}

// Mean NEES over runs x sample times; checks it against the two-sided 99% band of the mean of N chi2(n).
void checkNees(std::shared_ptr<const MotionModel> model, int runs, double seconds) {
  const StateIndex& idx = model->index();
  const std::vector<Sensor> sensors = sensorsFor(idx);
  double sum = 0.0;
  int samples = 0;
  for (int run = 0; run < runs; ++run) {
    Dkff dkff(model);
    for (std::size_t k = 0; k < sensors.size(); ++k) dkff.addLocalFilter(LocalFilterConfig());
    const Vector x0 = startState(idx);
    const Matrix P0 = startCovariance(idx);
    dkff_test_sim::Truth truth(*model, x0, 1000 + run);
    truth.x() += truth.sampleGaussian(P0);  // the truth is a sample of the prior
    ASSERT_TRUE(dkff.initialize(0.0, x0, P0));
    const int steps = static_cast<int>(seconds * 100.0);
    for (int k = 1; k <= steps; ++k) {
      const double t = 0.01 * k;
      truth.step(0.01);
      for (std::size_t s = 0; s < sensors.size(); ++s) {
        if (k % sensors[s].every != 0) continue;
        dkff.addMeasurement(
            static_cast<int>(s), t,
            Measurement{{sensors[s].model}, truth.measure(*sensors[s].model, sensors[s].R), sensors[s].R});
      }
      dkff.processUntil(t);
      if (k % 100 == 0 && k >= 200) {  // once a second, after the start-up
        ASSERT_NEAR(dkff.time(), t, 1e-9);
        sum += dkff_test_sim::nees(*model, dkff.state(), dkff.covariance(), truth.x());
        ++samples;
      }
    }
  }
  const int n = idx.size;
  const double mean = sum / samples;
  const double lo = chiSquareQuantile(0.005, samples * n) / samples;
  const double hi = chiSquareQuantile(0.995, samples * n) / samples;
  ::testing::Test::RecordProperty("mean_nees_" + model->name(), std::to_string(mean));
  EXPECT_GT(mean, lo) << model->name() << " mean NEES " << mean << " band [" << lo << ", " << hi << "]";
  EXPECT_LT(mean, hi) << model->name() << " mean NEES " << mean << " band [" << lo << ", " << hi << "]";
}

TEST(MonteCarlo, Filter2DTimeAveragedNeesIsInsideIts99PercentBand) {
  MotionParams p;
  p.steering_rate_psd_rad2_s = 1e-3;
  checkNees(std::make_shared<Filter2D>(p), 20, 20.0);
}

TEST(MonteCarlo, Filter3DTimeAveragedNeesIsInsideIts99PercentBand) {
  MotionParams p;
  p.steering_rate_psd_rad2_s = 1e-3;
  checkNees(std::make_shared<Filter3D>(p), 20, 20.0);
}

TEST(MonteCarlo, TwentySigmaOutlierIsRejectedByTheGate) {
  // Two identical filters; one also receives a 20-sigma GPS outlier. Rejected means: as if it never came.
  auto model = std::make_shared<Filter2D>();
  const StateIndex& idx = model->index();
  const std::vector<Sensor> sensors = sensorsFor(idx);
  Dkff dkff(model), twin(model);
  for (std::size_t k = 0; k < sensors.size(); ++k) dkff.addLocalFilter(LocalFilterConfig());
  for (std::size_t k = 0; k < sensors.size(); ++k) twin.addLocalFilter(LocalFilterConfig());
  dkff_test_sim::Truth truth(*model, startState(idx), 7);
  ASSERT_TRUE(dkff.initialize(0.0, startState(idx), startCovariance(idx)));
  ASSERT_TRUE(twin.initialize(0.0, startState(idx), startCovariance(idx)));
  for (int k = 1; k <= 1500; ++k) {
    const double t = 0.01 * k;
    truth.step(0.01);
    const std::uint64_t rejected_before = dkff.stats(0).rejected_gate;
    for (std::size_t s = 0; s < sensors.size(); ++s) {
      if (k % sensors[s].every != 0) continue;
      const Vector z = truth.measure(*sensors[s].model, sensors[s].R);
      dkff.addMeasurement(static_cast<int>(s), t, Measurement{{sensors[s].model}, z, sensors[s].R});
      twin.addMeasurement(static_cast<int>(s), t, Measurement{{sensors[s].model}, z, sensors[s].R});
    }
    if (k == 1000) {  // a second fix in the same epoch, 20 sigma lateral
      Vector outlier = truth.measure(*sensors[0].model, sensors[0].R);
      outlier(1) += 20.0 * 0.5;
      dkff.addMeasurement(0, t, Measurement{{sensors[0].model}, outlier, sensors[0].R});
    }
    dkff.processUntil(t + 0.009);
    twin.processUntil(t + 0.009);
    if (k == 1000) {
      EXPECT_EQ(dkff.stats(0).rejected_gate, rejected_before + 1);
    }
    if (k >= 1000) {
      Vector a, b;
      Matrix Pa, Pb;
      dkff.predicted(t + 0.009, a, Pa);
      twin.predicted(t + 0.009, b, Pb);
      ASSERT_LT((a - b).norm(), 1e-9) << "the estimate must not move towards the outlier";
      ASSERT_LT((Pa - Pb).norm(), 1e-9);
    }
  }
  EXPECT_EQ(dkff.stats(0).used, twin.stats(0).used);
  EXPECT_FALSE(dkff.stats(0).excluded);  // one outlier is no fault
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
