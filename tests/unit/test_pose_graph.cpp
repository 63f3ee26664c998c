// Loop closing's network of poses (localisation/loop_closing/pose_graph.hpp) and its loop
// candidates: a square route whose chain drifts in heading, closed by one loop link.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tnr/localisation/odometry_track.hpp"
#include "tnr/localisation/loop_closing/loop_closer.hpp"

namespace lc = tnr::loc::loop_closing;

namespace {

using tnr::loc::planar_pose;

// A 10 m square driven in 0.5 m steps (80 nodes, the last back at the start), the truth.
std::vector<Eigen::Isometry3d> square() {
  std::vector<Eigen::Isometry3d> p;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < 20; ++k) {
      const double yaw = side * M_PI / 2, s = 0.5 * k;
      const Eigen::Vector2d c[] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
      p.push_back(planar_pose(c[side].x() + s * std::cos(yaw), c[side].y() + s * std::sin(yaw), yaw));
    }
  p.push_back(planar_pose(0, 0, 2 * M_PI));
  return p;
}

// The chain: each step measured with a heading bias of 0.2 deg (a drifting ICP odometry).
std::vector<lc::PoseLink> drifting_chain(const std::vector<Eigen::Isometry3d>& truth, std::vector<Eigen::Isometry3d>& dead_reckoned) {
  std::vector<lc::PoseLink> chain;
  dead_reckoned = {truth[0]};
  const Eigen::Isometry3d bias = planar_pose(0, 0, 0.2 * M_PI / 180);
  for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
    lc::PoseLink l;
    l.from = k, l.to = k + 1;
    l.T_from_to = truth[k].inverse() * truth[k + 1] * bias;
    l.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
    chain.push_back(l);
    dead_reckoned.push_back(dead_reckoned.back() * l.T_from_to);
  }
  return chain;
}

double worst_error_m(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  double w = 0;
  for (std::size_t k = 0; k < a.size(); ++k) w = std::max(w, (a[k].translation() - b[k].translation()).norm());
  return w;
}

}  // namespace

TEST(PoseGraph, OneLoopLinkPullsADriftedSquareBackOntoItself) {
  const auto truth = square();
  std::vector<Eigen::Isometry3d> chain_poses;
  auto links = drifting_chain(truth, chain_poses);
  const double before = worst_error_m(chain_poses, truth);
  const double end_gap_before = (chain_poses.back().translation() - chain_poses.front().translation()).norm();
  lc::PoseLink loop;
  loop.from = 0, loop.to = truth.size() - 1;
  loop.T_from_to = truth.front().inverse() * truth.back();  // the start, seen again
  loop.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
  loop.loop = true;
  links.push_back(loop);
  const lc::PoseGraphResult r = lc::optimise_pose_graph(chain_poses, links);
  const double after = worst_error_m(r.poses, truth);
  std::printf("worst node error %.3f m -> %.3f m; end gap %.3f m -> %.4f m; cost %.3g -> %.3g in %d iterations\n", before, after,
              end_gap_before, (r.poses.back().translation() - r.poses.front().translation()).norm(), r.initial_cost,
              r.final_cost, r.iterations);
  EXPECT_GT(end_gap_before, 0.5);
  EXPECT_LT((r.poses.back().translation() - r.poses.front().translation()).norm(), 0.01);
  EXPECT_LT(after, before / 4);  // the heading drift spread round the loop, not only at its end
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_TRUE(r.poses.front().isApprox(chain_poses.front()));  // node 0 fixed
}

TEST(PoseGraph, WithoutALoopTheChainIsAlreadyOptimal) {
  const auto truth = square();
  std::vector<Eigen::Isometry3d> chain_poses;
  const auto links = drifting_chain(truth, chain_poses);
  const lc::PoseGraphResult r = lc::optimise_pose_graph(chain_poses, links);
  EXPECT_LT(worst_error_m(r.poses, chain_poses), 1e-6);
  EXPECT_LT(r.final_cost, 1e-12);
}

TEST(PoseGraph, AHuberLossBoundsAWrongLoopLinksPull) {
  const auto truth = square();
  std::vector<Eigen::Isometry3d> chain_poses;
  auto links = drifting_chain(truth, chain_poses);
  lc::PoseLink good;
  good.from = 0, good.to = truth.size() - 1, good.loop = true;
  good.T_from_to = truth.front().inverse() * truth.back();
  good.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  lc::PoseLink wrong = good;  // node 78 matched to the start 1.5 m off (a look-alike place)
  wrong.to = truth.size() - 3;
  wrong.T_from_to = truth.front().inverse() * truth[wrong.to] * planar_pose(0, 1.5, 0);
  links.push_back(good);
  links.push_back(wrong);
  lc::PoseGraphOptions robust;
  robust.huber_loss = 1.0;
  const double plain = worst_error_m(lc::optimise_pose_graph(chain_poses, links).poses, truth);
  const double huber = worst_error_m(lc::optimise_pose_graph(chain_poses, links, robust).poses, truth);
  std::printf("with a wrong loop link: worst error %.2f m plain, %.2f m with Huber\n", plain, huber);
  EXPECT_LT(huber, plain / 2);
}

TEST(LoopCandidates, OnlyPairsFarAlongTheRouteAndNearByTheEstimateInsideTheGrowingGate) {
  const auto truth = square();
  std::vector<Eigen::Isometry3d> chain_poses;
  const auto links = drifting_chain(truth, chain_poses);
  lc::LoopClosingConfig c;
  c.min_separation_m = 15.0;
  const auto cands = lc::find_loop_candidates(chain_poses, links, c);
  ASSERT_FALSE(cands.empty());
  for (const auto& k : cands) {
    EXPECT_GE(0.5 * static_cast<double>(k.j - k.i), 15.0 - 1e-9);  // 0.5 m a step
    EXPECT_LE(k.distance_m, k.gate_m);
    EXPECT_GE(k.gate_m, c.gate_floor_m + c.gate_drift_per_m * 0.5 * static_cast<double>(k.j - k.i) - 1e-9);
  }
  // The last node (back at the start, 0.7 m off by the drift) pairs with the first ones.
  EXPECT_EQ(cands.back().j, truth.size() - 1);
  EXPECT_LT(cands.back().i, 5u);
  // A tight gate, no drift allowance and a chain sure of itself: the drifted end is no longer a
  // candidate; the same chain with its heading uncertainty (0.6 deg a step) makes it one again.
  c.gate_floor_m = 0.1;
  c.gate_drift_per_m = 0;
  auto sure = links;
  for (auto& l : sure) l.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-10;
  EXPECT_TRUE(lc::find_loop_candidates(chain_poses, sure, c).empty());
  auto unsure = sure;
  for (auto& l : unsure) l.covariance(5, 5) = std::pow(0.6 * M_PI / 180, 2);
  const auto again = lc::find_loop_candidates(chain_poses, unsure, c);
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again.back().j, truth.size() - 1);
}
