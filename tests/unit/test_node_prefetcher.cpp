// NodePrefetcher: the next node prepared on its own thread, taken by a swap. A map source whose
// loads can be held back shows each state: pending while the load runs, ready once it is done,
// failed with the source's reason, and a take of a node never requested.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "tnr/localisation/node_prefetcher.hpp"

namespace {

using namespace tnr;
using loc::PrefetchStatus;

// Node i: a 2 m x 2 m floor and a wall with 200 + 10 i points, so a target's size names its node.
class GatedMap final : public loc::LocalMapSource {
 public:
  std::size_t node_count() const override { return 5; }
  std::uint32_t node_id(std::size_t i) const override { return static_cast<std::uint32_t>(10 + i); }
  Eigen::Isometry3d node_pose(std::size_t) const override { return Eigen::Isometry3d::Identity(); }
  bool load(std::size_t i, mapping::FeatureCloud& out, std::string& error) override {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      opened_.wait(lock, [&] { return open_; });
    }
    ++loads;
    loader_thread = std::this_thread::get_id();
    if (i == 3) {
      error = "node 13: blob CRC mismatch";
      return false;
    }
    out.clear();
    const int n = 200 + 10 * static_cast<int>(i);
    for (int k = 0; k < n; ++k) {
      const float u = static_cast<float>(k % 20) * 0.1f, v = static_cast<float>(k / 20) * 0.1f;
      out.push(k % 2 ? Eigen::Vector3f(u, v, 0.0f) : Eigen::Vector3f(u, 2.0f, v), mapping::PointClass::Unknown);
    }
    return true;
  }
  void open(bool o) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      open_ = o;
    }
    opened_.notify_all();
  }
  std::atomic<int> loads{0};
  std::thread::id loader_thread;

 private:
  std::mutex mutex_;
  std::condition_variable opened_;
  bool open_ = true;
};

loc::IcpConfig small_icp() {
  loc::IcpConfig c;
  c.max_source_points = 2000;
  c.max_target_points = 2000;
  return c;
}

// A prefetcher over a GatedMap, and the target the perception thread localises against.
struct Prefetching : ::testing::Test {
  GatedMap map;
  loc::NodePrefetcher prefetcher{small_icp(), map};
  loc::IcpTarget current{small_icp()};
  std::string_view error;
};

TEST_F(Prefetching, PendingWhileLoadingThenReadyBySwapOnItsOwnThread) {
  map.open(false);  // hold the load
  prefetcher.request(1);
  EXPECT_EQ(prefetcher.take(1, current, false, error), PrefetchStatus::Pending);
  EXPECT_FALSE(current.ready());
  map.open(true);
  EXPECT_EQ(prefetcher.take(1, current, true, error), PrefetchStatus::Ready);
  EXPECT_TRUE(current.ready());
  EXPECT_EQ(current.size(), 210u);
  EXPECT_NE(map.loader_thread, std::this_thread::get_id());
  EXPECT_EQ(map.loads.load(), 1);
  // Taken once: the same node is not ready a second time without a new request.
  EXPECT_EQ(prefetcher.take(1, current, false, error), PrefetchStatus::Pending);
  prefetcher.request(2);
  EXPECT_EQ(prefetcher.take(2, current, true, error), PrefetchStatus::Ready);
  EXPECT_EQ(current.size(), 220u);
}

TEST_F(Prefetching, AFailedLoadCarriesTheSourcesReason) {
  prefetcher.request(3);
  EXPECT_EQ(prefetcher.take(3, current, true, error), PrefetchStatus::Failed);
  EXPECT_EQ(error, "node 13: blob CRC mismatch");
  EXPECT_FALSE(current.ready());  // nothing was swapped in
}

TEST_F(Prefetching, ANewerRequestReplacesTheOlderAndAnUnrequestedTakeAsksForIt) {
  prefetcher.request(1);
  EXPECT_EQ(prefetcher.take(1, current, true, error), PrefetchStatus::Ready);
  // Node 4 was never requested (the robot skipped ahead): take asks for it and waits.
  EXPECT_EQ(prefetcher.take(4, current, true, error), PrefetchStatus::Ready);
  EXPECT_EQ(current.size(), 240u);
  // A request for 2 superseded by one for 0 while 2 may be loading: 0 is what comes out.
  map.open(false);
  prefetcher.request(2);
  prefetcher.request(0);
  map.open(true);
  EXPECT_EQ(prefetcher.take(0, current, true, error), PrefetchStatus::Ready);
  EXPECT_EQ(current.size(), 200u);
  // One slot: 2 is not left prepared beside it.
  EXPECT_EQ(prefetcher.take(2, current, false, error), PrefetchStatus::Pending);
}

}  // namespace
