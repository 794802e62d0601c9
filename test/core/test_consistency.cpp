// Fault detection and exclusion (docs/MODEL.md): the local-vs-master statistic, the monitor's timers, a
// biased GPS excluded and re-admitted while another GPS supports the master, and a persistent GPS offset
// eventually accepted when nothing else measures position.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <memory>
#include <random>

#include "dkff_localization/core/consistency_monitor.h"
#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/gating.h"
#include "linear_test_system.h"
#include "vehicle_sim.h"

namespace dkff_localization {
namespace core {
namespace {

Matrix pseudoInverse(const Matrix& A) {
  const Eigen::JacobiSVD<Matrix> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vector s = svd.singularValues();
  for (int i = 0; i < s.size(); ++i) s(i) = s(i) > 1e-10 * s(0) ? 1.0 / s(i) : 0.0;
  return svd.matrixV() * s.asDiagonal() * svd.matrixU().transpose();
}

TEST(PsdPseudoInverse, MatchesTheSvdPseudoInverseOnRankDeficientMatrices) {
  std::mt19937 rng(3);
  for (int rank = 1; rank <= 6; ++rank) {
    const Matrix G = dkff_test_linear::randomMatrix(6, rank, rng);
    const Matrix A = G * G.transpose();
    const Vector x = G * dkff_test_linear::randomMatrix(rank, 1, rng);  // in the range of A
    int r = 0;
    const double q = psdPseudoInverseQuadratic(A, x, 1e-10, r);
    EXPECT_EQ(r, rank);
    EXPECT_NEAR(q, x.dot(pseudoInverse(A) * x), 1e-8 * (1.0 + q));
  }
  int r = 0;
  EXPECT_TRUE(std::isnan(
      psdPseudoInverseQuadratic(Matrix::Identity(2, 2) * std::nan(""), Vector::Ones(2), 1e-10, r)));
}

TEST(LocalMasterStatistic, EqualsTheStateSpaceTestAndTheStackedNis) {
  std::mt19937 rng(8);
  const int n = 6;
  const Matrix M = dkff_test_linear::randomSpd(n, rng, 0.5, 2.0);
  for (int d : {2, 3, 6, 9}) {  // fewer, as many and more measurement rows than states
    const Matrix H = dkff_test_linear::randomMatrix(d, n, rng);
    const Matrix R = dkff_test_linear::randomSpd(d, rng, 0.3, 1.0);
    const Vector r = dkff_test_linear::randomMatrix(d, 1, rng);
    const Matrix Y = H.transpose() * R.inverse() * H;
    const Vector y = H.transpose() * R.inverse() * r;
    const Matrix P = (M.inverse() + Y).inverse();
    const Vector dx = P * y;  // x_i - m
    int dof = 0;
    const double T = localMasterStatistic(Y, y, M, dof);
    EXPECT_EQ(dof, std::min(d, n));
    EXPECT_NEAR(T, dx.dot(pseudoInverse(M - P) * dx), 1e-6 * (1.0 + T)) << d;
    if (d <= n) {  // H of full row rank: the test is the NIS of the stacked innovation
      const Matrix S = H * M * H.transpose() + R;
      EXPECT_NEAR(T, r.dot(S.inverse() * r), 1e-8 * (1.0 + T));
    }
  }
}

TEST(ConsistencyMonitor, ExcludesAfterContinuousInconsistencyAndReadmitsAfterContinuousConsistency) {
  ConsistencyMonitor mon(ConsistencyMonitor::Config{true, 1.0, 2.0, 5.0});
  double t = 0.0;
  for (; t < 0.95; t += 0.1) EXPECT_FALSE(mon.record(t, false));
  EXPECT_FALSE(mon.record(t, true));  // an interruption restarts the timer
  t += 0.1;
  for (; t < 2.1; t += 0.1) EXPECT_FALSE(mon.record(t, false)) << t;
  EXPECT_TRUE(mon.record(2.2, false));  // 1.0 s after the first inconsistent epoch at 1.1 (plus roundoff)
  for (t = 2.3; t < 4.25; t += 0.1) EXPECT_TRUE(mon.record(t, true)) << t;
  EXPECT_FALSE(mon.record(4.4, true));  // 2.0 s after 2.3
  EXPECT_EQ(mon.timers().exclusions, 1u);
  ConsistencyMonitor off(ConsistencyMonitor::Config{false, 0.0, 0.0, 5.0});
  for (t = 0.0; t < 5.0; t += 0.1) EXPECT_FALSE(off.record(t, false));
}

TEST(ConsistencyMonitor, WindowedNisAverageAndRewind) {
  ConsistencyMonitor mon(ConsistencyMonitor::Config{true, 1.0, 1.0, 1.0});
  mon.addNis(0.0, 4.0, 2);
  mon.addNis(0.5, 2.0, 2);
  EXPECT_DOUBLE_EQ(mon.nisAverage(), 1.5);
  mon.addNis(1.2, 1.0, 1);  // the sample at 0.0 leaves the 1 s window
  EXPECT_DOUBLE_EQ(mon.nisAverage(), 1.0);
  mon.rewind(ConsistencyMonitor::Timers(), 1.0);  // forget the samples at or after 1.0: only 0.5 is left
  EXPECT_DOUBLE_EQ(mon.nisAverage(), 1.0);
  mon.addNis(1.1, 6.0, 2);  // re-filtered: (2 + 6) / (2 + 2)
  EXPECT_DOUBLE_EQ(mon.nisAverage(), 2.0);
  mon.clear();
  EXPECT_DOUBLE_EQ(mon.nisAverage(), 0.0);
}

// A car on a flat road (Filter2D) with linear test sensors: GPS x y, map velocity, heading.
class FaultScenario : public ::testing::Test {
 protected:
  struct Input {
    int id;
    std::shared_ptr<LinearMeasurement> model;
    Matrix R;
    double period_s, phase_s;
  };

  void SetUp() override {
    model_ = std::make_shared<Filter2D>();
    const StateIndex& i = model_->index();
    x0_ = Vector::Zero(7);
    x0_(i.vx) = 10.0 * std::cos(0.3), x0_(i.vy) = 10.0 * std::sin(0.3), x0_(i.yaw) = 0.3;
    x0_(i.phi) = 0.01, x0_(i.yaw_rate) = 10.0 * std::tan(0.01) / 2.7;
    gps_ = std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.x, i.y}));
    vel_ = std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.vx, i.vy}));
    heading_ = std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.yaw}, {0}));
  }

  int add(const std::string& name, const std::shared_ptr<LinearMeasurement>& m, const Matrix& R,
          double period, double phase) {
    LocalFilterConfig lc;
    lc.name = name;
    lc.exclusion_time_s = 2.0;
    lc.readmission_time_s = 2.0;
    lc.max_exclusion_time_s = 10.0;
    const int id = dkff_->addLocalFilter(lc);
    inputs_.push_back(Input{id, m, R, period, phase});
    return id;
  }

  // Runs to t_end with the truth stepping at 100 Hz; bias(t, id) is added to each measurement.
  template <typename Bias, typename Check>
  void run(double t_end, Bias bias, Check check) {
    dkff_test_sim::Truth truth(*model_, x0_, 42);
    ASSERT_TRUE(dkff_->initialize(0.0, x0_, Matrix::Identity(7, 7) * 0.01));
    const double dt = 0.01;
    for (int k = 1; k * dt <= t_end + 1e-9; ++k) {
      const double t = k * dt;
      truth.step(dt);
      for (const Input& in : inputs_) {
        const double phase = std::fmod(t - in.phase_s + 1e-9, in.period_s);
        if (phase > 1e-6) continue;
        const Vector z = truth.measure(*in.model, in.R) + bias(t, in.id);
        dkff_->addMeasurement(in.id, t, Measurement{{in.model}, z, in.R});
      }
      dkff_->processUntil(t);
      check(t, truth.x());
    }
  }

  // NEES of the position predicted to t (the filter's state is at its last epoch).
  double positionNees(double t, const Vector& truth) const {
    Vector x;
    Matrix P;
    dkff_->predicted(t, x, P);
    const Vector e = (truth - x).head<2>();
    return e.dot(P.topLeftCorner<2, 2>().ldlt().solve(e));
  }

  std::shared_ptr<Filter2D> model_;
  std::unique_ptr<Dkff> dkff_ = nullptr;
  Vector x0_;
  std::shared_ptr<LinearMeasurement> gps_, vel_, heading_;
  std::vector<Input> inputs_;
};

TEST_F(FaultScenario, BiasedGpsIsExcludedWhileTheOtherGpsHoldsTheEstimateAndReadmittedAfterwards) {
  dkff_ = std::make_unique<Dkff>(model_);
  const int gps_a = add("gps_a", gps_, Matrix::Identity(2, 2) * 0.25, 0.1, 0.0);
  const int gps_b = add("gps_b", gps_, Matrix::Identity(2, 2) * 0.25, 0.1, 0.05);
  add("velocity", vel_, Matrix::Identity(2, 2) * 0.01, 0.05, 0.0);
  add("heading", heading_, Matrix::Identity(1, 1) * 4e-4, 0.1, 0.0);
  // GPS B is 10 m (20 sigma) off in x from 10 s to 25 s, longer than max_exclusion_time_s.
  const auto bias = [&](double t, int id) {
    Vector b = Vector::Zero(id == gps_b || id == gps_a ? 2 : (id == 3 ? 1 : 2));
    if (id == gps_b && t >= 10.0 && t < 25.0) b(0) = 10.0;
    return b;
  };
  double excluded_at = -1.0, readmitted_at = -1.0, worst_nees = 0.0;
  const double nees_bound = chiSquareQuantile(0.9999, 2);
  run(40.0, bias, [&](double t, const Vector& truth) {
    const bool excluded = dkff_->stats(gps_b).excluded;
    if (excluded && excluded_at < 0.0) excluded_at = t;
    if (!excluded && excluded_at > 0.0 && readmitted_at < 0.0) readmitted_at = t;
    if (t < 10.0) {
      EXPECT_FALSE(excluded) << t;
    }
    if (t > 1.0) worst_nees = std::max(worst_nees, positionNees(t, truth));
  });
  EXPECT_GE(excluded_at, 12.0 - 0.06);  // exclusion_time_s after the first biased fix
  EXPECT_LE(excluded_at, 12.0 + 0.15);
  EXPECT_GE(readmitted_at, 27.0 - 0.06);  // readmission_time_s after the first good fix
  EXPECT_LE(readmitted_at, 27.0 + 0.15);
  EXPECT_FALSE(dkff_->stats(gps_b).excluded);
  EXPECT_EQ(dkff_->stats(gps_b).exclusions, 1u);
  EXPECT_EQ(dkff_->stats(gps_b).forced_readmissions, 0u);  // GPS A supports the master all along
  EXPECT_EQ(dkff_->stats(gps_a).exclusions, 0u);
  EXPECT_LT(worst_nees, nees_bound) << "the estimate must stay consistent";
  RecordProperty("worst_position_nees", std::to_string(worst_nees));

  EXPECT_GT(dkff_->stats(gps_b).rejected_gate, 100u);
}

TEST_F(FaultScenario, PersistentGpsOffsetIsEventuallyAcceptedWhenNothingElseMeasuresPosition) {
  dkff_ = std::make_unique<Dkff>(model_);
  const int gps = add("gps", gps_, Matrix::Identity(2, 2) * 0.25, 0.1, 0.0);
  add("velocity", vel_, Matrix::Identity(2, 2) * 0.01, 0.05, 0.0);
  add("heading", heading_, Matrix::Identity(1, 1) * 4e-4, 0.1, 0.0);
  const auto bias = [&](double t, int id) {
    Vector b = Vector::Zero(id == 2 ? 1 : 2);
    if (id == gps && t >= 10.0) b(0) = 10.0;  // e.g. the master drifted, or the GPS datum changed for good
    return b;
  };
  double excluded_at = -1.0, forced_at = -1.0;
  run(40.0, bias, [&](double t, const Vector& truth) {
    const LocalFilterStats& s = dkff_->stats(gps);
    if (s.excluded && excluded_at < 0.0) excluded_at = t;
    if (s.forced_readmissions > 0 && forced_at < 0.0) forced_at = t;
    if (t > 30.0) {
      Vector x;
      Matrix P;
      dkff_->predicted(t, x, P);
      EXPECT_LT(std::abs(x(0) - (truth(0) + 10.0)), 1.5) << t;
    }
  });
  EXPECT_NEAR(excluded_at, 12.0, 0.15);
  EXPECT_NEAR(forced_at, 22.0, 0.15);  // max_exclusion_time_s after the exclusion
  EXPECT_FALSE(dkff_->stats(gps).excluded);
  EXPECT_EQ(dkff_->stats(gps).forced_readmissions, 1u);
  EXPECT_TRUE(dkff_->state().allFinite());
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
