// Shared set-up of the camera model tests: a forward-looking camera on the roof and landmarks in its view.
#pragma once

#include <memory>
#include <random>

#include "dkff_localization/core/measurements/camera_projection.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace dkff_test {

using dkff_localization::core::CameraProjection;
using dkff_localization::core::Isometry3;
using dkff_localization::core::Matrix3;
using dkff_localization::core::PinholeIntrinsics;
using dkff_localization::core::StateIndex;
using dkff_localization::core::Vector;
using dkff_localization::core::Vector3;
using dkff_localization::core::VehiclePose;

inline PinholeIntrinsics testIntrinsics() {
  return PinholeIntrinsics{1000.0, 1010.0, 640.0, 360.0, 1280, 720};
}

/// base_link -> camera_optical of a camera 1.5 m ahead of the rear axle, 1.4 m high, looking forward
/// (optical z = base x, optical x = -base y, optical y = -base z), tilted by tilt_rad about optical x.
inline Isometry3 forwardCamera(double tilt_rad = 0.0) {
  Matrix3 R_base_optical;
  R_base_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Isometry3 T = Isometry3::Identity();
  T.linear() = R_base_optical * Eigen::AngleAxisd(tilt_rad, Vector3::UnitX()).toRotationMatrix();
  T.translation() = Vector3(1.5, 0.0, 1.4);
  return T;
}

inline std::shared_ptr<const CameraProjection> testCamera(double tilt_rad = 0.0) {
  return std::make_shared<const CameraProjection>(testIntrinsics(), forwardCamera(tilt_rad));
}

/// Map point at optical coordinates q_optical_m for the vehicle at state x.
inline Vector3 mapPointFromOptical(const CameraProjection& cam, const Vector& x, const StateIndex& idx,
                                   const Vector3& q_optical_m) {
  return VehiclePose::fromState(x, idx).mapTBase() * cam.base_T_camera_optical() * q_optical_m;
}

/// A random map point 3..60 m in front of the camera, roughly in the field of view.
inline Vector3 randomPointInView(const CameraProjection& cam, const Vector& x, const StateIndex& idx,
                                 std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), depth(3.0, 60.0);
  const double z = depth(rng);
  return mapPointFromOptical(cam, x, idx, Vector3(u(rng) * z, u(rng) * z, z));
}

}  // namespace dkff_test
