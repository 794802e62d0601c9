// Local filter of the DKFF (paper eq 19/20) in information form, with gating, association, iterated
// linearization and the consistency monitor.
#include "dkff_localization/core/local_filter.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "dkff_localization/core/information_update.h"

namespace dkff_localization {
namespace core {

std::string LocalFilterConfig::validate() const {
  if (!(gate_probability < 1.0) || std::isnan(gate_probability)) return "gate_probability must be < 1";
  if (max_iterations < 1 || max_iterations > 100) return "max_iterations must be in [1, 100]";
  if (!(consistency_probability > 0.0 && consistency_probability < 1.0)) {
    return "consistency_probability must be in (0, 1)";
  }
  if (!(exclusion_time_s >= 0.0) || !std::isfinite(exclusion_time_s)) return "exclusion_time_s must be >= 0";
  if (!(readmission_time_s >= 0.0) || !std::isfinite(readmission_time_s)) {
    return "readmission_time_s must be >= 0";
  }
  if (!(nis_window_s > 0.0) || !std::isfinite(nis_window_s)) return "nis_window_s must be > 0";
  return std::string();
}

template <int N>
LocalFilter<N>::LocalFilter(const LocalFilterConfig& config, int state_size)
    : config_(config),
      state_size_(state_size),
      gate_(config.gate_probability),
      association_gate_(config.gate_probability > 0.0 ? config.gate_probability : 0.999),
      consistency_gate_(config.consistency_probability),
      monitor_(ConsistencyMonitor::Config{config.fault_exclusion, config.exclusion_time_s,
                                          config.readmission_time_s, config.nis_window_s}) {
  Y_[0].setZero(state_size, state_size), Y_[1].setZero(state_size, state_size);
  Y_next_.setZero(state_size, state_size);
  y_.setZero(state_size), y_next_.setZero(state_size), dx_.setZero(state_size), dx_next_.setZero(state_size);
}

template <int N>
typename LocalFilter<N>::Workspace& LocalFilter<N>::workspace(int dim) {
  if (static_cast<int>(workspaces_.size()) <= dim) workspaces_.resize(dim + 1);
  return workspaces_[dim];
}

template <int N>
bool LocalFilter<N>::evaluateInto(const Measurement& m, const MeasurementModel& mm, const StateIndex& idx,
                                  const Vector& x, const MatrixN& M) {
  const int d = mm.dimension();
  if (d < 1 || m.z.size() != d || m.R.rows() != d || m.R.cols() != d) return false;
  Workspace& w = workspace(d);
  w.R_model.resize(0, 0);
  // prepare() rejects non-finite H or r and an R that is not positive definite.
  if (d <= SparseJacobian::kMaxRows && mm.hasSparseJacobian()) {  // r and H by its columns in one call
    w.r.resize(d);
    return mm.evaluateSparse(x, idx, m.z, w.r.data(), sparse_) &&
           gathered_.prepare(sparse_, state_size_, m.R, w.r);
  }
  if (!mm.evaluateAtPrior(x, M, idx, w.h, w.H, w.R_model)) return false;
  if (w.h.size() != d || w.H.rows() != d || w.H.cols() != state_size_) return false;
  if (w.R_model.size() != 0 && (w.R_model.rows() != d || w.R_model.cols() != d)) return false;
  mm.residualInto(m.z, w.h, w.r);
  if (w.r.size() != d) return false;
  // Rows compared with -h (an equivalent form of h, e.g. a flipped Hesse line): their Jacobian is -H.
  if (const std::uint32_t flips = mm.residualRowFlips(m.z, w.h)) {
    for (int k = 0; k < d; ++k) {
      if ((flips >> k) & 1u) {
        w.H.row(k) = -w.H.row(k);
        if (w.R_model.size() != 0) {  // S R_model S
          w.R_model.row(k) = -w.R_model.row(k);
          w.R_model.col(k) = -w.R_model.col(k);
        }
      }
    }
  }
  if (w.R_model.size() != 0) w.R_total = m.R + w.R_model;
  return gathered_.prepare(w.H, noise(m, w), w.r);
}

template <int N>
bool LocalFilter<N>::score(const FeedbackPrior<N>& prior, const MotionModel& model, const Measurement& m,
                           const MeasurementModel& mm, double& d2) {
  return evaluateInto(m, mm, model.index(), prior.m_dynamic, prior.M) && gathered_.nis(prior.M, d2);
}

template <int N>
bool LocalFilter<N>::accumulate(const Measurement& m, const MeasurementModel& mm, const StateIndex& idx,
                                const Vector& x_lin, const MatrixN& M, const VectorN& dx_lin, bool reuse,
                                MatrixN& Y, VectorN& y, double& r_Rinv_r) {
  if (!reuse && !evaluateInto(m, mm, idx, x_lin, M)) return false;
  gathered_.accumulate(dx_lin, Y, y, r_Rinv_r);
  return true;
}

template <int N>
bool LocalFilter<N>::update(const FeedbackPrior<N>& prior, const MotionModel& model,
                            const std::vector<const Measurement*>& measurements, LocalContribution<N>& out) {
  const StateIndex& idx = model.index();
  accepted_.clear();
  MatrixN& Y = Y_[work_];  // the other buffer holds the support information
  Y.setZero(state_size_, state_size_);
  y_.setZero(state_size_);
  dx_.setZero(state_size_);
  double r_Rinv_r = 0.0;
  int outside_gate = 0, dof_nis = 0;
  stats_.last_stamp_s = prior.t_s;

  // Gating and association at the prior; the measurements that pass are accumulated at once (linearized at
  // m).
  for (const Measurement* m : measurements) {
    if (m == nullptr || m->candidates.empty()) {
      ++stats_.rejected_invalid;
      continue;
    }
    const MeasurementModel* chosen = nullptr;
    double d2 = 0.0;
    bool reuse = false;
    const int dim = static_cast<int>(m->z.size());  // = the model's dimension once scored (evaluateInto)
    if (m->candidates.size() == 1) {
      const MeasurementModel* mm = m->candidates.front().get();
      if (mm == nullptr || !score(prior, model, *m, *mm, d2)) {
        ++stats_.rejected_invalid;
        continue;
      }
      if (!gate_.accepts(d2, dim)) {
        ++stats_.rejected_gate, ++outside_gate;
        continue;
      }
      chosen = mm, reuse = true;
    } else {
      scores_.assign(m->candidates.size(), CandidateScore());
      for (std::size_t c = 0; c < m->candidates.size(); ++c) {
        const MeasurementModel* mm = m->candidates[c].get();
        scores_[c].valid = mm != nullptr && score(prior, model, *m, *mm, scores_[c].d2);
      }
      const AssociationResult a = associateNearest(scores_, association_gate_.threshold(dim));
      if (a.status == AssociationStatus::kInvalid) {
        ++stats_.rejected_invalid;
        continue;
      }
      if (a.status == AssociationStatus::kOutsideGate) {
        ++stats_.rejected_gate, ++outside_gate;
        continue;
      }
      if (a.status == AssociationStatus::kAmbiguous) {
        ++stats_.rejected_gate, ++stats_.rejected_ambiguous;
        continue;
      }
      chosen = m->candidates[a.index].get();
    }
    if (!accumulate(*m, *chosen, idx, prior.m_dynamic, prior.M, dx_, reuse, Y, y_, r_Rinv_r)) {
      ++stats_.rejected_invalid;
      continue;
    }
    accepted_.push_back(Accepted{m, chosen});
    dof_nis += dim;
  }

  if (accepted_.empty()) {
    // Every measurement outside the gate counts as an inconsistent epoch (the monitor of an excluded filter
    // keeps running on it); only invalid or ambiguous data gives no verdict.
    if (outside_gate > 0) {
      stats_.excluded = monitor_.record(prior.t_s, false);
      stats_.exclusions = monitor_.timers().exclusions;
    }
    return false;
  }

  // Local posterior P_i^-1 = M^-1 + Y, x_i = m + P_i y (eq 19/20); dx = P_i y is needed only to relinearize.
  double y_P_y = 0.0;
  if (!posterior<N>(prior.M, Y, y_, dx_, y_P_y)) {
    stats_.rejected_invalid += accepted_.size();
    return false;
  }
  // Stacked NIS of the update at the prior by Woodbury: r^T S^-1 r = r^T R^-1 r - y^T P_i y.
  const double nis = std::max(0.0, r_Rinv_r - y_P_y);

  // Iterated linearization (Gauss-Newton on the local MAP problem): relinearize at x_i = m + dx.
  for (int it = 1; it < config_.max_iterations; ++it) {
    x_lin_ = prior.m_dynamic;
    x_lin_ += dx_;
    model.normalize(x_lin_);
    const VectorN dx_lin = model.difference(x_lin_, prior.m_dynamic);
    Y_next_.setZero(state_size_, state_size_);
    y_next_.setZero(state_size_);
    double unused = 0.0;
    bool ok = true;
    for (const Accepted& a : accepted_) {
      ok = ok && accumulate(*a.measurement, *a.model, idx, x_lin_, prior.M, dx_lin, false, Y_next_, y_next_,
                            unused);
    }
    if (!ok) break;  // h undefined at the iterate: keep the last good linearization
    double unused_q = 0.0;
    if (!posterior<N>(prior.M, Y_next_, y_next_, dx_next_, unused_q)) break;
    const double change = (dx_next_ - dx_).norm();
    Y.swap(Y_next_), y_.swap(y_next_), dx_.swap(dx_next_);
    if (change <= 1e-10 * (1.0 + dx_.norm())) break;
  }

  // Fault detection: x_i - m against N(0, M - P_i), in information form.
  int dof = 0;
  const double consistency = observedLocalMasterStatistic<N>(Y, y_, prior.M, dof);
  stats_.nis = nis;
  monitor_.addNis(prior.t_s, nis, dof_nis);
  stats_.nis_average = monitor_.nisAverage();
  stats_.consistency = std::isfinite(consistency) ? consistency : 0.0;
  stats_.consistency_dof = dof;
  stats_.consistency_threshold = consistency_gate_.threshold(std::max(dof, 1));
  const bool consistent = std::isfinite(consistency) && consistency <= stats_.consistency_threshold;
  stats_.excluded = monitor_.record(prior.t_s, consistent);
  stats_.exclusions = monitor_.timers().exclusions;
  if (stats_.excluded) {
    stats_.excluded_count += accepted_.size();
    return false;
  }
  stats_.used += accepted_.size();
  out.Y = &Y;
  out.y = &y_;
  // A consistent contribution becomes the support information: the buffers swap roles (no copy), and the
  // next update writes into the other one (out stays valid until then).
  if (consistent) has_support_ = true, support_time_s_ = prior.t_s, work_ = 1 - work_;
  return true;
}

template <int N>
bool LocalFilter<N>::wantsForcedReadmission(double t_s) const {
  return config_.max_exclusion_time_s > 0.0 && monitor_.excludedLongerThan(t_s, config_.max_exclusion_time_s);
}

template <int N>
bool LocalFilter<N>::probe(const FeedbackPrior<N>& prior, const MotionModel& model,
                           const std::vector<const Measurement*>& measurements, MatrixN& Y,
                           VectorN& dx_full) {
  Y.setZero(state_size_, state_size_);
  VectorN y = VectorN::Zero(state_size_);
  dx_.setZero(state_size_);
  double unused = 0.0;
  int count = 0;
  for (const Measurement* m : measurements) {
    if (m == nullptr || m->candidates.empty()) continue;
    const MeasurementModel* chosen = nullptr;
    double best = 0.0;
    for (const auto& c : m->candidates) {  // nearest valid candidate, no gate
      double d2 = 0.0;
      if (c != nullptr && score(prior, model, *m, *c, d2) && (chosen == nullptr || d2 < best)) {
        chosen = c.get(), best = d2;
      }
    }
    if (chosen != nullptr &&
        accumulate(*m, *chosen, model.index(), prior.m_dynamic, prior.M, dx_, false, Y, y, unused)) {
      ++count;
    }
  }
  if (count == 0) return false;
  const Eigen::SelfAdjointEigenSolver<MatrixN> es(Y);
  if (es.info() != Eigen::Success) return false;
  const double largest = es.eigenvalues().cwiseAbs().maxCoeff();
  VectorN inv = es.eigenvalues();
  for (Eigen::Index i = 0; i < inv.size(); ++i) inv(i) = inv(i) > 1e-9 * largest ? 1.0 / inv(i) : 0.0;
  dx_full = es.eigenvectors() * (inv.asDiagonal() * (es.eigenvectors().transpose() * y));
  return dx_full.allFinite();
}

template <int N>
void LocalFilter<N>::forceReadmission(double t_s) {
  monitor_.forceReadmission(t_s);
  stats_.excluded = false;
  stats_.forced_readmissions = monitor_.timers().forced_readmissions;
}

template <int N>
void LocalFilter<N>::snapshot(Snapshot& out) const {
  out.stats = stats_;
  out.timers = monitor_.timers();
  out.has_support = has_support_;
  out.support_time_s = support_time_s_;
  out.support_information = Y_[1 - work_];
}

template <int N>
void LocalFilter<N>::restore(const Snapshot& s, double t_s) {
  stats_ = s.stats;
  has_support_ = s.has_support;
  support_time_s_ = s.support_time_s;
  if (s.support_information.rows() == state_size_ && s.support_information.cols() == state_size_) {
    Y_[1 - work_] = s.support_information;
  }
  monitor_.rewind(s.timers, t_s);
  stats_.nis_average = monitor_.nisAverage();
}

template <int N>
void LocalFilter<N>::resetMonitor() {
  monitor_.clear();
  has_support_ = false;
  stats_.excluded = false;
  stats_.nis = stats_.nis_average = stats_.consistency = 0.0;
}

template class LocalFilter<13>;
template class LocalFilter<7>;
template class LocalFilter<Eigen::Dynamic>;

}  // namespace core
}  // namespace dkff_localization
