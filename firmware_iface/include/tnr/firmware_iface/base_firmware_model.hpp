#pragma once
// A model of the Husky base firmware, for tests and the simulator: the motor controllers as
// the host sees them over CAN. Each wheel follows its demand through first-order dynamics;
// the controllers stream feedback (50 Hz) and status (20 Hz) for Lynx, or answer reads for
// Puma; a demand older than the controller-side command timeout stops the wheel (the real
// timeout is undocumented upstream: 0.5 s is modelled, and said so). Faults can be injected.
// Time is given by the caller (seconds, any epoch), so tests run on a fake clock.
//
// What the model does, where the sources are silent (each is a modelling choice):
// - Lynx streams, per node and period, feedback indices Current, Voltage, Velocity, Travel and
//   status indices 0..6; velocity and travel in the node's own sense (forward x direction).
//   Status flags are kStatusFlagAdcCalibrated | kStatusFlagFocEnabled, plus
//   kStatusFlagEstop (bit 4, LynxStatus.msg) while the e-stop is engaged.
// - Puma devices boot in voltage mode with the power flag set; SPD_SET drives the wheel only in
//   speed mode (entered by a DLC-0 SpeedEnable), as a TI/Jaguar controller ignores the setpoint
//   of a mode it is not in. Puma speed, setpoint and position are in the device's own sense
//   (forward x puma_directions[wheel]), like Lynx.
// - E-stop: every target is 0 and demands are ignored while engaged. Lynx reports it in the
//   status flags; Puma has no e-stop indication, so the model reports the cut motor power as
//   bus voltage 0 and kFaultBusVoltage (INF).
// - A node with error flags / fault bits disables its bridge: target 0, reported.
// - A silent node sends nothing (Lynx stream, Puma replies) but still obeys demands, the worst
//   case for the host: the controller-side timeout is what stops it.
// - Bus-off: frames are neither received nor sent (the wheels keep their dynamics, so the
//   command timeout stops them); one kErrBusOff error frame is queued on entry and one
//   kErrRestarted frame when cleared, as the host's SocketCAN controller would report.
#include <array>
#include <cstddef>
#include <cstdint>

#include "tnr/firmware_iface/can_frame.hpp"
#include "tnr/firmware_iface/lynx.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace tnr::fw {

enum class BaseProtocol : std::uint8_t { Lynx, Puma };

struct BaseModelConfig {
  BaseProtocol protocol = BaseProtocol::Lynx;
  double wheel_time_constant_s = 0.08;  // first-order response of a wheel to its demand
  double max_wheel_rad_s = 20.0;        // the controller saturates here
  double command_timeout_s = 0.5;       // MODELLED: no demand for this long -> the wheel is stopped
  double feedback_hz = 50.0;            // Lynx feedback stream
  double status_hz = 20.0;              // Lynx status stream
  double bus_voltage_v = 26.5;          // reported as voltage feedback / Puma bus voltage
  double gear_ratio = 79.0;             // Puma: motor revolutions per wheel revolution
  std::uint16_t encoder_lines = 1024;   // Puma
  // Lynx: the four A300 nodes (RL FL FR RR); Puma: devices 2..5 in that order.
  std::array<std::uint8_t, 4> puma_devices = {2, 3, 4, 5};
  // Puma values are in each controller's own sense too: upstream multi_puma_node applies
  // joint_directions as gear_ratio x direction. Wheel forward = value x direction.
  std::array<int, 4> puma_directions = {+1, +1, -1, -1};
};

class BaseFirmwareModel {
 public:
  static constexpr std::size_t kQueueCapacity = 256;  // frames not yet popped (oldest dropped)

  explicit BaseFirmwareModel(const BaseModelConfig& config);

  // A frame from the host (demands, protection state, Puma reads and configuration).
  void receive(const can::Frame& frame, double now_s) noexcept;
  // Advances the model to `now_s`, queueing the frames its controllers send meanwhile.
  void advance(double now_s) noexcept;
  // The next frame from the controllers; false when none is queued.
  bool pop(can::Frame& out) noexcept;

  // Truth, in the wheel's forward sense (rad/s, rad), wheel order RL FL FR RR.
  double wheel_speed(std::size_t wheel) const noexcept;
  double wheel_travel(std::size_t wheel) const noexcept;
  double demand(std::size_t wheel) const noexcept;

  // Fault injection.
  void set_silent(std::size_t wheel, bool silent) noexcept;         // the node stops sending
  void set_error_flags(std::size_t wheel, std::uint32_t flags) noexcept;  // Lynx error flags / Puma fault bits
  void set_estop(bool engaged) noexcept;   // wheels stop; status reports it
  void set_bus_off(bool off) noexcept;     // nothing is sent or received; an error frame is queued
  std::uint64_t frames_dropped() const noexcept { return dropped_; }

 private:
  // The Puma registers the host writes and reads back (raw wire values, so reads are exact).
  struct PumaRegisters {
    std::uint8_t power_flag = 1;  // set at boot; cleared when the host writes 1
    puma::ControlMode mode = puma::ControlMode::Voltage;
    std::uint8_t speed_ref = 0, position_ref = 0;
    std::uint16_t encoder_lines = 0;
    std::int32_t p = 0, i = 0, d = 0, speed_set = 0;
    std::int16_t voltage_set = 0;
  };
  struct Wheel {
    double demand = 0, speed = 0, travel = 0;  // forward sense
    double last_demand_s = -1e300;
    bool silent = false;
    bool timed_out = true;  // no live demand (start-up, or the command timeout passed)
    std::uint32_t error_flags = 0;
    PumaRegisters puma;
  };
  void push(const can::Frame& f) noexcept;
  // Integrates the dynamics over dt with the current targets (exact for a constant target).
  void step(double dt) noexcept;
  // Integrates to `t`, stopping at each command-timeout instant on the way.
  void integrate_to(double t) noexcept;
  double target(const Wheel& w) const noexcept;
  void start(double now_s) noexcept;
  void emit_feedback() noexcept;
  void emit_status() noexcept;
  void receive_lynx(const can::Frame& frame, double now_s) noexcept;
  void receive_puma(const can::Frame& frame, double now_s) noexcept;
  void reply_puma(std::size_t wheel, puma::Id id) noexcept;

  BaseModelConfig config_;
  std::array<Wheel, 4> wheels_{};
  bool estop_ = false, bus_off_ = false;
  bool started_ = false;
  double now_s_ = 0, origin_s_ = 0;
  // Stream instants as origin + k x period, so a 2 s window holds exactly 100 feedback periods.
  std::uint64_t feedback_k_ = 1, status_k_ = 1;
  std::array<can::Frame, kQueueCapacity> queue_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace tnr::fw
