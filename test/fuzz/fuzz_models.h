// Random (sometimes hostile) states, covariances and measurement models of the core, shared by the model
// harness and the Dkff harness of fuzz_measurements.cpp.
#pragma once

#include <memory>

#include "dkff_localization/core/measurement_model.h"
#include "dkff_localization/core/measurements/camera_projection.h"
#include "fuzz_input.h"

namespace dkff_fuzz {

namespace core = dkff_localization::core;

/// What the harness knows about the values it drew: `hostile` counts special values (NaN, Inf, huge...),
/// which void the "finite output" properties (but never the "no crash" ones).
struct Sanity {
  int hostile = 0;
  bool sane() const { return hostile == 0; }
};

/// A state of layout idx with physically plausible entries, or hostile ones.
core::Vector randomState(FuzzInput& in, const core::StateIndex& idx, Sanity& s);

/// A d x d measurement covariance: usually symmetric positive definite; sometimes zero, negative, asymmetric,
/// non-PD, non-finite or of the wrong size (then s.hostile is raised).
core::Matrix randomCovariance(FuzzInput& in, int d, Sanity& s);

/// A symmetric positive definite n x n state covariance (or a hostile one).
core::Matrix randomStateCovariance(FuzzInput& in, int n, Sanity& s);

/// A camera on the vehicle (forward looking, perturbed), possibly with unusable intrinsics.
std::shared_ptr<const core::CameraProjection> randomCamera(FuzzInput& in, Sanity& s);

/// A map point near the vehicle at state x, or in front of / behind `camera` when it is given.
core::Vector3 randomMapPoint(FuzzInput& in, const core::Vector& x, const core::StateIndex& idx,
                             const core::CameraProjection* camera, Sanity& s);

/// One of every measurement model of the core (GPS, odometry, IMU, steering, road height, 3D point, camera
/// point, camera line from a polyline segment choice, linear), with random parameters. `camera` is reused by
/// the camera models so that several candidates share one projection (as the ROS layer builds them).
core::MeasurementModelPtr randomModel(FuzzInput& in, int kind, const core::Vector& x,
                                      const core::StateIndex& idx,
                                      const std::shared_ptr<const core::CameraProjection>& camera, Sanity& s);
constexpr int kNumModelKinds = 9;

/// Checks the MeasurementModel contract on one model at one state: evaluate() refuses an unusable state,
/// returns correctly sized h and H, and finite values when everything was sane; residual() is finite and
/// (camera lines) its angle wrapped.
void checkModel(const core::MeasurementModel& m, const core::Vector& x, const core::StateIndex& idx,
                const core::Vector& z, bool sane, bool linear);

}  // namespace dkff_fuzz
