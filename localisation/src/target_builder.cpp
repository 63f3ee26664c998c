#include "tnr/localisation/target_builder.hpp"

namespace tnr::loc {

namespace {
void copy_cloud(const mapping::FeatureCloud& from, mapping::FeatureCloud& to) noexcept {
  to.clear();
  const auto pts = from.points();
  const auto cls = from.classes();
  const auto var = from.variances();
  for (std::size_t i = 0; i < from.size(); ++i)
    if (!to.push(pts[i], cls[i], var[i])) break;  // at capacity: truncated, as IcpTarget would
}
}  // namespace

TargetBuilder::TargetBuilder(const IcpConfig& icp, std::size_t max_points)
    : spare_(icp), staged_(max_points), building_(max_points), thread_([this] { run(); }) {}

TargetBuilder::~TargetBuilder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void TargetBuilder::submit(const mapping::FeatureCloud& cloud, std::uint64_t seed) noexcept {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy_cloud(cloud, staged_);
    staged_seed_ = seed;
    ++submitted_;
  }
  wake_.notify_one();
}

bool TargetBuilder::pending() const noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return taken_ != submitted_;
}

IcpStatus TargetBuilder::take(IcpTarget& target, bool& waited) noexcept {
  std::unique_lock<std::mutex> lock(mutex_);
  waited = false;
  if (taken_ == submitted_) return IcpStatus::TooFewPoints;
  waited = built_ != submitted_;
  done_.wait(lock, [&] { return built_ == submitted_; });
  std::swap(target, spare_);  // two unique_ptr swaps: no allocation
  taken_ = submitted_;
  return status_;
}

void TargetBuilder::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return quit_ || built_ != submitted_; });
    if (quit_) return;
    const std::uint64_t ticket = submitted_;
    const std::uint64_t seed = staged_seed_;
    copy_cloud(staged_, building_);
    lock.unlock();
    // The work, outside the lock: the caller may submit a newer cloud meanwhile.
    const IcpStatus status = spare_.build(building_, seed);
    lock.lock();
    if (ticket != submitted_) continue;  // superseded while building: build the newer one
    status_ = status;
    built_ = ticket;
    done_.notify_all();
  }
}

}  // namespace tnr::loc
