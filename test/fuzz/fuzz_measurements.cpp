// libFuzzer target over the measurement updates: the core's measurement models (random states, parameters and
// measurements), the motion models' prediction, whole Dkff runs (random local filters, measurements with
// hostile values and covariances, stamps out of order, resets) and, when built with the ROS layer
// (DKFF_FUZZ_ROS), the message conversion and validation of LocalizerCore (fuzz_conversion.cpp).
// Properties asserted (FUZZ_CHECK aborts): no crash, no ASan/UBSan finding, the models keep their contract,
// and the filter's state and covariance stay finite (and the covariance symmetric with a positive diagonal)
// whatever it is fed. Build and run: `make fuzz` (FUZZ_SECONDS=60 by default).
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "dkff_localization/core/dkff.h"
#include "dkff_localization/core/filter2d.h"
#include "dkff_localization/core/filter3d.h"
#include "fuzz_models.h"

#ifdef DKFF_FUZZ_ROS
namespace dkff_fuzz {
void fuzzConversion(FuzzInput& in);  // fuzz_conversion.cpp
}
#endif

namespace dkff_fuzz {
namespace {

using core::Matrix;
using core::Vector;

core::StateIndex randomLayout(FuzzInput& in) {
  return in.flag() ? core::StateIndex::filter3d() : core::StateIndex::filter2d();
}

/// Every model kind at one random state, with a measurement near h(x) and a random one.
void fuzzModels(FuzzInput& in) {
  const core::StateIndex idx = randomLayout(in);
  Sanity s;
  const Vector x = randomState(in, idx, s);
  const auto camera = randomCamera(in, s);
  while (!in.exhausted()) {
    Sanity ms = s;
    const int kind = in.range(0, kNumModelKinds - 1);
    const auto model = randomModel(in, kind, x, idx, camera, ms);
    Vector z(model->dimension());
    for (int i = 0; i < z.size(); ++i) z(i) = in.value(-1000, 1000, &ms.hostile);
    const bool camera_kind = kind == 6 || kind == 7;
    checkModel(*model, x, idx, z, ms.sane() && (!camera_kind || camera->valid()), kind == 8);
  }
}

/// Filter3D / Filter2D prediction over a random interval from a random state.
void fuzzPrediction(FuzzInput& in) {
  core::MotionParams params;
  params.profile = in.flag() ? core::VehicleProfile::kCar : core::VehicleProfile::kSkid;
  params.wheelbase_m = in.real(0.3, 6.0);
  params.max_step_s = in.real(0.001, 0.5);
  const bool is3d = in.flag();
  std::shared_ptr<core::MotionModel> model;
  if (is3d) {
    model = std::make_shared<core::Filter3D>(params);
  } else {
    model = std::make_shared<core::Filter2D>(params);
  }
  Sanity s;
  Vector x = randomState(in, model->index(), s);
  const double dt_s = in.flag() ? in.value(0.0, 1.0, &s.hostile) : in.value(0.0, 120.0, &s.hostile);
  Matrix F, Q;
  model->predict(x, dt_s, F, Q);
  const int n = model->size();
  FUZZ_CHECK(x.size() == n && F.rows() == n && F.cols() == n && Q.rows() == n && Q.cols() == n, "sizes");
  if (!s.sane()) return;
  FUZZ_CHECK(x.allFinite() && F.allFinite() && Q.allFinite(), model->name().c_str());
  FUZZ_CHECK((Q - Q.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + Q.cwiseAbs().maxCoeff()),
             "Q symmetric");
  FUZZ_CHECK((Q.diagonal().array() >= 0.0).all(), "Q diagonal >= 0");
}

/// The filter invariants that hold whatever it was fed.
void checkFilter(const core::Dkff& dkff) {
  const Vector& x = dkff.state();
  const Matrix& P = dkff.covariance();
  FUZZ_CHECK(x.allFinite(), "Dkff state finite");
  FUZZ_CHECK(P.allFinite(), "Dkff covariance finite");
  FUZZ_CHECK((P - P.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + P.cwiseAbs().maxCoeff()),
             "Dkff covariance symmetric");
  FUZZ_CHECK((P.diagonal().array() > 0.0).all(), "Dkff covariance diagonal > 0");
  FUZZ_CHECK(std::isfinite(dkff.time()), "Dkff time finite");
}

/// A time relative to the filter's: mostly a little ahead or behind, sometimes far away or not finite.
double randomStamp(FuzzInput& in, double t_now_s) {
  switch (in.byte() % 8) {
    case 0:
      return t_now_s - in.real(0.0, 3.0);  // out of order, inside or beyond the window
    case 1:
      return in.special();
    case 2:
      return t_now_s;  // duplicated stamp
    default:
      return t_now_s + in.real(0.0, 0.5);
  }
}

/// A measurement for the filter: 1-3 candidates of one model kind (association), z near h at the current
/// estimate or arbitrary, R usually SPD.
core::Measurement randomMeasurement(FuzzInput& in, const core::Dkff& dkff,
                                    const std::shared_ptr<const core::CameraProjection>& camera) {
  const core::StateIndex& idx = dkff.motionModel().index();
  Sanity s;
  const Vector& x = dkff.state();
  const int kind = in.range(0, kNumModelKinds - 1);
  core::Measurement m;
  const int n = in.range(1, 3);
  for (int i = 0; i < n; ++i) m.candidates.push_back(randomModel(in, kind, x, idx, camera, s));
  if (in.byte() % 16 == 0) m.candidates.push_back(nullptr);  // a null model must be refused, not used
  const int d = m.candidates.front()->dimension();
  Vector h;
  Matrix H;
  if (in.byte() % 4 != 0 && m.candidates.front()->evaluate(x, idx, h, H)) {
    m.z = h;
    for (int i = 0; i < d; ++i) m.z(i) += in.real(-1, 1) * std::pow(10.0, in.real(-3, 2));
  } else {
    m.z.resize(in.byte() % 8 == 0 ? in.range(0, 4) : d);
    for (int i = 0; i < m.z.size(); ++i) m.z(i) = in.value(-1000, 1000, &s.hostile);
  }
  m.R = randomCovariance(in, d, s);
  return m;
}

void fuzzDkff(FuzzInput& in) {
  core::DkffConfig config;
  config.out_of_order_window_s = in.real(0.0, 2.0);
  config.epoch_tolerance_s = in.flag() ? 1e-6 : in.real(0.0, 0.05);
  config.max_queued = static_cast<std::size_t>(in.range(1, 300));
  std::shared_ptr<const core::MotionModel> model;
  core::MotionParams params;
  params.profile = in.flag() ? core::VehicleProfile::kCar : core::VehicleProfile::kSkid;
  // Few sub-steps per prediction: a 120 s interval of 2000 instrumented sub-steps would cost a second per
  // input (the sub-step cap itself is exercised here; fuzzPrediction covers the default step lengths).
  params.max_step_s = in.real(0.01, 0.5);
  params.max_substeps = in.range(1, 100);
  if (in.flag()) {
    model = std::make_shared<core::Filter3D>(params);
  } else {
    model = std::make_shared<core::Filter2D>(params);
  }
  core::Dkff dkff(model, config);
  const int filters = in.range(1, 4);
  for (int i = 0; i < filters; ++i) {
    core::LocalFilterConfig c;
    c.name = "f" + std::to_string(i);
    c.gate_probability = in.flag() ? in.real(0.5, 0.99999) : (in.flag() ? 0.0 : in.special());
    c.max_iterations = in.range(0, 4);
    c.fault_exclusion = in.flag();
    c.exclusion_time_s = in.real(0.0, 3.0);
    c.readmission_time_s = in.real(0.0, 3.0);
    c.max_exclusion_time_s = in.real(-1.0, 5.0);
    try {
      dkff.addLocalFilter(c);
    } catch (const std::invalid_argument&) {
      FUZZ_CHECK(!c.validate().empty(), "addLocalFilter throws only for a config validate() refuses");
    }
  }
  const int num_filters = static_cast<int>(dkff.numLocalFilters());
  if (num_filters == 0) return;
  const auto camera = std::make_shared<core::CameraProjection>(
      core::PinholeIntrinsics{800.0, 800.0, 640.0, 360.0, 1280, 720}, [] {
        core::Isometry3 T = core::Isometry3::Identity();
        T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
        T.translation() = core::Vector3(1.5, 0.0, 1.4);
        return T;
      }());

  Sanity s;
  const double t0 = in.flag() ? in.real(0.0, 2e9) : in.special();
  const bool init_ok =
      dkff.initialize(t0, randomState(in, model->index(), s), randomStateCovariance(in, model->size(), s));
  if (s.sane() && std::isfinite(t0)) FUZZ_CHECK(init_ok, "initialize with a sane state");
  checkFilter(dkff);

  for (int op = 0; op < 200 && !in.exhausted(); ++op) {
    switch (in.byte() % 8) {
      case 0:
      case 1:
      case 2:
      case 3: {
        const int id = in.byte() % 32 == 0 ? in.range(-2, num_filters + 2) : in.range(0, num_filters - 1);
        dkff.addMeasurement(id, randomStamp(in, dkff.time()), randomMeasurement(in, dkff, camera));
        break;
      }
      case 4:
      case 5:
        dkff.processUntil(randomStamp(in, dkff.time()));
        break;
      case 6: {
        // Long intervals (a 60 s outage) cost up to max_substeps motion steps: keep them rare.
        const double dt_s = in.byte() % 16 == 0 ? in.real(0.0, 120.0) : in.real(0.0, 2.0);
        Vector x;
        Matrix P;
        dkff.predicted(dkff.time() + dt_s, x, P);
        FUZZ_CHECK(x.allFinite() && P.allFinite(), "predicted() finite");
        break;
      }
      default:
        if (in.flag()) {
          dkff.reset();
        } else {
          Sanity si;
          dkff.initialize(dkff.time() + in.real(-5, 5), randomState(in, model->index(), si),
                          randomStateCovariance(in, model->size(), si));
        }
        break;
    }
    checkFilter(dkff);
    for (int i = 0; i < num_filters; ++i) {
      const core::LocalFilterStats& st = dkff.stats(i);
      FUZZ_CHECK(std::isfinite(st.nis) && std::isfinite(st.nis_average), "NIS finite");
    }
  }
  FUZZ_CHECK(dkff.statistics().queued <= config.max_queued, "queue bounded by max_queued");
}

}  // namespace
}  // namespace dkff_fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dkff_fuzz::FuzzInput in(data, size);
  switch (in.byte() % 4) {
    case 0:
      dkff_fuzz::fuzzModels(in);
      break;
    case 1:
      dkff_fuzz::fuzzPrediction(in);
      break;
    case 2:
      dkff_fuzz::fuzzDkff(in);
      break;
    default:
#ifdef DKFF_FUZZ_ROS
      dkff_fuzz::fuzzConversion(in);
#else
      dkff_fuzz::fuzzDkff(in);
#endif
      break;
  }
  return 0;
}
