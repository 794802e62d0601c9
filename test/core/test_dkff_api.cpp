// The Dkff API under bad input: nothing crashes, nothing puts NaN into the estimate, everything is counted;
// and an end-to-end check with the package's nonlinear measurement models on Filter3D.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <stdexcept>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "vehicle_sim.h"

namespace dkff_localization {
namespace core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// h(x) defined but not finite, and the wrong size: both are the model's fault, not a crash.
class BrokenModel : public MeasurementModel {
 public:
  explicit BrokenModel(bool nan) : nan_(nan) {}
  int dimension() const override { return 1; }
  const char* name() const override { return "broken"; }
  bool evaluate(const Vector& x, const StateIndex&, Vector& h, Matrix& H) const override {
    h = Vector::Constant(nan_ ? 1 : 3, nan_ ? kNaN : 0.0);
    H = Matrix::Zero(1, x.size());
    return true;
  }

 private:
  bool nan_;
};

class DkffApi : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = std::make_shared<Filter3D>();
    dkff_ = std::make_unique<Dkff>(model_);
    LocalFilterConfig lc;
    lc.name = "gps";
    dkff_->addLocalFilter(lc);
    gps_ = std::make_shared<GpsPosition>(Vector3(1.0, 0.0, 1.5), true);
  }
  Vector start() const {
    Vector x = Vector::Zero(13);
    x(model_->index().vx) = 5.0;
    return x;
  }
  std::shared_ptr<Filter3D> model_;
  std::unique_ptr<Dkff> dkff_;
  std::shared_ptr<GpsPosition> gps_;
};

TEST_F(DkffApi, RejectsBadConfigurationsWithAClearMessage) {
  EXPECT_THROW(Dkff(nullptr), std::invalid_argument);
  DkffConfig c;
  c.out_of_order_window_s = -1.0;
  EXPECT_THROW(Dkff(model_, c), std::invalid_argument);
  LocalFilterConfig lc;
  lc.name = "camera";
  lc.max_iterations = 0;
  try {
    dkff_->addLocalFilter(lc);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("max_iterations"), std::string::npos);
  }
  EXPECT_EQ(dkff_->numLocalFilters(), 1u);
}

TEST_F(DkffApi, InitializeRejectsUnusableStatesAndRepairsCovariances) {
  EXPECT_FALSE(dkff_->initialize(0.0, Vector::Zero(7), Matrix::Identity(13, 13)));
  Vector bad = start();
  bad(3) = kNaN;
  EXPECT_FALSE(dkff_->initialize(0.0, bad, Matrix::Identity(13, 13)));
  EXPECT_FALSE(dkff_->initialized());
  Matrix P = Matrix::Identity(13, 13);
  P(0, 0) = -1.0;  // not positive definite: repaired, not trusted blindly
  ASSERT_TRUE(dkff_->initialize(0.0, start(), P));
  const Eigen::LLT<Matrix> llt(dkff_->covariance());
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST_F(DkffApi, BadMeasurementsAreCountedAndNeverReachTheEstimate) {
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{gps_}, Vector3::Zero(), Matrix::Identity(3, 3)}));
  EXPECT_EQ(dkff_->stats(0).dropped_late, 1u);  // not initialized yet
  ASSERT_TRUE(dkff_->initialize(0.0, start(), Matrix::Identity(13, 13)));
  const Matrix R = Matrix::Identity(3, 3);
  Matrix R_bad = R;
  R_bad(0, 0) = -1.0;
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{gps_}, Vector3(kNaN, 0, 0), R}));
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{gps_}, Vector3::Zero(), R_bad}));
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{gps_}, Vector2::Zero(), Matrix::Identity(2, 2)}));
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{nullptr}, Vector3::Zero(), R}));
  EXPECT_FALSE(dkff_->addMeasurement(0, 0.1, Measurement{{}, Vector3::Zero(), R}));
  EXPECT_FALSE(dkff_->addMeasurement(0, kNaN, Measurement{{gps_}, Vector3::Zero(), R}));
  EXPECT_FALSE(dkff_->addMeasurement(7, 0.1, Measurement{{gps_}, Vector3::Zero(), R}));  // unknown filter
  EXPECT_EQ(dkff_->stats(0).rejected_invalid, 6u);
  // Evaluated but unusable at fusion time: NaN h, wrong h size.
  const Matrix R1 = Matrix::Identity(1, 1);
  EXPECT_TRUE(
      dkff_->addMeasurement(0, 0.1, Measurement{{std::make_shared<BrokenModel>(true)}, Vector::Zero(1), R1}));
  EXPECT_TRUE(dkff_->addMeasurement(
      0, 0.2, Measurement{{std::make_shared<BrokenModel>(false)}, Vector::Zero(1), R1}));
  dkff_->processUntil(1.0);
  EXPECT_EQ(dkff_->stats(0).rejected_invalid, 8u);
  EXPECT_EQ(dkff_->stats(0).used, 0u);
  EXPECT_TRUE(dkff_->state().allFinite());
  EXPECT_TRUE(dkff_->covariance().allFinite());
}

TEST_F(DkffApi, PredictedResetAndReinitialize) {
  ASSERT_TRUE(dkff_->initialize(2.0, start(), Matrix::Identity(13, 13) * 0.1));
  Vector x;
  Matrix P;
  dkff_->predicted(3.0, x, P);
  EXPECT_NEAR(x(0), 5.0, 1e-9);  // 1 s at 5 m/s
  EXPECT_GT(P(0, 0), 0.1);
  EXPECT_EQ(dkff_->state(), start());  // predicted() changes nothing
  dkff_->predicted(1.0, x, P);         // the past: the current estimate
  EXPECT_EQ(x, start());
  dkff_->addMeasurement(0, 2.5, Measurement{{gps_}, Vector3(3.5, 0.0, 1.5), Matrix::Identity(3, 3)});
  dkff_->reset();
  EXPECT_FALSE(dkff_->initialized());
  dkff_->processUntil(5.0);  // nothing queued survives a reset
  EXPECT_EQ(dkff_->stats(0).used, 0u);
  ASSERT_TRUE(dkff_->initialize(0.0, start(), Matrix::Identity(13, 13)));
  EXPECT_EQ(dkff_->statistics().queued, 0u);
}

TEST_F(DkffApi, NonlinearModelsOnFilter3DConvergeFromAWrongHeading) {
  // GPS with a lever arm and wheel odometry (speed, yaw rate): the heading becomes observable from motion.
  auto odom = std::make_shared<OdometryTwist>(true, true);
  LocalFilterConfig lc;
  lc.name = "odom";
  const int odom_id = dkff_->addLocalFilter(lc);
  const StateIndex& i = model_->index();
  Vector truth0 = Vector::Zero(13);
  truth0(i.vx) = 10.0 * std::cos(1.0), truth0(i.vy) = 10.0 * std::sin(1.0), truth0(i.yaw) = 1.0;
  dkff_test_sim::Truth truth(*model_, truth0, 3);
  Vector x0 = truth0;
  x0(i.yaw) = 0.4, x0(i.vx) = 10.0 * std::cos(0.4), x0(i.vy) = 10.0 * std::sin(0.4);  // 0.6 rad off
  Vector p0 = Vector::Constant(13, 0.01);
  p0(i.yaw) = 0.5, p0(i.vx) = p0(i.vy) = 30.0, p0(i.c0) = 1e-8, p0(i.c1) = 1e-12;
  ASSERT_TRUE(dkff_->initialize(0.0, x0, p0.asDiagonal()));
  const Matrix Rg = Matrix::Identity(3, 3) * 0.25, Ro = Vector2(0.01, 1e-4).asDiagonal();
  for (int k = 1; k <= 1000; ++k) {
    const double t = 0.01 * k;
    truth.step(0.01);
    if (k % 10 == 0) dkff_->addMeasurement(0, t, Measurement{{gps_}, truth.measure(*gps_, Rg), Rg});
    if (k % 2 == 0) dkff_->addMeasurement(odom_id, t, Measurement{{odom}, truth.measure(*odom, Ro), Ro});
    dkff_->processUntil(t);
  }
  EXPECT_NEAR(wrapAngle(dkff_->state()(i.yaw) - truth.x()(i.yaw)), 0.0, 0.05);
  EXPECT_LT((dkff_->state() - truth.x()).head<2>().norm(), 0.5);
  EXPECT_GT(dkff_->stats(0).used, 90u);
  EXPECT_LT(dkff_test_sim::nees(*model_, dkff_->state(), dkff_->covariance(), truth.x()), 40.0);
}

TEST(MeasurementStorage, HoldsUpToTheBoundInlineAndRejectsLargerSizes) {
  const auto gps = std::make_shared<GpsPosition>(Vector3::Zero(), true);
  Measurement m{{gps}, Vector3(1, 2, 3), Matrix::Identity(3, 3)};
  EXPECT_EQ(m.z.size(), 3);
  EXPECT_EQ(m.R.rows(), 3);
  EXPECT_EQ(m.z(2), 3.0);
  m.R = Eigen::Vector3d(1, 2, 3).asDiagonal();  // any Eigen expression
  EXPECT_EQ(m.R(1, 1), 2.0);
  m.z.resize(kMaxMeasurementDimension);
  m.R.setZero(kMaxMeasurementDimension, kMaxMeasurementDimension);
  EXPECT_EQ(m.R.cols(), kMaxMeasurementDimension);
  // Beyond the bound: a clear exception, never a write past the inline storage.
  const int too_large = kMaxMeasurementDimension + 1;
  EXPECT_THROW(m.z = Vector::Zero(too_large), std::length_error);
  EXPECT_THROW(m.z.resize(too_large), std::length_error);
  EXPECT_THROW(m.R.resize(too_large, too_large), std::length_error);
  EXPECT_THROW(m.R.setZero(2, too_large), std::length_error);
  EXPECT_THROW(m.R.setIdentity(too_large, too_large), std::length_error);
  EXPECT_THROW((Measurement{{gps}, Vector::Zero(too_large), Matrix::Identity(3, 3)}), std::length_error);
  EXPECT_EQ(m.z.size(), kMaxMeasurementDimension);  // unchanged by the rejected assignments
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
