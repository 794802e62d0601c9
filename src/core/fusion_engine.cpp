#include "dkff_localization/core/fusion_engine.h"

#include <Eigen/Eigenvalues>

#include "dkff_localization/core/master_filter.h"

namespace dkff_localization {
namespace core {

namespace {

template <int N>
class Engine : public FusionEngine {
 public:
  explicit Engine(std::shared_ptr<const MotionModel> model)
      : model_(std::move(model)), n_(model_->size()), master_(n_) {
    prior_.m.setZero(n_), prior_.M.setZero(n_, n_);
  }

  int addLocalFilter(const LocalFilterConfig& config) override {
    filters_.emplace_back(config, n_);
    contributions_.emplace_back();
    return static_cast<int>(filters_.size()) - 1;
  }
  int numLocalFilters() const override { return static_cast<int>(filters_.size()); }
  const LocalFilterStats& stats(int id) const override { return filters_[id].stats(); }

  bool setState(double t_s, const Vector& x, const Matrix& P) override { return master_.set(t_s, x, P); }
  void getState(double& t_s, Vector& x, Matrix& P) const override {
    t_s = master_.time();
    x = master_.m();
    P = master_.M();
  }

  bool processEpoch(double t_s, const std::vector<std::vector<const Measurement*>>& per_filter) override {
    master_.predictTo(t_s, *model_);
    if (!master_.feedback(prior_)) return false;
    // A filter excluded for too long while nothing else supports the master where it measures: inflate the
    // master along its measurements and re-admit it (LocalFilterConfig::max_exclusion_time_s).
    for (std::size_t i = 0; i < filters_.size() && i < per_filter.size(); ++i) {
      if (per_filter[i].empty() || !filters_[i].wantsForcedReadmission(t_s)) continue;
      if (!filters_[i].probe(prior_, *model_, per_filter[i], probe_Y_, probe_dx_)) continue;
      if (supported(i, t_s)) continue;
      if (!master_.inflate(probe_dx_ * probe_dx_.transpose()) || !master_.feedback(prior_)) return false;
      filters_[i].forceReadmission(t_s);
    }
    int n = 0;
    for (std::size_t i = 0; i < filters_.size() && i < per_filter.size(); ++i) {
      if (per_filter[i].empty()) continue;  // filters without data contribute nothing
      if (filters_[i].update(prior_, *model_, per_filter[i], contributions_[n])) ++n;
    }
    return master_.fuse(prior_, contributions_.data(), n, *model_);
  }

  void snapshot(std::vector<LocalFilterSnapshot>& out) const override {
    out.resize(filters_.size());
    for (std::size_t i = 0; i < filters_.size(); ++i) filters_[i].snapshot(out[i]);
  }
  void restore(const std::vector<LocalFilterSnapshot>& in, double t_s) override {
    for (std::size_t i = 0; i < filters_.size() && i < in.size(); ++i) filters_[i].restore(in[i], t_s);
  }
  void resetMonitors() override {
    for (auto& f : filters_) f.resetMonitor();
  }

 private:
  using MatrixN = Eigen::Matrix<double, N, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;

  // Orthogonal projector onto the range of a PSD information matrix (the state directions it observes).
  MatrixN rangeProjector(const MatrixN& Y) const {
    const Eigen::SelfAdjointEigenSolver<MatrixN> es(Y);
    const double largest = es.eigenvalues().cwiseAbs().maxCoeff();
    MatrixN P = MatrixN::Zero(n_, n_);
    for (int k = 0; k < n_; ++k) {
      if (es.eigenvalues()(k) > 1e-9 * largest)
        P += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose();
    }
    return P;
  }

  // Another included filter observed (at least half of) the state directions filter i observes and
  // contributed consistently within its max_exclusion_time_s: the master is supported there, filter i stays
  // excluded.
  bool supported(std::size_t i, double t_s) const {
    const MatrixN Pi = rangeProjector(probe_Y_);
    const double rank_i = Pi.trace();
    for (std::size_t j = 0; j < filters_.size(); ++j) {
      if (j == i || filters_[j].stats().excluded || !filters_[j].hasSupport()) continue;
      if (filters_[j].supportTime() < t_s - filters_[i].config().max_exclusion_time_s) continue;
      const double overlap = (Pi * rangeProjector(filters_[j].supportInformation())).trace();
      if (overlap >= 0.5 * rank_i) return true;
    }
    return false;
  }

  std::shared_ptr<const MotionModel> model_;
  int n_;
  MasterFilter<N> master_;
  std::vector<LocalFilter<N>> filters_;
  std::vector<LocalContribution<N>> contributions_;
  FeedbackPrior<N> prior_;
  MatrixN probe_Y_;
  VectorN probe_dx_;
};

}  // namespace

std::unique_ptr<FusionEngine> FusionEngine::create(std::shared_ptr<const MotionModel> model) {
  switch (model->size()) {
    case 13:
      return std::make_unique<Engine<13>>(std::move(model));
    case 7:
      return std::make_unique<Engine<7>>(std::move(model));
    default:
      return std::make_unique<Engine<Eigen::Dynamic>>(std::move(model));
  }
}

}  // namespace core
}  // namespace dkff_localization
