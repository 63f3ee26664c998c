#pragma once
// An ICP target built off the perception thread. Building a node's target (normals or GICP
// covariances, kd-tree) takes milliseconds and allocates (nanoflann's tree). Teach makes a
// node every 0.2 m, so building it in the scan's own cycle would allocate on every other scan.
// Here submit() copies the node's local map into storage sized at construction and returns;
// the builder's thread builds the target while the perception thread waits for the next scan
// (about 90 ms at 10 Hz), and take() swaps the finished target in: no allocation on the
// caller's thread, and the same target, bit for bit, as a build in place.
//
// One build at a time: a submit() before the last one was taken supersedes it.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

#include "tnr/localisation/icp.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

class TargetBuilder {
 public:
  // `max_points`: the largest cloud submit() takes (more are truncated, as IcpTarget would).
  TargetBuilder(const IcpConfig& icp, std::size_t max_points);
  ~TargetBuilder();  // stops and joins the thread
  TargetBuilder(const TargetBuilder&) = delete;
  TargetBuilder& operator=(const TargetBuilder&) = delete;

  // Copies `cloud` and starts building its target with `seed` (returns at once).
  void submit(const mapping::FeatureCloud& cloud, std::uint64_t seed) noexcept;
  // True while a submitted target has not been taken.
  bool pending() const noexcept;
  // Waits for the last submitted build, swaps it into `target` (the old one becomes the
  // builder's spare) and returns IcpTarget::build's status; `waited` says whether the build
  // was still running. Without a pending build: TooFewPoints, target untouched.
  IcpStatus take(IcpTarget& target, bool& waited) noexcept;

 private:
  void run();

  IcpTarget spare_;
  mapping::FeatureCloud staged_;    // what submit() copied, guarded by mutex_
  mapping::FeatureCloud building_;  // the thread's copy while it builds
  std::uint64_t staged_seed_ = 0;
  IcpStatus status_ = IcpStatus::TooFewPoints;
  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::uint64_t submitted_ = 0, built_ = 0, taken_ = 0;  // tickets
  bool quit_ = false;
  std::thread thread_;  // last: starts once every member above exists
};

}  // namespace tnr::loc
