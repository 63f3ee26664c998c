#include "tnr/odometry_feed.hpp"

#include <chrono>

#include "tnr/odom_replay.hpp"

namespace tnr::tools {

OdometryFeed::OdometryFeed(std::unique_ptr<drivers::CanBus> bus, const BaseSettings& settings, std::size_t capacity,
                           bool capture, double horizon_s)
    : bus_(std::move(bus)), settings_(settings), capture_(capture), horizon_s_(horizon_s) {
  pending_.reserve(capacity);
}

OdometryFeed::~OdometryFeed() { stop(); }

void OdometryFeed::start() { thread_ = std::thread([this] { run(); }); }

void OdometryFeed::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  stop_flag_ = true;
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void OdometryFeed::run() {
  OdomReplay replay(settings_);
  replay.stop = &stop_flag_;
  if (!capture_) {
    replay.read_timeout = std::chrono::milliseconds(50);
    replay.check_clock = false;
  }
  replay.on_odometry = [this](double t, const drivers::Pose2& p) {
    std::unique_lock lock(mutex_);
    // A capture is read far faster than real time: wait for the lidar to catch up, so the
    // hand-over buffer holds at most `horizon_s` of odometry.
    if (capture_)
      changed_.wait(lock, [&] { return stop_ || t - consumer_time_ <= horizon_s_ || pending_.size() < 64; });
    if (pending_.size() == pending_.capacity() && !pending_.empty()) pending_.erase(pending_.begin());  // live overrun
    pending_.push_back({t, p.x, p.y, p.yaw});
    ++samples_;
    lock.unlock();
    changed_.notify_all();
  };
  // OdomReplay reads to the end of the source, or until stop() raises the flag.
  const bool ok = replay.run(*bus_);
  std::lock_guard lock(mutex_);
  if (!ok) error_ = replay.error;
  faults_ = replay.faults_seen;
  ended_ = true;
  changed_.notify_all();
}

bool OdometryFeed::cover(double t, loc::OdometryTrack& track, double timeout_s) {
  std::unique_lock lock(mutex_);
  consumer_time_ = t;
  changed_.notify_all();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    for (const loc::OdometrySample& s : pending_) track.push(s);
    pending_.clear();
    changed_.notify_all();
    if (!track.empty() && track.latest().t >= t) return true;
    if (ended_ || stop_) return false;
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) {
      for (const loc::OdometrySample& s : pending_) track.push(s);
      pending_.clear();
      return !track.empty() && track.latest().t >= t;
    }
  }
}

bool OdometryFeed::ended() const {
  std::lock_guard lock(mutex_);
  return ended_;
}
std::string OdometryFeed::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}
std::uint32_t OdometryFeed::faults_seen() const {
  std::lock_guard lock(mutex_);
  return faults_;
}
std::uint64_t OdometryFeed::samples() const {
  std::lock_guard lock(mutex_);
  return samples_;
}

}  // namespace tnr::tools
