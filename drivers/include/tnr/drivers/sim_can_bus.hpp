#pragma once
// sim:// — the base firmware model in-process behind the CanBus interface, on the host's
// clock: `tnr base drive --base sim://` exercises the whole driver loop with no robot (the
// model speaks the protocol of the base config: `--protocol puma` for the A200's). Frames
// written reach the model at once;
// read() returns what the model's controllers send as time passes.
#include <chrono>
#include <string>

#include "tnr/drivers/can_bus.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"

namespace tnr::drivers {

class SimCanBus final : public CanBus {
 public:
  explicit SimCanBus(const fw::BaseModelConfig& config, std::string uri = "sim://");

  CanReadStatus read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept override;
  bool write(const fw::can::Frame& frame) noexcept override;
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::string_view message() const noexcept override { return {}; }
  std::string_view uri() const noexcept override { return uri_; }

  // For fault injection and truth.
  fw::BaseFirmwareModel& model() noexcept { return model_; }

 private:
  double now_s() const noexcept;  // UTC seconds, advancing with the steady clock

  fw::BaseFirmwareModel model_;
  std::string uri_;
  CanBusCounters counters_;
  std::chrono::steady_clock::time_point start_steady_;
  double start_utc_s_ = 0;
};

}  // namespace tnr::drivers
