#include "fuzz_models.h"

#include <cmath>
#include <vector>

#include "dkff_localization/core/linear_measurement.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/core/measurements/camera_point.h"
#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/core/measurements/point3d_sensor.h"
#include "dkff_localization/core/measurements/polyline_segment.h"
#include "dkff_localization/core/measurements/road_height.h"
#include "dkff_localization/core/measurements/steering_angle.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_fuzz {

using core::Isometry3;
using core::Matrix;
using core::Vector;
using core::Vector3;

namespace {

void set(Vector& x, int i, double v) {
  if (i >= 0) x(i) = v;
}

/// A rotation near `base` (or a hostile, non-orthonormal one when a quaternion entry is special).
core::Matrix3 randomRotation(FuzzInput& in, const core::Matrix3& base, double spread_rad, Sanity& s) {
  const Vector3 axis(in.value(-1, 1, &s.hostile), in.value(-1, 1, &s.hostile), in.value(-1, 1, &s.hostile));
  const double angle = in.real(-spread_rad, spread_rad);
  if (!(axis.norm() > 1e-3)) return base;
  return base * Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Isometry3 randomExtrinsics(FuzzInput& in, const core::Matrix3& base, Sanity& s) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = randomRotation(in, base, 0.3, s);
  T.translation() =
      Vector3(in.value(-3, 3, &s.hostile), in.value(-2, 2, &s.hostile), in.value(0, 3, &s.hostile));
  return T;
}

}  // namespace

Vector randomState(FuzzInput& in, const core::StateIndex& idx, Sanity& s) {
  Vector x = Vector::Zero(idx.size);
  int* h = &s.hostile;
  set(x, idx.x, in.value(-5000, 5000, h));
  set(x, idx.y, in.value(-5000, 5000, h));
  set(x, idx.z, in.value(-100, 500, h));
  set(x, idx.vx, in.value(-40, 40, h));
  set(x, idx.vy, in.value(-40, 40, h));
  set(x, idx.vz, in.value(-5, 5, h));
  set(x, idx.yaw, in.value(-4, 4, h));
  set(x, idx.yaw_rate, in.value(-1, 1, h));
  set(x, idx.alpha, in.value(-0.5, 0.5, h));
  set(x, idx.alpha_rate, in.value(-0.1, 0.1, h));
  set(x, idx.phi, in.value(-0.6, 0.6, h));
  set(x, idx.c0, in.value(-0.01, 0.01, h));
  set(x, idx.c1, in.value(-1e-4, 1e-4, h));
  return x;
}

Matrix randomCovariance(FuzzInput& in, int d, Sanity& s) {
  const int kind = in.byte() % 10;
  if (kind <= 5) {  // A A^T + eps I: symmetric positive definite
    const double scale = in.real(1e-4, 100.0);
    Matrix A(d, d);
    for (int i = 0; i < d; ++i) {
      for (int j = 0; j < d; ++j) A(i, j) = in.real(-1, 1);
    }
    return scale * (A * A.transpose() + 1e-3 * Matrix::Identity(d, d));
  }
  ++s.hostile;
  switch (kind) {
    case 6: {  // diagonal with zero or negative variances
      Matrix R = Matrix::Zero(d, d);
      for (int i = 0; i < d; ++i) R(i, i) = in.flag() ? in.special() : in.real(-10, 10);
      return R;
    }
    case 7: {  // asymmetric
      Matrix R = Matrix::Identity(d, d);
      if (d > 1) R(0, d - 1) = in.real(-1, 1) + 1e-3;
      return R;
    }
    case 8: {  // anything at all
      Matrix R(d, d);
      for (int i = 0; i < d; ++i) {
        for (int j = 0; j < d; ++j) R(i, j) = in.value(-10, 10, &s.hostile);
      }
      return R;
    }
    default:  // wrong size
      return Matrix::Identity(in.range(0, 4), in.range(0, 4));
  }
}

Matrix randomStateCovariance(FuzzInput& in, int n, Sanity& s) {
  Matrix P = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) P(i, i) = std::pow(10.0, in.real(-6, 4));
  if (in.flag()) {  // some correlation, kept positive definite
    Matrix A = Matrix::Identity(n, n);
    for (int k = 0; k < n; ++k) A(in.range(0, n - 1), in.range(0, n - 1)) += in.real(-0.5, 0.5);
    P = A * P * A.transpose();
  }
  if ((in.byte() & 15) == 15) {  // hostile: an entry replaced (non-PD, asymmetric or non-finite)
    ++s.hostile;
    P(in.range(0, n - 1), in.range(0, n - 1)) = in.special();
  }
  return P;
}

std::shared_ptr<const core::CameraProjection> randomCamera(FuzzInput& in, Sanity& s) {
  core::PinholeIntrinsics k;
  int* h = &s.hostile;
  k.fx = in.value(50, 3000, h);
  k.fy = k.fx * in.real(0.8, 1.25);
  k.cx = in.value(0, 1280, h);
  k.cy = in.value(0, 960, h);
  k.width = in.flag() ? 0 : in.range(1, 4000);
  k.height = in.flag() ? 0 : in.range(1, 3000);
  core::Matrix3 base_R_optical;  // optical z forward, x right, y down
  base_R_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const double min_depth_m = in.value(0.05, 2.0, h);
  return std::make_shared<core::CameraProjection>(k, randomExtrinsics(in, base_R_optical, s), min_depth_m);
}

Vector3 randomMapPoint(FuzzInput& in, const Vector& x, const core::StateIndex& idx,
                       const core::CameraProjection* camera, Sanity& s) {
  int* h = &s.hostile;
  if (!core::isUsableState(x, idx)) return Vector3(in.value(-100, 100, h), in.value(-100, 100, h), 0.0);
  const Isometry3 map_T_base = core::VehiclePose::fromState(x, idx).mapTBase();
  if (camera != nullptr) {  // optical coordinates: mostly in front, sometimes behind the camera
    const Vector3 q(in.value(-30, 30, h), in.value(-10, 10, h), in.value(-10, 90, h));
    return map_T_base * camera->base_T_camera_optical() * q;
  }
  return map_T_base * Vector3(in.value(-80, 80, h), in.value(-40, 40, h), in.value(-5, 10, h));
}

core::MeasurementModelPtr randomModel(FuzzInput& in, int kind, const Vector& x, const core::StateIndex& idx,
                                      const std::shared_ptr<const core::CameraProjection>& camera,
                                      Sanity& s) {
  int* h = &s.hostile;
  switch (kind) {
    case 0:
      return std::make_shared<core::GpsPosition>(
          Vector3(in.value(-2, 3, h), in.value(-1, 1, h), in.value(0, 3, h)), idx.z >= 0 && in.flag());
    case 1:
      return std::make_shared<core::OdometryTwist>(in.flag(), in.flag(), in.flag());
    case 2:
      return std::make_shared<core::Imu>(in.flag(), idx.alpha >= 0 && in.flag(), idx.alpha >= 0 && in.flag(),
                                         in.value(9.0, 10.5, h));
    case 3:
      return std::make_shared<core::SteeringAngle>();
    case 4:
      return std::make_shared<core::RoadHeight>(in.value(1, 100, h));
    case 5: {
      core::Matrix3 R = core::Matrix3::Identity();
      return std::make_shared<core::Point3dSensor>(randomExtrinsics(in, R, s),
                                                   randomMapPoint(in, x, idx, nullptr, s));
    }
    case 6:
      return std::make_shared<core::CameraPoint>(camera, randomMapPoint(in, x, idx, camera.get(), s));
    case 7: {
      // A lane marking polyline in view; the segment the ROS layer would pick (with or without endpoints).
      std::vector<Vector3> polyline(in.range(2, 6));
      for (auto& p : polyline) p = randomMapPoint(in, x, idx, camera.get(), s);
      std::array<double, 4> endpoints{};
      if (in.flag()) {
        for (double& e : endpoints) e = in.value(-200, 1500, h);
      }
      const auto seg = core::selectPolylineSegment(polyline, *camera, x, idx, endpoints, in.value(1, 300, h));
      if (seg) {
        FUZZ_CHECK(seg->index >= 0 && seg->index + 1 < static_cast<int>(polyline.size()), "segment index");
        FUZZ_CHECK(seg->a_map_m == polyline[seg->index] && seg->b_map_m == polyline[seg->index + 1],
                   "segment vertices are the polyline's");
        return std::make_shared<core::CameraLine>(camera, seg->a_map_m, seg->b_map_m);
      }
      return std::make_shared<core::CameraLine>(camera, polyline[0], polyline[1]);
    }
    default: {
      const int d = in.range(1, 3);
      Matrix H(d, idx.size);
      for (int i = 0; i < d; ++i) {
        for (int j = 0; j < idx.size; ++j) H(i, j) = in.flag() ? in.real(-2, 2) : 0.0;
      }
      Vector b = Vector::Zero(d);
      for (int i = 0; i < d; ++i) b(i) = in.value(-10, 10, h);
      std::vector<int> angle_rows;
      if (in.flag()) angle_rows.push_back(in.range(-1, d));
      return std::make_shared<core::LinearMeasurement>(H, b, angle_rows);
    }
  }
}

void checkModel(const core::MeasurementModel& m, const Vector& x, const core::StateIndex& idx,
                const Vector& z, bool sane, bool linear) {
  Vector h;
  Matrix H;
  const bool ok = m.evaluate(x, idx, h, H);
  if (!linear && !core::isUsableState(x, idx)) FUZZ_CHECK(!ok, m.name());
  if (!ok) return;
  FUZZ_CHECK(h.size() == m.dimension(), m.name());
  FUZZ_CHECK(H.rows() == m.dimension() && H.cols() == idx.size, m.name());
  if (!sane) return;
  FUZZ_CHECK(h.allFinite(), m.name());
  FUZZ_CHECK(H.allFinite(), m.name());
  if (z.size() != h.size() || !z.allFinite()) return;
  const Vector r = m.residual(z, h);
  FUZZ_CHECK(r.size() == h.size() && r.allFinite(), m.name());
  if (std::string(m.name()) == "camera_line") {
    FUZZ_CHECK(std::abs(r(1)) <= M_PI + 1e-9, "camera line gamma residual wrapped");
    // The sign ambiguity: (rho, gamma) and (-rho, gamma + pi) are the same line, so the residual of one
    // against the other must vanish.
    const Vector h_flipped = (Vector(2) << -h(0), core::wrapAngle(h(1) + M_PI)).finished();
    const Vector r0 = m.residual(h_flipped, h);
    FUZZ_CHECK(r0.norm() <= 1e-6 * (1.0 + std::abs(h(0))), "camera line sign ambiguity");
  }
}

}  // namespace dkff_fuzz
