// Gated nearest-neighbour association: the nearest unique candidate inside the gate is used, two or more
// inside the gate make the detection ambiguous (not used, counted), none inside is a gate rejection.
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "dkff_localization/core/association.h"
#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/linear_measurement.h"
#include "linear_test_system.h"
#include "motion_test_utils.h"

namespace dkff_localization {
namespace core {
namespace {

TEST(AssociateNearest, PicksTheUniqueCandidateInsideTheGate) {
  const std::vector<CandidateScore> s = {{true, 30.0}, {true, 2.0}, {false, 0.1}, {true, 50.0}};
  const AssociationResult a = associateNearest(s, 9.21);
  EXPECT_EQ(a.status, AssociationStatus::kAssociated);
  EXPECT_EQ(a.index, 1);  // the invalid candidate with the smaller score is ignored
  EXPECT_EQ(a.inside_gate, 1);
}

TEST(AssociateNearest, AmbiguousOutsideAndInvalid) {
  EXPECT_EQ(associateNearest({{true, 1.0}, {true, 8.0}}, 9.21).status, AssociationStatus::kAmbiguous);
  EXPECT_EQ(associateNearest({{true, 1.0}, {true, 8.0}}, 9.21).index, -1);
  EXPECT_EQ(associateNearest({{true, 10.0}, {true, 80.0}}, 9.21).status, AssociationStatus::kOutsideGate);
  EXPECT_EQ(associateNearest({{false, 1.0}, {false, 2.0}}, 9.21).status, AssociationStatus::kInvalid);
  EXPECT_EQ(associateNearest({}, 9.21).status, AssociationStatus::kInvalid);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(associateNearest({{true, nan}, {true, 3.0}}, 9.21).index, 1);
}

// A 2D position filter observing landmarks at offsets b: z = x + b (a point seen from the vehicle).
class AssociationThroughDkff : public ::testing::Test {
 protected:
  void SetUp() override {
    motion_ =
        std::make_shared<dkff_test_linear::LinearMotion>(Matrix::Zero(2, 2), Matrix::Identity(2, 2) * 1e-4);
    LocalFilterConfig lc;
    lc.name = "landmarks";
    lc.gate_probability = 0.99;
    lc.fault_exclusion = false;
    dkff_ = std::make_unique<Dkff>(motion_);
    dkff_->addLocalFilter(lc);
    ASSERT_TRUE(dkff_->initialize(0.0, Vector::Zero(2), Matrix::Identity(2, 2) * 0.25));
  }
  std::shared_ptr<LinearMeasurement> landmark(double bx, double by) {
    return std::make_shared<LinearMeasurement>(Matrix::Identity(2, 2), Vector2(bx, by));
  }
  // Fuses one detection z with the given candidates at time t; R = 0.01 I.
  void detect(double t, const Vector2& z, std::vector<MeasurementModelPtr> candidates) {
    ASSERT_TRUE(
        dkff_->addMeasurement(0, t, Measurement{std::move(candidates), z, Matrix::Identity(2, 2) * 0.01}));
    dkff_->processUntil(t);
  }
  std::shared_ptr<dkff_test_linear::LinearMotion> motion_;
  std::unique_ptr<Dkff> dkff_;
};

TEST_F(AssociationThroughDkff, NearestUniqueCandidateIsUsedLikeAKnownAssociation) {
  // Landmarks 10 m apart; the detection matches the one at (5, 0) seen from x = (0.3, 0).
  const auto near = landmark(5.0, 0.0), far = landmark(15.0, 0.0);
  detect(1.0, Vector2(5.3, 0.0), {far, near});
  EXPECT_EQ(dkff_->stats(0).used, 1u);
  EXPECT_EQ(dkff_->stats(0).rejected_gate, 0u);
  // The same detection with the association given.
  Dkff known(motion_);
  LocalFilterConfig lc;
  lc.fault_exclusion = false;
  known.addLocalFilter(lc);
  known.initialize(0.0, Vector::Zero(2), Matrix::Identity(2, 2) * 0.25);
  known.addMeasurement(0, 1.0, Measurement{{near}, Vector2(5.3, 0.0), Matrix::Identity(2, 2) * 0.01});
  known.processUntil(1.0);
  EXPECT_TRUE(dkff_test_motion::near(dkff_->state(), known.state(), 1e-12));
  EXPECT_GT(dkff_->state()(0), 0.25);  // pulled towards 0.3
}

TEST_F(AssociationThroughDkff, TwoCandidatesInsideTheGateAreAmbiguousAndNotUsed) {
  // Landmarks 0.4 m apart with a 0.5 m prior sigma: both fit, the detection is dropped.
  const Vector before = dkff_->state();
  detect(1.0, Vector2(5.2, 0.0), {landmark(5.0, 0.0), landmark(5.4, 0.0)});
  EXPECT_EQ(dkff_->stats(0).used, 0u);
  EXPECT_EQ(dkff_->stats(0).rejected_gate, 1u);
  EXPECT_EQ(dkff_->stats(0).rejected_ambiguous, 1u);
  EXPECT_TRUE(dkff_test_motion::near(dkff_->state(), before, 1e-12));
}

TEST_F(AssociationThroughDkff, NoCandidateInsideTheGateIsAGateRejection) {
  detect(1.0, Vector2(30.0, 0.0), {landmark(5.0, 0.0), landmark(15.0, 0.0)});
  EXPECT_EQ(dkff_->stats(0).used, 0u);
  EXPECT_EQ(dkff_->stats(0).rejected_gate, 1u);
  EXPECT_EQ(dkff_->stats(0).rejected_ambiguous, 0u);
}

// A model whose h is undefined everywhere (like a landmark behind the camera).
class Undefined : public MeasurementModel {
 public:
  int dimension() const override { return 2; }
  const char* name() const override { return "undefined"; }
  bool evaluate(const Vector&, const StateIndex&, Vector&, Matrix&) const override { return false; }
};

TEST_F(AssociationThroughDkff, CandidatesThatCannotBeEvaluatedAreSkipped) {
  detect(1.0, Vector2(5.1, 0.0), {std::make_shared<Undefined>(), landmark(5.0, 0.0)});
  EXPECT_EQ(dkff_->stats(0).used, 1u);
  detect(2.0, Vector2(5.1, 0.0), {std::make_shared<Undefined>(), std::make_shared<Undefined>()});
  EXPECT_EQ(dkff_->stats(0).rejected_invalid, 1u);
  EXPECT_TRUE(dkff_->state().allFinite());
}

}  // namespace
}  // namespace core
}  // namespace dkff_localization
