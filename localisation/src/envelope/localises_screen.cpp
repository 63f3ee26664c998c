#include "tnr/localisation/envelope/localises_screen.hpp"

#include "tnr/localisation/envelope/corridor.hpp"

namespace tnr::loc::envelope {

LocalisesScreen::LocalisesScreen(const GaussianProcess& gp, std::vector<ScreenNode> nodes, double pass_quality,
                                 double confidence)
    : gp_(gp), nodes_(std::move(nodes)), pass_quality_(pass_quality), confidence_(confidence) {}

std::optional<PairVerdict> LocalisesScreen::predict(std::size_t k, std::size_t l) const {
  if (k >= nodes_.size() || l >= nodes_.size()) return std::nullopt;
  const ScreenNode& n = nodes_[k];
  if (n.appearance.size() + 2 != gp_.input_size()) return std::nullopt;
  std::vector<double> x(n.appearance);  // eq. (1): [a, s, c]
  x.push_back(nodes_[l].route_m - n.route_m);
  x.push_back(n.curvature_per_m);
  const Prediction p = gp_.predict(x);  // eq. (5)-(6)
  const double ps = success_probability(p, pass_quality_);
  if (ps > 1.0 - confidence_ && ps < confidence_) return std::nullopt;  // not sure: ICP decides
  PairVerdict v;
  v.localises = ps >= confidence_;
  v.min_inlier_ratio = p.mean;
  v.predicted = true;
  return v;
}

}  // namespace tnr::loc::envelope
