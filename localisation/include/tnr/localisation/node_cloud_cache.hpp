#pragma once
// The local maps the pruner reads, in bounded memory: a loader (e.g. the map store's node
// reader) behind a small least-recently-used cache shared by the worker threads. Workers test
// neighbouring references, so the clouds they ask for overlap and a cache of a few dozen
// covers them; a big map is never held whole.
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::loc {

// Node index -> its local map, ready for the ICP. Must be callable from several threads.
using CloudSource = std::function<std::shared_ptr<const mapping::FeatureCloud>(std::size_t node)>;

class NodeCloudCache {
 public:
  // `load` is called under no lock and may run for one node in two threads at once (the first
  // answer stored wins); it may throw, the exception reaches the caller of get().
  NodeCloudCache(std::function<mapping::FeatureCloud(std::size_t)> load, std::size_t capacity);

  std::shared_ptr<const mapping::FeatureCloud> get(std::size_t node);
  // A CloudSource reading through this cache (the cache must outlive it).
  CloudSource source();

  std::size_t loads() const;  // loader calls so far
  std::size_t capacity() const noexcept { return capacity_; }

 private:
  std::function<mapping::FeatureCloud(std::size_t)> load_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::list<std::size_t> order_;  // most recent first
  struct Entry {
    std::shared_ptr<const mapping::FeatureCloud> cloud;
    std::list<std::size_t>::iterator position;
  };
  std::unordered_map<std::size_t, Entry> entries_;
  std::size_t loads_ = 0;
};

}  // namespace tnr::loc
