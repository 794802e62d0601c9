#include "dkff_localization/core/fusion_engine.h"

#include "dkff_localization/core/master_filter.h"

namespace dkff_localization {
namespace core {

namespace {

template <int N>
class Engine : public FusionEngine {
 public:
  explicit Engine(std::shared_ptr<const MotionModel> model)
      : model_(std::move(model)), n_(model_->size()), master_(n_) {
    prior_.m.setZero(n_), prior_.M.setZero(n_, n_), prior_.M_inv.setZero(n_, n_);
  }

  int addLocalFilter(const LocalFilterConfig& config) override {
    filters_.emplace_back(config, n_);
    LocalContribution<N> c;
    c.Y.setZero(n_, n_), c.y.setZero(n_);
    contributions_.push_back(c);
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
    int n = 0;
    for (std::size_t i = 0; i < filters_.size() && i < per_filter.size(); ++i) {
      if (per_filter[i].empty()) continue;  // filters without data contribute nothing
      if (filters_[i].update(prior_, *model_, per_filter[i], contributions_[n])) ++n;
    }
    return master_.fuse(prior_, contributions_.data(), n, *model_);
  }

  void snapshot(std::vector<LocalFilterSnapshot>& out) const override {
    out.resize(filters_.size());
    for (std::size_t i = 0; i < filters_.size(); ++i) out[i] = filters_[i].snapshot();
  }
  void restore(const std::vector<LocalFilterSnapshot>& in, double t_s) override {
    for (std::size_t i = 0; i < filters_.size() && i < in.size(); ++i) filters_[i].restore(in[i], t_s);
  }
  void resetMonitors() override {
    for (auto& f : filters_) f.resetMonitor();
  }

 private:
  std::shared_ptr<const MotionModel> model_;
  int n_;
  MasterFilter<N> master_;
  std::vector<LocalFilter<N>> filters_;
  std::vector<LocalContribution<N>> contributions_;
  FeedbackPrior<N> prior_;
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
