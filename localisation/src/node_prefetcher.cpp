#include "tnr/localisation/node_prefetcher.hpp"

#include "tnr/localisation/background_thread.hpp"

namespace tnr::loc {

NodePrefetcher::NodePrefetcher(const IcpConfig& icp, LocalMapSource& map)
    : map_(map), spare_(icp), cloud_(icp.max_target_points), thread_([this] { run(); }) {}

NodePrefetcher::~NodePrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void NodePrefetcher::request(std::size_t index) noexcept {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (requested_ == index || prepared_ == index) return;
    requested_ = index;
  }
  wake_.notify_one();
}

PrefetchStatus NodePrefetcher::take(std::size_t index, IcpTarget& target, bool wait, std::string_view& error) noexcept {
  std::unique_lock<std::mutex> lock(mutex_);
  if (prepared_ != index && failed_ != index && requested_ != index) {
    // Not asked for (a jump of more than one node): ask now.
    requested_ = index;
    wake_.notify_one();
  }
  if (wait) done_.wait(lock, [&] { return prepared_ == index || failed_ == index; });
  if (failed_ == index) {
    error = error_;
    return PrefetchStatus::Failed;
  }
  if (prepared_ != index) return PrefetchStatus::Pending;
  std::swap(target, spare_);  // two unique_ptr swaps: no allocation
  prepared_ = kNone;
  return PrefetchStatus::Ready;
}

void NodePrefetcher::run() {
  run_as_background_thread();  // a node's target is built behind the perception thread, never ahead
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return quit_ || (requested_ != kNone && requested_ != prepared_ && requested_ != failed_); });
    if (quit_) return;
    const std::size_t index = requested_;
    prepared_ = kNone;  // spare_ is about to be rebuilt: whatever it held is no longer takeable
    lock.unlock();
    // The work, outside the lock: the perception thread may take() or request() meanwhile.
    std::string error;
    bool ok = map_.load(index, cloud_, error);
    if (ok) {
      const IcpStatus st = spare_.build(cloud_, map_.node_id(index) + 1);
      if (st != IcpStatus::Ready && st != IcpStatus::Truncated) {
        ok = false;
        error = "node local map unusable for ICP";
      }
    }
    lock.lock();
    if (ok) {
      prepared_ = index;
    } else {
      failed_ = index;
      error_ = std::move(error);
    }
    if (requested_ == index) requested_ = kNone;
    done_.notify_all();
  }
}

}  // namespace tnr::loc
