#pragma once
// Seed 001's GP in front of seed 000's LOCALISES (`tnr prune --envelope`, docs/envelope.md).
// A model trained on other maps' LOCALISES pairs, with x = [a_k, s, c_k]: eq. (1) with the
// distance s from k to l along the route in place of the lateral offset d (a pair's l lies on
// the path, ahead of k), predicts the pair's outcome y (1: it localised, 0: not; the labels
// regressed, thresholded at `pass_quality`, one half). Where P(y >= pass_quality) is at least
// `confidence`, or at most 1 - confidence, the pair is decided without ICP; the rest run.
#include <optional>
#include <vector>

#include "tnr/localisation/envelope/gaussian_process.hpp"
#include "tnr/localisation/prune.hpp"

namespace tnr::loc::envelope {

struct ScreenNode {
  std::vector<double> appearance;  // a: the model's descriptor of the node's local map
  double curvature_per_m = 0;      // c: of the taught path at the node
  double route_m = 0;              // along the dense chain from its first node
};

class LocalisesScreen final : public PairScreen {
 public:
  // `gp` must outlive the screen; one ScreenNode per dense node, in order.
  LocalisesScreen(const GaussianProcess& gp, std::vector<ScreenNode> nodes, double pass_quality, double confidence);
  std::optional<PairVerdict> predict(std::size_t k, std::size_t l) const override;

 private:
  const GaussianProcess& gp_;
  std::vector<ScreenNode> nodes_;
  double pass_quality_, confidence_;
};

}  // namespace tnr::loc::envelope
