// A bounded LRU of node local maps, shared by the pruner's workers.
#include "tnr/localisation/node_cloud_cache.hpp"

#include <algorithm>

namespace tnr::loc {

NodeCloudCache::NodeCloudCache(std::function<mapping::FeatureCloud(std::size_t)> load, std::size_t capacity)
    : load_(std::move(load)), capacity_(std::max<std::size_t>(capacity, 1)) {}

std::shared_ptr<const mapping::FeatureCloud> NodeCloudCache::get(std::size_t node) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = entries_.find(node); it != entries_.end()) {
      order_.splice(order_.begin(), order_, it->second.position);
      return it->second.cloud;
    }
    ++loads_;
  }
  // Loaded outside the lock so workers read different nodes at once.
  auto cloud = std::make_shared<const mapping::FeatureCloud>(load_(node));
  std::lock_guard lock(mutex_);
  if (auto it = entries_.find(node); it != entries_.end()) return it->second.cloud;  // a twin load won
  order_.push_front(node);
  entries_.emplace(node, Entry{cloud, order_.begin()});
  while (entries_.size() > capacity_) {  // evicted clouds live on while a worker holds them
    entries_.erase(order_.back());
    order_.pop_back();
  }
  return cloud;
}

CloudSource NodeCloudCache::source() {
  return [this](std::size_t node) { return get(node); };
}

std::size_t NodeCloudCache::loads() const {
  std::lock_guard lock(mutex_);
  return loads_;
}

}  // namespace tnr::loc
