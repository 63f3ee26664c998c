#include "tnr/drivers/sim_can_bus.hpp"

#include <thread>

namespace tnr::drivers {

SimCanBus::SimCanBus(const fw::BaseModelConfig& config, std::string uri)
    : model_(config), uri_(std::move(uri)), start_steady_(std::chrono::steady_clock::now()) {
  start_utc_s_ = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double SimCanBus::now_s() const noexcept {
  return start_utc_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_steady_).count();
}

CanReadStatus SimCanBus::read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const double t = now_s();
    model_.advance(t);
    if (model_.pop(out.frame)) {
      out.stamp_s = t;
      ++counters_.frames_in;
      if (out.frame.error()) ++counters_.error_frames;
      return CanReadStatus::Frame;
    }
    if (std::chrono::steady_clock::now() >= deadline) return CanReadStatus::Timeout;
    // The model's controllers send at 20-50 Hz: 1 ms polling keeps stamps within 1 ms.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

bool SimCanBus::write(const fw::can::Frame& frame) noexcept {
  const double t = now_s();
  model_.advance(t);
  model_.receive(frame, t);
  ++counters_.frames_out;
  return true;
}

}  // namespace tnr::drivers
