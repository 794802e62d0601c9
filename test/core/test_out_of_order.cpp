// Time ordering: measurements shuffled within the out-of-order window give exactly the in-order result (the
// filter rewinds to a saved epoch and re-filters, local-filter monitors included); older ones are dropped and
// counted; the history stays bounded by the window, and so does the memory it keeps.
#include <gtest/gtest.h>

#include <malloc.h>

#include <algorithm>
#include <memory>
#include <random>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "motion_test_utils.h"
#include "vehicle_sim.h"

namespace dkff_localization {
namespace core {
namespace {

struct Recorded {
  double t_s;
  int filter;
  Vector z;
  Matrix R;
  double arrival_s;
};

class OutOfOrder : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = std::make_shared<Filter2D>();
    const StateIndex& i = model_->index();
    x0_ = Vector::Zero(7);
    x0_(i.vx) = 8.0, x0_(i.phi) = 0.03, x0_(i.yaw_rate) = 8.0 * std::tan(0.03) / 2.7;
    models_ = {std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.x, i.y})),
               std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.x, i.y})),
               std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.vx, i.vy})),
               std::make_shared<LinearMeasurement>(LinearMeasurement::selection(7, {i.yaw}, {0}))};
    noise_ = {Matrix::Identity(2, 2) * 0.25, Matrix::Identity(2, 2) * 0.25, Matrix::Identity(2, 2) * 0.01,
              Matrix::Identity(1, 1) * 4e-4};
    // 12 s of data at 10/10/20/10 Hz with odd phases; GPS 1 is 8 m off from 4 s to 7 s (exclusion,
    // readmission).
    dkff_test_sim::Truth truth(*model_, x0_, 99);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> delay(0.0, 0.45);
    const int period[4] = {10, 10, 5, 10}, phase[4] = {0, 3, 1, 7};
    for (int k = 1; k <= 1200; ++k) {
      truth.step(0.01);
      for (int f = 0; f < 4; ++f) {
        if (k % period[f] != phase[f] % period[f]) continue;
        const double t = 0.01 * k;
        Vector z = truth.measure(*models_[f], noise_[f]);
        if (f == 1 && t >= 4.0 && t < 7.0) z(0) += 8.0;
        data_.push_back(Recorded{t, f, z, noise_[f], t + delay(rng)});
      }
    }
  }

  std::unique_ptr<Dkff> makeFilter() const {
    DkffConfig c;
    c.out_of_order_window_s = 0.5;
    auto d = std::make_unique<Dkff>(model_, c);
    for (int f = 0; f < 4; ++f) {
      LocalFilterConfig lc;
      lc.name = "f" + std::to_string(f);
      lc.exclusion_time_s = 1.0;
      lc.readmission_time_s = 1.0;
      d->addLocalFilter(lc);
    }
    d->initialize(0.0, x0_, Matrix::Identity(7, 7) * 0.01);
    return d;
  }

  // Feeds the data in order of `arrival` (ties keep stamp order), calling processUntil every 10 ms of
  // arrival.
  std::unique_ptr<Dkff> feed(bool shuffled, std::size_t* max_history = nullptr) const {
    std::vector<Recorded> order = data_;
    if (shuffled) {
      std::stable_sort(order.begin(), order.end(),
                       [](const Recorded& a, const Recorded& b) { return a.arrival_s < b.arrival_s; });
    }
    auto d = makeFilter();
    std::size_t next = 0;
    for (int k = 1; k <= 1300; ++k) {
      const double now = 0.01 * k + 1e-9;
      while (next < order.size() && (shuffled ? order[next].arrival_s : order[next].t_s) <= now) {
        const Recorded& r = order[next++];
        EXPECT_TRUE(d->addMeasurement(r.filter, r.t_s, Measurement{{models_[r.filter]}, r.z, r.R}));
      }
      d->processUntil(now);
      if (max_history != nullptr) *max_history = std::max(*max_history, d->statistics().history_epochs);
    }
    return d;
  }

  std::shared_ptr<Filter2D> model_;
  Vector x0_;
  std::vector<std::shared_ptr<LinearMeasurement>> models_;
  std::vector<Matrix> noise_;
  std::vector<Recorded> data_;
};

TEST_F(OutOfOrder, ShuffledWithinTheWindowEqualsInOrder) {
  std::size_t max_history = 0;
  const auto in_order = feed(false);
  const auto shuffled = feed(true, &max_history);
  EXPECT_GT(shuffled->statistics().refilters, 100u);
  EXPECT_EQ(in_order->statistics().refilters, 0u);
  EXPECT_NEAR(shuffled->time(), in_order->time(), 1e-12);
  EXPECT_TRUE(dkff_test_motion::near(shuffled->state(), in_order->state(), 1e-9));
  EXPECT_TRUE(dkff_test_motion::near(shuffled->covariance(), in_order->covariance(), 1e-9));
  for (int f = 0; f < 4; ++f) {
    const LocalFilterStats &a = shuffled->stats(f), &b = in_order->stats(f);
    EXPECT_EQ(a.used, b.used) << f;
    EXPECT_EQ(a.rejected_gate, b.rejected_gate) << f;
    EXPECT_EQ(a.exclusions, b.exclusions) << f;
    EXPECT_EQ(a.excluded, b.excluded) << f;
    EXPECT_EQ(a.dropped_late, 0u);
    EXPECT_NEAR(a.nis, b.nis, 1e-9 * (1.0 + b.nis)) << f;
    EXPECT_NEAR(a.nis_average, b.nis_average, 1e-9) << f;
    EXPECT_NEAR(a.consistency, b.consistency, 1e-9 * (1.0 + b.consistency)) << f;
  }
  EXPECT_EQ(in_order->stats(1).exclusions, 1u);  // the biased GPS was excluded once, in both runs
  // Memory: the history holds at most the epochs of one window (epochs every 10 ms at most here).
  EXPECT_LE(max_history, 0.5 / 0.01 + 2);
  RecordProperty("max_history_epochs", static_cast<int>(max_history));
  RecordProperty("refilters", static_cast<int>(shuffled->statistics().refilters));
}

TEST_F(OutOfOrder, TooOldMeasurementsAreDroppedAndCounted) {
  auto d = makeFilter();
  for (const Recorded& r : data_) {
    if (r.t_s > 5.0) break;
    d->addMeasurement(r.filter, r.t_s, Measurement{{models_[r.filter]}, r.z, r.R});
  }
  d->processUntil(5.0);
  ASSERT_NEAR(d->time(), 5.0, 1e-9);
  // A second velocity measurement like the recorded one at 4.6 s.
  const auto recorded = std::find_if(data_.begin(), data_.end(),
                                     [](const Recorded& r) { return r.filter == 2 && r.t_s >= 4.6 - 1e-9; });
  ASSERT_NE(recorded, data_.end());
  const Measurement m{{models_[2]}, recorded->z, noise_[2]};
  EXPECT_FALSE(d->addMeasurement(2, 5.0 - 0.6, m));  // older than the 0.5 s window
  EXPECT_FALSE(d->addMeasurement(2, -1.0, m));
  EXPECT_EQ(d->stats(2).dropped_late, 2u);
  const std::uint64_t used = d->stats(2).used;
  EXPECT_TRUE(d->addMeasurement(2, recorded->t_s, m));  // inside the window: re-filtered
  d->processUntil(5.0);
  EXPECT_EQ(d->stats(2).used, used + 1);
  EXPECT_EQ(d->stats(2).dropped_late, 2u);
  EXPECT_NEAR(d->time(), 5.0, 1e-9);
}

TEST_F(OutOfOrder, MeasurementsWithinTheEpochToleranceFuseInOneEpoch) {
  auto d = makeFilter();
  const std::uint64_t epochs = d->statistics().epochs;
  d->addMeasurement(0, 1.0, Measurement{{models_[0]}, Vector2(8.0, 0.0), noise_[0]});
  d->addMeasurement(2, 1.0 + 0.5e-6, Measurement{{models_[2]}, Vector2(8.0, 0.0), noise_[2]});
  d->addMeasurement(3, 1.0 + 5e-6, Measurement{{models_[3]}, Vector::Zero(1), noise_[3]});
  d->processUntil(2.0);
  EXPECT_EQ(d->statistics().epochs - epochs, 2u);  // {1.0, 1.0000005} and {1.000005}
  EXPECT_NEAR(d->time(), 1.0 + 5e-6, 1e-12);
  // Future measurements wait for processUntil.
  d->addMeasurement(0, 3.0, Measurement{{models_[0]}, Vector2(16.0, 0.0), noise_[0]});
  d->processUntil(2.5);
  EXPECT_EQ(d->statistics().queued, 1u);
  EXPECT_NEAR(d->time(), 1.0 + 5e-6, 1e-12);
}

// Stalls (a burst of queued measurements, then one at a time again) must not ratchet the memory kept: the
// queue's grown buffer used to be swapped into an epoch and kept by the recycled epochs, so bursts of varying
// size added buffers without end (+7.1 MB over stalls 20-200 here; docs/ROBUSTNESS.md, Soak).
TEST_F(OutOfOrder, StallsDoNotRatchetTheKeptMemory) {
  auto d = makeFilter();
  const Vector2 v(8.0, 0.0);
  double t = 0.0;
  std::size_t heap_after_warm_up = 0;
  std::mt19937 rng(3);
  for (int stall = 0; stall < 200; ++stall) {
    const int burst = std::uniform_int_distribution<int>(20, 450)(rng);
    const int singles = std::uniform_int_distribution<int>(1, 40)(rng);
    for (int k = 0; k < burst; ++k) {  // velocity at 1 kHz arriving at once (< the 0.5 s window)
      t += 1e-3;
      ASSERT_TRUE(d->addMeasurement(2, t, Measurement{{models_[2]}, v, noise_[2]}));
    }
    d->processUntil(t);
    for (int k = 0; k < singles; ++k) {  // then one at a time
      t += 1e-3;
      ASSERT_TRUE(d->addMeasurement(2, t, Measurement{{models_[2]}, v, noise_[2]}));
      d->processUntil(t);
    }
    if (stall == 19) heap_after_warm_up = mallinfo2().uordblks;  // the history has filled its window
  }
  const double growth_mb = (static_cast<double>(mallinfo2().uordblks) - heap_after_warm_up) / 1e6;
  RecordProperty("heap_growth_kb", static_cast<int>(growth_mb * 1e3));
  EXPECT_LT(growth_mb, 1.0);
  EXPECT_EQ(d->stats(2).dropped_late, 0u);
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
