#pragma once
// The next node, made ready off the perception thread. A node switch in repeat needs the next
// node's local map read from the store (SQLite, inflate, decode) and its ICP target built
// (normals, kd-tree): milliseconds of work that allocates. The prefetcher does it on its own
// thread while the robot still localises against the current node, so that the switch itself is
// a swap of two prepared targets (no allocation, no file access on the perception thread).
//
// One request at a time (the robot only ever needs the node ahead); a newer request replaces an
// older one. The LocalMapSource is used only from the prefetcher's thread once it runs.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "tnr/localisation/icp.hpp"
#include "tnr/localisation/repeat_localiser.hpp"
#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

enum class PrefetchStatus : std::uint8_t {
  Ready,    // swapped in
  Pending,  // not ready yet (not waiting): ask again on a later scan
  Failed,   // the node could not be loaded or is unusable: see the error
};

class NodePrefetcher {
 public:
  // The seed of a node's target is its id + 1 (as RepeatLocaliser builds the first node's).
  NodePrefetcher(const IcpConfig& icp, LocalMapSource& map);
  ~NodePrefetcher();  // stops and joins the thread
  NodePrefetcher(const NodePrefetcher&) = delete;
  NodePrefetcher& operator=(const NodePrefetcher&) = delete;

  // Starts preparing node `index` (returns at once).
  void request(std::size_t index) noexcept;
  // When node `index` is prepared, swaps its target into `target` (the old one becomes the
  // thread's spare) and returns Ready. Otherwise Pending, or with `wait` blocks until it is
  // (replays: a deterministic switch). Failed with `error` (valid until the next request).
  PrefetchStatus take(std::size_t index, IcpTarget& target, bool wait, std::string_view& error) noexcept;

 private:
  void run();
  static constexpr std::size_t kNone = ~std::size_t{0};

  LocalMapSource& map_;
  IcpTarget spare_;
  mapping::FeatureCloud cloud_;
  std::string error_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::size_t requested_ = kNone;  // what the thread is asked for
  std::size_t prepared_ = kNone;   // what spare_ holds, ready to take
  std::size_t failed_ = kNone;     // what could not be prepared (error_)
  bool quit_ = false;
  std::thread thread_;  // last: starts once every member above exists
};

}  // namespace tnr::loc
