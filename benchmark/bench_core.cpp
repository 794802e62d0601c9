// Cost of the DKFF core: one full fusion epoch (6 contributing local filters: GPS, odometry, IMU, steering,
// 50 camera points, 20 camera lines) for Filter3D and Filter2D with the package's measurement models, the
// same epoch with LinearMeasurement stand-ins of the same dimensions (the fusion alone), and prediction
// alone. Run: dkff_core_benchmark --benchmark_filter=Core --benchmark_min_time=0.2
#include <benchmark/benchmark.h>
#include <time.h>

#include <memory>
#include <random>
#include <vector>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/filter3d.h"
#include "dkff_localization/core/linear_measurement.h"
#include "dkff_localization/core/measurements/camera_line.h"
#include "dkff_localization/core/measurements/camera_point.h"
#include "dkff_localization/core/measurements/gps_position.h"
#include "dkff_localization/core/measurements/imu.h"
#include "dkff_localization/core/measurements/odometry_twist.h"
#include "dkff_localization/core/measurements/steering_angle.h"
#include "dkff_localization/core/measurements/vehicle_pose.h"

namespace {

using namespace dkff_localization::core;

constexpr double kEpochDt = 0.01;  // [s] the epoch 10 ms after the initialization

// CPU time of this thread [s]: the machine is shared, so wall time would count other processes' time slices.
double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

Vector coreBenchState(const StateIndex& idx) {
  Vector x = Vector::Zero(idx.size);
  x(idx.x) = 120.0, x(idx.y) = -40.0, x(idx.yaw) = 0.35, x(idx.phi) = 0.02;
  x(idx.vx) = 9.0 * std::cos(0.35), x(idx.vy) = 9.0 * std::sin(0.35);
  x(idx.yaw_rate) = 9.0 * std::tan(0.02) / 2.7;
  if (StateIndex::has(idx.alpha)) x(idx.z) = 3.0, x(idx.alpha) = 0.03, x(idx.c0) = 1e-4;
  return x;
}

Matrix coreBenchCovariance(const StateIndex& idx) {
  Vector d = Vector::Constant(idx.size, 0.01);
  if (StateIndex::has(idx.c0)) d(idx.c0) = 1e-8, d(idx.c1) = 1e-12;
  return d.asDiagonal();
}

struct Input {
  int filter;
  Measurement m;
};

// The six local filters' measurements at t = kEpochDt, with z = h(x) at the predicted state (all pass the
// gate).
std::vector<Input> epochInputs(const MotionModel& model, bool linear_stand_ins) {
  const StateIndex& idx = model.index();
  const bool is3d = StateIndex::has(idx.z);
  Vector x = coreBenchState(idx);
  Matrix F, Q;
  model.predict(x, kEpochDt, F, Q);
  std::vector<std::pair<int, MeasurementModelPtr>> models;
  Isometry3 base_T_optical = Isometry3::Identity();
  base_T_optical.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  base_T_optical.translation() = Vector3(1.5, 0.0, 1.4);
  auto cam = std::make_shared<const CameraProjection>(PinholeIntrinsics{1000, 1000, 640, 360, 1280, 720},
                                                      base_T_optical);
  const VehiclePose pose = VehiclePose::fromState(x, idx);
  models.emplace_back(0, std::make_shared<GpsPosition>(Vector3(1.0, 0.0, 1.6), is3d));
  models.emplace_back(1, std::make_shared<OdometryTwist>(true, true));
  models.emplace_back(2, std::make_shared<Imu>(true, is3d, is3d));
  models.emplace_back(3, std::make_shared<SteeringAngle>());
  for (int i = 0; i < 50; ++i) {
    const Vector3 p = pose.toMap(Vector3(10.0 + i, (i % 7) - 3.0, 1.0 + i % 3));
    models.emplace_back(4, std::make_shared<CameraPoint>(cam, p));
  }
  for (int i = 0; i < 20; ++i) {
    const double lateral = (i % 2) ? 1.8 : -1.8;
    models.emplace_back(5, std::make_shared<CameraLine>(cam, pose.toMap(Vector3(5.0 + 3 * i, lateral, 0)),
                                                        pose.toMap(Vector3(8.0 + 3 * i, lateral, 0))));
  }
  std::vector<Input> inputs;
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& [filter, mm] : models) {
    Vector h;
    Matrix H;
    if (!mm->evaluate(x, idx, h, H)) continue;
    const int d = static_cast<int>(h.size());
    Matrix R = Matrix::Identity(d, d) * (filter >= 4 ? 4.0 : 0.01);  // 2 px / 0.1 units
    if (filter == 5) R(1, 1) = 1e-4;                                 // line angle [rad^2]
    if (linear_stand_ins) {  // the same dimensions and Jacobian, z = H x + b linear
      const Vector b = h - H * x;
      mm = std::make_shared<LinearMeasurement>(H, b);
    }
    for (int i = 0; i < d; ++i) h(i) += 0.1 * std::sqrt(R(i, i)) * g(rng);
    inputs.push_back(Input{filter, Measurement{{mm}, h, R}});
  }
  return inputs;
}

void runEpoch(benchmark::State& state, std::shared_ptr<const MotionModel> model, bool linear_stand_ins) {
  const std::vector<Input> inputs = epochInputs(*model, linear_stand_ins);
  Dkff dkff(model);
  for (int f = 0; f < 6; ++f) dkff.addLocalFilter(LocalFilterConfig());
  const Vector x0 = coreBenchState(model->index());
  const Matrix P0 = coreBenchCovariance(model->index());
  std::vector<Input> batch;
  std::uint64_t used_before = 0;
  for (auto _ : state) {
    dkff.initialize(0.0, x0, P0);
    batch = inputs;  // copies made outside the timed part; they are moved into the filter
    used_before = 0;
    for (int f = 0; f < 6; ++f) used_before += dkff.stats(f).used;
    const double start = threadCpuSeconds();
    for (Input& in : batch) dkff.addMeasurement(in.filter, kEpochDt, std::move(in.m));
    dkff.processUntil(kEpochDt);
    state.SetIterationTime(threadCpuSeconds() - start);
  }
  std::uint64_t used = 0;
  for (int f = 0; f < 6; ++f) used += dkff.stats(f).used;
  state.counters["measurements"] = double(inputs.size());
  state.counters["used_per_epoch"] = double(used - used_before);  // all must pass the gate
}

void BM_CoreEpochFilter3D(benchmark::State& s) { runEpoch(s, std::make_shared<Filter3D>(), false); }
void BM_CoreEpochFilter2D(benchmark::State& s) { runEpoch(s, std::make_shared<Filter2D>(), false); }
void BM_CoreEpochFilter3DLinearStandIns(benchmark::State& s) {
  runEpoch(s, std::make_shared<Filter3D>(), true);
}
void BM_CoreEpochFilter2DLinearStandIns(benchmark::State& s) {
  runEpoch(s, std::make_shared<Filter2D>(), true);
}

template <typename Model>
void BM_CorePredict(benchmark::State& state) {
  const Model model;
  const double dt = state.range(0) * 1e-3;
  const Vector x0 = coreBenchState(model.index());
  Vector x = x0;
  Matrix F, Q;
  for (auto _ : state) {
    x = x0;
    model.predict(x, dt, F, Q);
    benchmark::DoNotOptimize(Q.data());
  }
}

}  // namespace

BENCHMARK(BM_CoreEpochFilter3D)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoreEpochFilter2D)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoreEpochFilter3DLinearStandIns)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoreEpochFilter2DLinearStandIns)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_CorePredict, Filter3D)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_CorePredict, Filter2D)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond);
