#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "camera_fixture.h"
#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "jacobian_check.h"

using namespace dkff_localization::core;
using namespace dkff_test;

namespace {

// Signed distance [px] of pixel uv from the Hesse line h = (rho, gamma) about the principal point (eq 18).
double hesseDistance(const Vector& h, const Vector2& uv) {
  return (uv(0) - 640.0) * std::cos(h(1)) + (uv(1) - 360.0) * std::sin(h(1)) - h(0);
}

Vector2 pixelOf(const CameraProjection& cam, const Vector& x, const StateIndex& idx, const Vector3& X) {
  Vector2 uv;
  EXPECT_TRUE(cam.projectPoint(cam.projection(x, idx), X, uv));
  return uv;
}

}  // namespace

TEST(CameraLine, StopLineTenMetresAheadIsHorizontal) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  // On the ground (1.4 m below the level camera), 10 m ahead of it, across the lane.
  const CameraLine line(cam, Vector3(11.5, 2.0, 0.0), Vector3(11.5, -2.0, 0.0));
  Vector h;
  Matrix H;
  ASSERT_TRUE(line.evaluate(x, idx, h, H));
  EXPECT_NEAR(h(0), 1010.0 * 1.4 / 10.0, 1e-9);
  EXPECT_NEAR(h(1), M_PI / 2, 1e-12);
}

TEST(CameraLine, ImageLinePassesThroughTheEndpointProjections) {
  std::mt19937 rng(16);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 50; ++trial) {
      const auto cam = testCamera(0.1);
      const Vector x = randomState(idx, rng);
      const Vector3 a = randomPointInView(*cam, x, idx, rng), b = randomPointInView(*cam, x, idx, rng);
      const CameraLine line(cam, a, b);
      Vector h;
      Matrix H;
      ASSERT_TRUE(line.evaluate(x, idx, h, H));
      EXPECT_GE(h(0), 0.0);
      EXPECT_GT(h(1), -M_PI);
      EXPECT_LE(h(1), M_PI);
      EXPECT_NEAR(hesseDistance(h, pixelOf(*cam, x, idx, a)), 0.0, 1e-9);
      EXPECT_NEAR(hesseDistance(h, pixelOf(*cam, x, idx, b)), 0.0, 1e-9);
      EXPECT_NEAR(hesseDistance(h, pixelOf(*cam, x, idx, 0.3 * a + 0.7 * b)), 0.0, 1e-9);
    }
  }
}

TEST(CameraLine, HesseFormIsThatOfThePlueckerMatrixProjection) {
  // h from the explicit eq 16-18: L = A B^T - B A^T, [l]x = P L P^T, then the Hesse form about (cx, cy).
  std::mt19937 rng(21);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 50; ++trial) {
      const auto cam = testCamera(0.1);
      const Vector x = randomState(idx, rng);
      const Vector3 a = randomPointInView(*cam, x, idx, rng), b = randomPointInView(*cam, x, idx, rng);
      Vector h;
      Matrix H;
      ASSERT_TRUE(CameraLine(cam, a, b).evaluate(x, idx, h, H));
      const Eigen::Matrix<double, 3, 4> P = cam->projection(x, idx).P;
      const Eigen::Vector4d A = a.homogeneous(), B = b.homogeneous();
      const Eigen::Matrix4d L = A * B.transpose() - B * A.transpose();
      const Matrix3 l_x = P * L * P.transpose();
      EXPECT_NEAR((l_x + l_x.transpose()).norm(), 0.0, 1e-9 * l_x.norm());  // skew-symmetric
      Vector3 l(l_x(2, 1), l_x(0, 2), l_x(1, 0));
      const PinholeIntrinsics k = cam->intrinsics();
      double m = l(2) + l(0) * k.cx + l(1) * k.cy;
      if (m > 0.0) l = -l, m = -m;  // rho >= 0
      const double n = std::hypot(l(0), l(1));
      EXPECT_NEAR(h(0), -m / n, 1e-9 * (1.0 + std::abs(h(0))));
      EXPECT_NEAR(h(1), std::atan2(l(1), l(0)), 1e-9);
    }
  }
}

TEST(CameraLine, SwappingTheEndpointsChangesNothing) {
  std::mt19937 rng(17);
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = randomState(idx, rng);
  const Vector3 a = randomPointInView(*cam, x, idx, rng), b = randomPointInView(*cam, x, idx, rng);
  Vector h_ab, h_ba;
  Matrix H_ab, H_ba;
  ASSERT_TRUE(CameraLine(cam, a, b).evaluate(x, idx, h_ab, H_ab));
  ASSERT_TRUE(CameraLine(cam, b, a).evaluate(x, idx, h_ba, H_ba));
  EXPECT_TRUE(h_ab.isApprox(h_ba, 1e-12));
  EXPECT_TRUE(H_ab.isApprox(H_ba, 1e-9));
}

TEST(CameraLine, ResidualResolvesTheSignAmbiguity) {
  const CameraLine line(testCamera(), Vector3(10, 1, 0), Vector3(20, 1, 0));
  const Vector2 h(120.0, 0.4);
  // The same line written as (-rho, gamma + pi) is no innovation at all.
  EXPECT_NEAR(line.residual(Vector2(-120.0, 0.4 + M_PI), h).norm(), 0.0, 1e-12);
  EXPECT_NEAR(line.residual(Vector2(-120.0, 0.4 - M_PI), h).norm(), 0.0, 1e-12);
  // Near rho = 0 the measured line may come with the opposite gamma: the residual stays small. It compares z
  // with h's other form (-0.3, 0.4 - pi), so that z keeps its covariance; the rho row's Jacobian is then -H.
  const Vector2 z(0.5, -M_PI + 0.41), h_near(0.3, 0.4);
  const Vector r = line.residual(z, h_near);
  EXPECT_NEAR(r(0), 0.8, 1e-12);
  EXPECT_NEAR(r(1), 0.01, 1e-12);
  EXPECT_EQ(line.residualRowFlips(z, h_near), 1u);
}

TEST(CameraLine, GammaDifferenceWrapsNearPi) {
  const CameraLine line(testCamera(), Vector3(10, 1, 0), Vector3(20, 1, 0));
  const Vector r = line.residual(Vector2(50.0, M_PI - 0.01), Vector2(52.0, -M_PI + 0.01));
  EXPECT_NEAR(r(0), -2.0, 1e-12);
  EXPECT_NEAR(r(1), -0.02, 1e-12);
}

TEST(CameraLine, JacobianMatchesFiniteDifferencesInBothLayouts) {
  std::mt19937 rng(18);
  for (const StateIndex& idx : {StateIndex::filter3d(), StateIndex::filter2d()}) {
    for (int trial = 0; trial < 100; ++trial) {
      const auto cam = testCamera(std::uniform_real_distribution<double>(-0.2, 0.2)(rng));
      const Vector x = randomState(idx, rng);
      const CameraLine line(cam, randomPointInView(*cam, x, idx, rng), randomPointInView(*cam, x, idx, rng));
      EXPECT_TRUE(jacobianMatchesFiniteDifferences(line, x, idx, 1e-5));
    }
  }
}

TEST(CameraLine, MapErrorCovarianceIsThatOfMovingTheVehicleTheOtherWay) {
  // Moving the segment by d is moving the vehicle by -d: in 3D the covariance a map error of stddev s adds is
  // s^2 H_p H_p^T with H_p the position columns of the analytic Jacobian; in 2D its horizontal part is.
  std::mt19937 rng(33);
  const double s = 0.05;
  for (int trial = 0; trial < 60; ++trial) {
    const StateIndex idx = trial % 2 ? StateIndex::filter2d() : StateIndex::filter3d();
    const auto cam = testCamera(0.1);
    const Vector x = randomState(idx, rng);
    const Vector3 a = randomPointInView(*cam, x, idx, rng);
    const CameraLine line(cam, a, randomPointInView(*cam, x, idx, rng));
    Vector h;
    Matrix H;
    ASSERT_TRUE(line.evaluate(x, idx, h, H));
    Eigen::Matrix2d expected = Eigen::Matrix2d::Zero();
    for (int column : {idx.x, idx.y, idx.z}) {
      if (StateIndex::has(column)) expected += s * s * H.col(column) * H.col(column).transpose();
    }
    const Eigen::Matrix2d got = line.mapErrorCovariance(x, idx, s, StateIndex::has(idx.z) ? s : 0.0);
    EXPECT_NEAR((got - expected).norm(), 0.0, 1e-5 * expected.norm() + 1e-12);
    EXPECT_GT(line.mapErrorCovariance(x, idx, 0.0, s).trace(), 0.0);  // heights move the image in 2D too
  }
  EXPECT_EQ(CameraLine(testCamera(), Vector3(-5, 1, 0), Vector3(-6, 1, 0))  // behind the camera
                .mapErrorCovariance(Vector::Zero(StateIndex::filter3d().size), StateIndex::filter3d(), 1.0, 1.0)
                .norm(),
            0.0);
}

TEST(CameraLine, SegmentBehindTheCameraIsInvalid) {
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  const CameraLine line(cam, mapPointFromOptical(*cam, x, idx, Vector3(-2, 1.4, -3)),
                        mapPointFromOptical(*cam, x, idx, Vector3(2, 1.4, -20)));
  Vector h;
  Matrix H;
  EXPECT_FALSE(line.evaluate(x, idx, h, H));
}

TEST(CameraLine, SegmentCrossingTheCameraPlaneIsClippedToItsVisiblePart) {
  std::mt19937 rng(19);
  const StateIndex idx = StateIndex::filter3d();
  const auto cam = testCamera();
  const Vector x = randomState(idx, rng);
  const Vector3 behind = mapPointFromOptical(*cam, x, idx, Vector3(-3, 1.4, -5));
  const Vector3 front = mapPointFromOptical(*cam, x, idx, Vector3(2, 1.4, 20));
  const Vector3 visible = behind + 0.6 * (front - behind);  // depth 10 m
  Vector h, h_visible;
  Matrix H, H_visible;
  ASSERT_TRUE(CameraLine(cam, behind, front).evaluate(x, idx, h, H));
  ASSERT_TRUE(CameraLine(cam, visible, front).evaluate(x, idx, h_visible, H_visible));
  EXPECT_TRUE(h.isApprox(h_visible, 1e-9));
  EXPECT_TRUE(H.isApprox(H_visible, 1e-7));
  EXPECT_NEAR(hesseDistance(h, pixelOf(*cam, x, idx, front)), 0.0, 1e-9);
  EXPECT_NEAR(hesseDistance(h, pixelOf(*cam, x, idx, visible)), 0.0, 1e-9);
  EXPECT_TRUE(jacobianMatchesFiniteDifferences(CameraLine(cam, behind, front), x, idx, 1e-5));
}

TEST(CameraLine, LineThroughTheOpticalCentreIsInvalid) {
  const StateIndex idx = StateIndex::filter2d();
  const auto cam = testCamera();
  const Vector x = Vector::Zero(idx.size);
  const CameraLine line(cam, mapPointFromOptical(*cam, x, idx, Vector3(1, 0.5, 5)),
                        mapPointFromOptical(*cam, x, idx, Vector3(3, 1.5, 15)));
  Vector h;
  Matrix H;
  EXPECT_FALSE(line.evaluate(x, idx, h, H));
}

TEST(CameraLine, BadInputIsRejected) {
  const StateIndex idx = StateIndex::filter3d();
  Vector h;
  Matrix H;
  EXPECT_FALSE(
      CameraLine(nullptr, Vector3(10, 1, 0), Vector3(20, 1, 0)).evaluate(Vector::Zero(13), idx, h, H));
  EXPECT_FALSE(CameraLine(testCamera(), Vector3(10, 1, 0), Vector3(20, std::nan(""), 0))
                   .evaluate(Vector::Zero(13), idx, h, H));
  // Both endpoints equal: no line at all.
  EXPECT_FALSE(
      CameraLine(testCamera(), Vector3(10, 1, 0), Vector3(10, 1, 0)).evaluate(Vector::Zero(13), idx, h, H));
}

// (rho, gamma) and (-rho, gamma + pi) describe the same image line; the second form's covariance is S R S with
// S = diag(-1, 1). Fused in either form, with a correlated R (a segment fitted to noisy endpoints), the
// posterior must be the same: through the dense path (a wrapper without a sparse Jacobian) and the sparse one.
TEST(CameraLine, FlippedHesseFormWithCorrelatedCovarianceGivesTheSameUpdate) {
  const auto model = std::make_shared<Filter3D>();
  const StateIndex& idx = model->index();
  const auto cam = testCamera();
  Vector x0 = Vector::Zero(idx.size);
  x0(idx.vx) = 5.0;
  // A lane marking 1.5 m to the left, seen over 5-25 m: a steep image line with rho of a few hundred px.
  const auto line = std::make_shared<CameraLine>(cam, Vector3(6.5, 1.5, 0.0), Vector3(26.5, 1.5, 0.0));
  Vector h;
  Matrix H;
  ASSERT_TRUE(line->evaluate(x0, idx, h, H));
  Eigen::Matrix2d R;
  R << 4.0, 0.018, 0.018, 1e-4;  // correlation 0.9
  const Vector2 z(h(0) + 3.0, h(1) - 0.004);
  const Vector2 z_flipped(-z(0), wrapAngle(z(1) + M_PI));
  Eigen::Matrix2d R_flipped = R;
  R_flipped(0, 1) = R_flipped(1, 0) = -R(0, 1);

  // A model without a sparse Jacobian around the same line: the local filter's dense path.
  struct Dense : MeasurementModel {
    explicit Dense(MeasurementModelPtr m) : inner(std::move(m)) {}
    int dimension() const override { return 2; }
    const char* name() const override { return "dense_line"; }
    bool evaluate(const Vector& x, const StateIndex& i, Vector& hv, Matrix& Hv) const override {
      return inner->evaluate(x, i, hv, Hv);
    }
    void residualInto(const ConstVectorRef& zv, const Vector& hv, Vector& r) const override {
      inner->residualInto(zv, hv, r);
    }
    std::uint32_t residualRowFlips(const ConstVectorRef& zv, const Vector& hv) const override {
      return inner->residualRowFlips(zv, hv);
    }
    MeasurementModelPtr inner;
  };
  const auto dense = std::make_shared<Dense>(line);

  auto fuse = [&](const MeasurementModelPtr& mm, const Vector2& zv, const Eigen::Matrix2d& Rv, Vector& x,
                  Matrix& P) {
    Dkff dkff(model);
    LocalFilterConfig lc;
    lc.name = "lines";
    lc.gate_probability = 0.0;
    dkff.addLocalFilter(lc);
    ASSERT_TRUE(dkff.initialize(0.0, x0, Matrix::Identity(idx.size, idx.size) * 0.01));
    ASSERT_TRUE(dkff.addMeasurement(0, 0.0, Measurement{{mm}, zv, Rv}));
    dkff.processUntil(0.0);
    x = dkff.state();
    P = dkff.covariance();
  };
  for (const MeasurementModelPtr& mm : {MeasurementModelPtr(line), MeasurementModelPtr(dense)}) {
    Vector xa, xb;
    Matrix Pa, Pb;
    fuse(mm, z, R, xa, Pa);
    fuse(mm, z_flipped, R_flipped, xb, Pb);
    EXPECT_GT((xa - x0).norm(), 1e-4) << mm->name();  // the update moved the state
    EXPECT_LT((xa - xb).norm(), 1e-9) << mm->name();
    EXPECT_LT((Pa - Pb).norm(), 1e-12) << mm->name();
  }
  // The flipped form is compared with the flipped prediction; the residual is z - S h' and S H its Jacobian.
  Vector r;
  line->residualInto(z_flipped, h, r);
  EXPECT_EQ(line->residualRowFlips(z_flipped, h), 1u);
  EXPECT_EQ(line->residualRowFlips(z, h), 0u);
  EXPECT_NEAR(r(0), -(z(0) - h(0)), 1e-9);
  EXPECT_NEAR(r(1), z(1) - h(1), 1e-12);
}
