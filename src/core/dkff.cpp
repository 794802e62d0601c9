// Dkff: time ordering of the queued measurements, one fusion epoch per distinct stamp, and exact re-filtering
// of out-of-order measurements from a bounded history of epochs (state, covariance, local-filter state,
// measurements). The epoch itself (eq 19-21) is FusionEngine's.
#include "dkff_localization/core/dkff.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dkff_localization/core/fusion_engine.h"

namespace dkff_localization {
namespace core {

std::string DkffConfig::validate() const {
  if (!(out_of_order_window_s >= 0.0) || !std::isfinite(out_of_order_window_s)) {
    return "out_of_order_window_s must be >= 0 and finite";
  }
  if (!(epoch_tolerance_s >= 0.0) || !std::isfinite(epoch_tolerance_s)) {
    return "epoch_tolerance_s must be >= 0 and finite";
  }
  if (max_queued < 1) return "max_queued must be >= 1";
  return std::string();
}

namespace {

struct Entry {
  Entry(double t, std::uint64_t s, int f, Measurement&& measurement)
      : t_s(t), seq(s), filter(f), m(std::move(measurement)) {}
  double t_s;
  std::uint64_t seq;  // arrival order, breaks ties between equal stamps
  int filter;
  Measurement m;
};

bool earlier(const Entry& a, const Entry& b) { return a.t_s < b.t_s || (a.t_s == b.t_s && a.seq < b.seq); }

struct Saved {  // the estimate and the local filters after an epoch (or at initialization)
  double t_s = 0.0;
  Vector x;
  Matrix P;
  std::vector<LocalFilterSnapshot> filters;
};

struct Epoch {
  double t_s = 0.0;
  std::vector<Entry> entries;
  Saved after;
};

// A recycled epoch keeps the capacity of a few measurements. The queue's buffer, grown in a stall and swapped
// into an epoch when the whole queue is one epoch, is released instead: kept, such buffers accumulated in the
// recycled epochs over a long run, one per stall of a new size (docs/ROBUSTNESS.md, Soak).
constexpr std::size_t kKeptEpochEntries = 16;
// The queue keeps its buffer up to this many measurements; beyond that it shrinks once it has drained.
constexpr std::size_t kKeptQueueEntries = 4096;

// The checks of z and R, with d a compile-time constant where it is small (the loops unroll: this runs for
// every arriving measurement): finite values, a positive diagonal, and symmetry to 1e-9 of the largest
// diagonal entry (the largest entry of a PD matrix).
template <int D>
bool usableNoise(const double* z, const double* R, int d_rt) {
  const int d = D > 0 ? D : d_rt;
  if (!allFiniteValues<D>(z, d) || !allFiniteValues<D * D>(R, d * d)) return false;
  double scale = 0.0;
  for (int i = 0; i < d; ++i) {
    if (!(R[i * d + i] > 0.0)) return false;
    scale = std::max(scale, R[i * d + i]);
  }
  for (int i = 1; i < d; ++i) {
    for (int j = 0; j < i; ++j) {
      if (std::abs(R[j * d + i] - R[i * d + j]) > 1e-9 * scale) return false;  // not symmetric
    }
  }
  return true;
}

// Measurement checks that do not need the state (the fusion checks the rest and counts it).
bool usable(const Measurement& m) {
  const Eigen::Index d = m.z.size();
  if (d == 0 || m.candidates.empty() || m.R.rows() != d || m.R.cols() != d) return false;
  const double *z = m.z.data(), *R = m.R.data();
  const int di = static_cast<int>(d);
  const bool noise_ok = d == 1   ? usableNoise<1>(z, R, di)
                        : d == 2 ? usableNoise<2>(z, R, di)
                        : d == 3 ? usableNoise<3>(z, R, di)
                                 : usableNoise<0>(z, R, di);
  if (!noise_ok) return false;
  for (const auto& c : m.candidates) {
    if (c == nullptr || c->dimension() != d) return false;
  }
  // A positive diagonal here; full positive definiteness is checked by the factorization at fusion time
  // (which counts a failure as invalid too), so the common case pays for one factorization only.
  return true;
}

}  // namespace

struct Dkff::Impl {
  std::shared_ptr<const MotionModel> model;
  DkffConfig config;
  std::unique_ptr<FusionEngine> engine;
  std::vector<LocalFilterConfig> configs;
  std::vector<std::uint64_t> dropped_late, invalid_on_arrival;
  mutable std::vector<LocalFilterStats> merged;
  DkffStatistics statistics;

  bool initialized = false;
  bool base_is_initial = true;  // the base is the initialization (measurements at its stamp may still fuse)
  Saved base;                   // the state before the oldest epoch in history
  std::deque<Epoch> history;
  std::vector<Epoch> spare;  // recycled epochs (their vectors keep their capacity)
  std::vector<Entry> pending;
  std::uint64_t next_seq = 0;
  std::vector<std::vector<const Measurement*>> per_filter;

  double t_now = 0.0;
  Vector x;
  Matrix P;

  void save(Saved& s) {
    engine->getState(s.t_s, s.x, s.P);
    engine->snapshot(s.filters);
  }

  void recycle(Epoch&& e) {
    if (e.entries.capacity() > kKeptEpochEntries) std::vector<Entry>().swap(e.entries);
    spare.push_back(std::move(e));
  }

  Epoch takeEpoch() {
    if (spare.empty()) return Epoch();
    Epoch e = std::move(spare.back());
    spare.pop_back();
    e.entries.clear();
    return e;
  }

  bool add(int id, double t_s, Measurement&& m) {
    if (id < 0 || id >= static_cast<int>(configs.size())) return false;
    if (!initialized) {
      ++dropped_late[id];
      return false;
    }
    if (!std::isfinite(t_s) || !usable(m)) {
      ++invalid_on_arrival[id];
      return false;
    }
    const double tol = config.epoch_tolerance_s;
    const bool too_old = t_s < t_now - config.out_of_order_window_s ||
                         (base_is_initial ? t_s < base.t_s - tol : t_s <= base.t_s + tol);
    if (too_old) {
      ++dropped_late[id];
      return false;
    }
    if (pending.size() >= config.max_queued) {
      ++dropped_late[id];
      ++statistics.dropped_queue_full;
      return false;
    }
    const double t_entry = std::max(t_s, base.t_s);
    if (pending.empty() || !(t_entry < pending.back().t_s)) {
      // In order (the common case): appended in place, m's buffers moved (not copied, no temporary Entry).
      pending.emplace_back(t_entry, next_seq++, id, std::move(m));
    } else {
      Entry e(t_entry, next_seq++, id, std::move(m));
      pending.insert(std::upper_bound(pending.begin(), pending.end(), e, earlier), std::move(e));
    }
    return true;
  }

  // A pending measurement at or before the last fused epoch: go back to the state before the first epoch it
  // affects and put that epoch's and all later epochs' measurements back into the queue.
  void rewindIfNeeded() {
    if (pending.empty() || history.empty()) return;
    const double tol = config.epoch_tolerance_s;
    const double t_first = pending.front().t_s;
    if (t_first > history.back().t_s + tol) return;
    std::size_t k = history.size();
    while (k > 0 && history[k - 1].t_s + tol >= t_first) --k;
    const Saved& before = k == 0 ? base : history[k - 1].after;
    engine->setState(before.t_s, before.x, before.P);
    engine->restore(before.filters, history[k].t_s);
    for (std::size_t i = k; i < history.size(); ++i) {
      for (Entry& e : history[i].entries) pending.push_back(std::move(e));
    }
    std::sort(pending.begin(), pending.end(), earlier);
    while (history.size() > k) {
      recycle(std::move(history.back()));
      history.pop_back();
    }
    ++statistics.refilters;
  }

  void processUntil(double t_s) {
    if (!initialized) return;
    rewindIfNeeded();
    const double tol = config.epoch_tolerance_s;
    std::size_t begin = 0;
    while (begin < pending.size() && pending[begin].t_s <= t_s) {
      const double t_epoch = pending[begin].t_s;
      std::size_t end = begin;
      while (end < pending.size() && pending[end].t_s <= t_epoch + tol) ++end;
      Epoch epoch = takeEpoch();
      epoch.t_s = t_epoch;
      if (begin == 0 && end == pending.size()) {
        std::swap(epoch.entries, pending);  // the whole queue is one epoch: no entry is moved
        pending.clear();
        begin = end = 0;
      } else {
        for (std::size_t i = begin; i < end; ++i) epoch.entries.push_back(std::move(pending[i]));
      }
      for (auto& list : per_filter) list.clear();
      for (const Entry& e : epoch.entries) per_filter[e.filter].push_back(&e.m);
      if (!engine->processEpoch(t_epoch, per_filter)) ++statistics.fusion_failures;
      ++statistics.epochs;
      save(epoch.after);
      history.push_back(std::move(epoch));
      begin = end;
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(begin));
    if (pending.capacity() > kKeptQueueEntries && pending.size() < kKeptQueueEntries / 4) pending.shrink_to_fit();
    if (!history.empty()) {
      engine->getState(t_now, x, P);
      // Keep the epochs inside the window; the newest one older than it becomes the base.
      const double oldest = t_now - config.out_of_order_window_s;
      while (!history.empty() && history.front().t_s < oldest) {
        std::swap(base, history.front().after);
        base_is_initial = false;
        recycle(std::move(history.front()));
        history.pop_front();
      }
    }
    statistics.history_epochs = history.size();
    statistics.queued = pending.size();
  }

  void clearQueues() {
    for (Epoch& e : history) recycle(std::move(e));
    history.clear();
    pending.clear();
    statistics.history_epochs = 0;
    statistics.queued = 0;
  }
};

Dkff::Dkff(std::shared_ptr<const MotionModel> model, const DkffConfig& config) : impl_(new Impl) {
  if (model == nullptr) throw std::invalid_argument("Dkff: null motion model");
  const std::string error = config.validate();
  if (!error.empty()) throw std::invalid_argument("Dkff: " + error);
  impl_->model = model;
  impl_->config = config;
  impl_->engine = FusionEngine::create(model);
  impl_->x = Vector::Zero(model->size());
  impl_->P = Matrix::Identity(model->size(), model->size());
}

Dkff::~Dkff() = default;

int Dkff::addLocalFilter(const LocalFilterConfig& config) {
  const std::string error = config.validate();
  if (!error.empty()) throw std::invalid_argument("local filter '" + config.name + "': " + error);
  impl_->configs.push_back(config);
  impl_->dropped_late.push_back(0);
  impl_->invalid_on_arrival.push_back(0);
  impl_->per_filter.emplace_back();
  const int id = impl_->engine->addLocalFilter(config);
  if (impl_->initialized) impl_->engine->snapshot(impl_->base.filters);
  return id;
}

std::size_t Dkff::numLocalFilters() const { return impl_->configs.size(); }

const LocalFilterConfig& Dkff::localFilterConfig(int id) const { return impl_->configs.at(id); }

const LocalFilterStats& Dkff::stats(int id) const {
  Impl& d = *impl_;
  d.merged.resize(d.configs.size());
  LocalFilterStats& s = d.merged.at(id);
  s = d.engine->stats(id);
  s.dropped_late += d.dropped_late[id];
  s.rejected_invalid += d.invalid_on_arrival[id];
  return s;
}

bool Dkff::initialize(double t_s, const Vector& x, const Matrix& P) {
  Impl& d = *impl_;
  if (!d.engine->setState(t_s, x, P)) return false;
  d.clearQueues();
  d.initialized = true;
  d.base_is_initial = true;
  d.save(d.base);
  d.engine->getState(d.t_now, d.x, d.P);
  return true;
}

void Dkff::reset() {
  impl_->clearQueues();
  impl_->initialized = false;
  impl_->engine->resetMonitors();
}

bool Dkff::initialized() const { return impl_->initialized; }

bool Dkff::addMeasurement(int id, double t_s, const Measurement& m) {
  return impl_->add(id, t_s, Measurement(m));
}

bool Dkff::addMeasurement(int id, double t_s, Measurement&& m) { return impl_->add(id, t_s, std::move(m)); }

void Dkff::processUntil(double t_s) { impl_->processUntil(t_s); }

void Dkff::predicted(double t_s, Vector& x, Matrix& P) const {
  x = impl_->x;
  P = impl_->P;
  const double dt = t_s - impl_->t_now;
  if (!impl_->initialized || !(dt > 0.0)) return;
  Matrix F, Q;
  impl_->model->predict(x, dt, F, Q);
  if (!x.allFinite() || !F.allFinite() || !Q.allFinite()) {
    x = impl_->x;
    return;
  }
  P = F * P * F.transpose() + Q;
  P = 0.5 * (P + P.transpose());
}

double Dkff::time() const { return impl_->t_now; }
const Vector& Dkff::state() const { return impl_->x; }
const Matrix& Dkff::covariance() const { return impl_->P; }
const MotionModel& Dkff::motionModel() const { return *impl_->model; }
const DkffStatistics& Dkff::statistics() const { return impl_->statistics; }

}  // namespace core
}  // namespace dkff_localization
