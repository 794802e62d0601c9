// Cost of one evaluate() per measurement model, and of a camera-heavy epoch's worth of model evaluations.
// The epoch budget is ~20 us for 50 camera points + 20 lines + 6 other filters.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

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

namespace {

using namespace dkff_localization::core;

Vector benchState(const StateIndex& idx) {
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 120.0, x(idx.y) = -40.0, x(idx.vx) = 8.0, x(idx.vy) = 3.0, x(idx.yaw) = 0.35;
  x(idx.yaw_rate) = 0.05, x(idx.phi) = 0.02;
  if (StateIndex::has(idx.alpha)) x(idx.z) = 3.0, x(idx.vz) = 0.2, x(idx.alpha) = 0.03, x(idx.c0) = 1e-4;
  return x;
}

std::shared_ptr<const CameraProjection> benchCamera() {
  Isometry3 base_T_optical = Isometry3::Identity();
  base_T_optical.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  base_T_optical.translation() = Vector3(1.5, 0.0, 1.4);
  return std::make_shared<const CameraProjection>(PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720},
                                                  base_T_optical);
}

// A point in front of the vehicle at base coordinates (s, lateral, up).
Vector3 ahead(const Vector& x, const StateIndex& idx, double s, double lateral, double up) {
  return VehiclePose::fromState(x, idx).toMap(Vector3(s, lateral, up));
}

void runModel(benchmark::State& state, const MeasurementModel& model, const StateIndex& idx) {
  const Vector x = benchState(idx);
  Vector h;
  Matrix H;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.evaluate(x, idx, h, H));
    benchmark::DoNotOptimize(H.data());
  }
}

void BM_GpsPosition(benchmark::State& s) {
  runModel(s, GpsPosition(Vector3(1.0, 0.0, 1.6), true), StateIndex::filter3d());
}
void BM_OdometryTwist(benchmark::State& s) {
  runModel(s, OdometryTwist(true, true, true), StateIndex::filter3d());
}
void BM_Imu(benchmark::State& s) { runModel(s, Imu(true, true, true), StateIndex::filter3d()); }
void BM_SteeringAngle(benchmark::State& s) { runModel(s, SteeringAngle(), StateIndex::filter3d()); }
void BM_RoadHeight(benchmark::State& s) { runModel(s, RoadHeight(15.0), StateIndex::filter3d()); }
void BM_Point3dSensor(benchmark::State& s) {
  const StateIndex idx = StateIndex::filter3d();
  Isometry3 base_T_lidar = Isometry3::Identity();
  base_T_lidar.translation() = Vector3(1.2, 0.0, 1.9);
  runModel(s, Point3dSensor(base_T_lidar, ahead(benchState(idx), idx, 20, 4, 2)), idx);
}
void BM_CameraPoint(benchmark::State& s) {
  const StateIndex idx = StateIndex::filter3d();
  runModel(s, CameraPoint(benchCamera(), ahead(benchState(idx), idx, 25, 3, 2.5)), idx);
}
void BM_CameraLine(benchmark::State& s) {
  const StateIndex idx = StateIndex::filter3d();
  const Vector x = benchState(idx);
  runModel(s, CameraLine(benchCamera(), ahead(x, idx, 8, 1.8, 0), ahead(x, idx, 14, 1.8, 0)), idx);
}
void BM_CameraLineFilter2d(benchmark::State& s) {
  const StateIndex idx = StateIndex::filter2d();
  const Vector x = benchState(idx);
  runModel(s, CameraLine(benchCamera(), ahead(x, idx, 8, 1.8, 0), ahead(x, idx, 14, 1.8, 0)), idx);
}

// Segment choice on a 40-vertex lane marking (5 m spacing), with and without detected endpoints.
void BM_PolylineSegmentSelection(benchmark::State& state) {
  const StateIndex idx = StateIndex::filter3d();
  const Vector x = benchState(idx);
  const auto cam = benchCamera();
  std::vector<Vector3> marking;
  for (int i = 0; i < 40; ++i) marking.push_back(ahead(x, idx, -50.0 + 5.0 * i, 1.8, 0.0));
  std::array<double, 4> endpoints = {0, 0, 0, 0};
  if (state.range(0)) {
    const ProjectionMatrix pm = cam->projection(x, idx);
    Vector2 a, b;
    cam->projectPoint(pm, ahead(x, idx, 11, 1.8, 0), a);
    cam->projectPoint(pm, ahead(x, idx, 14, 1.8, 0), b);
    endpoints = {a(0), a(1), b(0), b(1)};
  }
  for (auto _ : state) benchmark::DoNotOptimize(selectPolylineSegment(marking, *cam, x, idx, endpoints));
}

// One camera-heavy epoch: 50 camera points, 20 camera lines and one of each other model.
void BM_EpochModelEvaluations(benchmark::State& state) {
  const StateIndex idx = StateIndex::filter3d();
  const Vector x = benchState(idx);
  const auto cam = benchCamera();
  std::vector<std::unique_ptr<MeasurementModel>> models;
  for (int i = 0; i < 50; ++i) {
    models.push_back(std::make_unique<CameraPoint>(cam, ahead(x, idx, 10.0 + i, (i % 7) - 3.0, 1.0 + i % 3)));
  }
  for (int i = 0; i < 20; ++i) {
    const double lateral = (i % 2) ? 1.8 : -1.8;
    models.push_back(std::make_unique<CameraLine>(cam, ahead(x, idx, 5.0 + 3 * i, lateral, 0),
                                                  ahead(x, idx, 8.0 + 3 * i, lateral, 0)));
  }
  models.push_back(std::make_unique<GpsPosition>(Vector3(1.0, 0.0, 1.6), true));
  models.push_back(std::make_unique<OdometryTwist>(true, true));
  models.push_back(std::make_unique<Imu>(true, true, true));
  models.push_back(std::make_unique<SteeringAngle>());
  models.push_back(std::make_unique<RoadHeight>(15.0));
  models.push_back(std::make_unique<Point3dSensor>(Isometry3::Identity(), ahead(x, idx, 20, 4, 2)));
  Vector h;
  Matrix H;
  int ok = 0;
  for (auto _ : state) {
    ok = 0;
    for (const auto& m : models) ok += m->evaluate(x, idx, h, H);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["models"] = double(models.size());
  state.counters["evaluated"] = double(ok);  // all of them must be valid at this state
}

}  // namespace

BENCHMARK(BM_GpsPosition);
BENCHMARK(BM_OdometryTwist);
BENCHMARK(BM_Imu);
BENCHMARK(BM_SteeringAngle);
BENCHMARK(BM_RoadHeight);
BENCHMARK(BM_Point3dSensor);
BENCHMARK(BM_CameraPoint);
BENCHMARK(BM_CameraLine);
BENCHMARK(BM_CameraLineFilter2d);
BENCHMARK(BM_PolylineSegmentSelection)->Arg(0)->Arg(1);
BENCHMARK(BM_EpochModelEvaluations);
