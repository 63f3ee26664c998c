#include "tnr/firmware_iface/base_firmware_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "tnr/firmware_iface/byte_order.hpp"
#include "tnr/firmware_iface/can_error.hpp"

namespace tnr::fw {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// A gap longer than this between calls is integrated in one piece and the streams restart
// after it: the queue could not hold that many frames anyway, and stream timing stays exact
// for any caller that advances at least once a second.
constexpr double kMaxCatchUpS = 1.0;

// Values with no physical model behind them, for displays and plausibility checks only.
constexpr std::uint32_t kLynxFirmwareVersion = 0x01000100;  // 1.0.1 release (byte 0: 0 = release)
constexpr float kMotorTemperatureC = 35.0f, kMcuTemperatureC = 40.0f, kPcbTemperatureC = 38.0f;
constexpr double kIdleCurrentA = 0.3, kCurrentPerRadS = 0.05;
constexpr std::uint32_t kLynxNormalStatus = lynx::kStatusFlagAdcCalibrated | lynx::kStatusFlagFocEnabled;

double period_of(double hz) noexcept { return (std::isfinite(hz) && hz > 0) ? 1.0 / hz : kInf; }

BaseModelConfig sanitised(BaseModelConfig c) noexcept {
  // The constructor cannot fail: values that would break the arithmetic fall back to defaults.
  const BaseModelConfig d{};
  if (!(c.wheel_time_constant_s >= 0) || !std::isfinite(c.wheel_time_constant_s)) c.wheel_time_constant_s = d.wheel_time_constant_s;
  if (!(c.max_wheel_rad_s > 0) || !std::isfinite(c.max_wheel_rad_s)) c.max_wheel_rad_s = d.max_wheel_rad_s;
  if (!(c.command_timeout_s > 0)) c.command_timeout_s = d.command_timeout_s;
  if (!(c.gear_ratio > 0) || !std::isfinite(c.gear_ratio)) c.gear_ratio = d.gear_ratio;
  for (int& dir : c.puma_directions) dir = dir < 0 ? -1 : +1;
  return c;
}

double current_of(double speed) noexcept { return kIdleCurrentA + kCurrentPerRadS * std::fabs(speed); }

can::Frame raw16(puma::Id id, std::uint8_t device, std::uint16_t raw) noexcept {
  std::array<std::uint8_t, 2> b{};
  store_le16(b.data(), raw);
  return can::make_extended(puma::make_id(id, device), b);
}

can::Frame raw32(puma::Id id, std::uint8_t device, std::uint32_t raw) noexcept {
  std::array<std::uint8_t, 4> b{};
  store_le32(b.data(), raw);
  return can::make_extended(puma::make_id(id, device), b);
}

}  // namespace

BaseFirmwareModel::BaseFirmwareModel(const BaseModelConfig& config) : config_(sanitised(config)) {
  for (auto& w : wheels_) w.puma.encoder_lines = config_.encoder_lines;  // the value in flash at boot
}

void BaseFirmwareModel::start(double now_s) noexcept {
  started_ = true;
  now_s_ = origin_s_ = now_s;
  feedback_k_ = status_k_ = 1;
}

double BaseFirmwareModel::target(const Wheel& w) const noexcept {
  if (estop_ || w.error_flags != 0) return 0.0;
  if (config_.protocol == BaseProtocol::Puma && w.puma.mode != puma::ControlMode::Speed) return 0.0;
  return std::clamp(w.demand, -config_.max_wheel_rad_s, config_.max_wheel_rad_s);
}

void BaseFirmwareModel::step(double dt) noexcept {
  if (!(dt > 0)) return;
  const double tau = config_.wheel_time_constant_s;
  for (auto& w : wheels_) {
    const double u = target(w);
    if (tau == 0) {
      w.travel += u * dt;
      w.speed = u;
      continue;
    }
    // Exact solution of tau s' = u - s over dt: s = u + (s0 - u) e^(-dt/tau), and its integral.
    const double decayed = -std::expm1(-dt / tau);  // 1 - e^(-dt/tau), precise for small dt
    const double excess = w.speed - u;
    w.travel += u * dt + excess * tau * decayed;
    w.speed = u + excess * (1.0 - decayed);
  }
}

void BaseFirmwareModel::integrate_to(double t) noexcept {
  // The command timeout changes a target mid-interval: stop at each such instant so the
  // integration stays exact (at most one stop per wheel).
  for (;;) {
    double next = kInf;
    for (const auto& w : wheels_) {
      if (!w.timed_out) next = std::min(next, w.last_demand_s + config_.command_timeout_s);
    }
    if (next > t) break;
    step(next - now_s_);
    now_s_ = std::max(now_s_, next);
    for (auto& w : wheels_) {
      if (!w.timed_out && w.last_demand_s + config_.command_timeout_s <= now_s_) {
        w.timed_out = true;
        w.demand = 0.0;
      }
    }
  }
  step(t - now_s_);
  now_s_ = std::max(now_s_, t);
}

void BaseFirmwareModel::advance(double now_s) noexcept {
  if (!std::isfinite(now_s)) return;
  if (!started_) {
    start(now_s);
    return;
  }
  if (now_s <= now_s_) return;

  const bool streams = config_.protocol == BaseProtocol::Lynx;
  const double feedback_period = streams ? period_of(config_.feedback_hz) : kInf;
  const double status_period = streams ? period_of(config_.status_hz) : kInf;

  if (now_s - now_s_ > kMaxCatchUpS) {
    integrate_to(now_s - kMaxCatchUpS);
    origin_s_ = now_s_;
    feedback_k_ = status_k_ = 1;
  }
  for (;;) {
    const double t_feedback = origin_s_ + static_cast<double>(feedback_k_) * feedback_period;
    const double t_status = origin_s_ + static_cast<double>(status_k_) * status_period;
    const double t = std::min(t_feedback, t_status);
    if (t > now_s) break;
    integrate_to(t);
    if (t_feedback <= t) {
      emit_feedback();
      ++feedback_k_;
    }
    if (t_status <= t) {
      emit_status();
      ++status_k_;
    }
  }
  integrate_to(now_s);
}

void BaseFirmwareModel::emit_feedback() noexcept {
  if (bus_off_) return;
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const Wheel& w = wheels_[i];
    if (w.silent) continue;
    const auto [node, direction] = lynx::kA300Nodes[i];
    const double dir = direction;
    push(lynx::encode_feedback(node, lynx::FeedbackIndex::Current, static_cast<float>(current_of(w.speed))));
    push(lynx::encode_feedback(node, lynx::FeedbackIndex::Voltage, static_cast<float>(config_.bus_voltage_v)));
    push(lynx::encode_feedback(node, lynx::FeedbackIndex::Velocity, static_cast<float>(w.speed * dir)));
    push(lynx::encode_feedback(node, lynx::FeedbackIndex::Travel, static_cast<float>(w.travel * dir)));
  }
}

void BaseFirmwareModel::emit_status() noexcept {
  if (bus_off_) return;
  const std::uint32_t flags = kLynxNormalStatus | (estop_ ? lynx::kStatusFlagEstop : 0u);
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    const Wheel& w = wheels_[i];
    if (w.silent) continue;
    const std::uint8_t node = lynx::kA300Nodes[i].id;
    push(lynx::encode_status_integer(node, lynx::StatusIndex::Version, kLynxFirmwareVersion));
    push(lynx::encode_status_float(node, lynx::StatusIndex::MotorTemperature, kMotorTemperatureC));
    push(lynx::encode_status_float(node, lynx::StatusIndex::McuTemperature, kMcuTemperatureC));
    push(lynx::encode_status_float(node, lynx::StatusIndex::PcbTemperature, kPcbTemperatureC));
    push(lynx::encode_status_integer(node, lynx::StatusIndex::StatusFlags, flags));
    push(lynx::encode_status_integer(node, lynx::StatusIndex::WarningFlags, 0));
    push(lynx::encode_status_integer(node, lynx::StatusIndex::ErrorFlags, w.error_flags));
  }
}

void BaseFirmwareModel::receive(const can::Frame& frame, double now_s) noexcept {
  if (!std::isfinite(now_s)) return;
  if (!started_) {
    start(now_s);
  } else {
    advance(now_s);  // the frame takes effect at now_s, after what the controllers sent before
  }
  if (bus_off_) return;
  if (config_.protocol == BaseProtocol::Lynx) {
    receive_lynx(frame, now_s_);
  } else {
    receive_puma(frame, now_s_);
  }
}

void BaseFirmwareModel::receive_lynx(const can::Frame& frame, double now_s) noexcept {
  lynx::Decoded d;
  if (lynx::decode(frame, d) != lynx::DecodeStatus::Ok) return;
  // System protection states are accepted and have no modelled effect; nodes answer nothing.
  if (d.message != lynx::Message::VelocityDemand) return;
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    if (lynx::kA300Nodes[i].id != d.node) continue;
    // A non-finite demand is not a demand: it neither moves the wheel nor feeds the timeout.
    if (!std::isfinite(d.value) || estop_) return;
    Wheel& w = wheels_[i];
    w.demand = static_cast<double>(d.value) * lynx::kA300Nodes[i].direction;
    w.last_demand_s = now_s;
    w.timed_out = false;
    return;
  }
}

void BaseFirmwareModel::receive_puma(const can::Frame& frame, double now_s) noexcept {
  puma::Decoded d;
  const puma::DecodeStatus status = puma::decode(frame, d);
  if (status != puma::DecodeStatus::Ok && status != puma::DecodeStatus::ReadRequest) return;
  std::size_t wheel = wheels_.size();
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    if (d.device != 0 && config_.puma_devices[i] == d.device) wheel = i;
  }
  if (wheel == wheels_.size()) return;  // another device, or a broadcast (system API not modelled)
  Wheel& w = wheels_[wheel];
  PumaRegisters& r = w.puma;

  if (status == puma::DecodeStatus::ReadRequest) {
    // The enables carry no data: the DLC-0 frame is the command itself.
    if (d.id == puma::Id::SpeedEnable) {
      r.mode = puma::ControlMode::Speed;
    } else if (d.id == puma::Id::VoltageEnable) {
      r.mode = puma::ControlMode::Voltage;
    } else if (!w.silent) {
      reply_puma(wheel, d.id);
    }
    return;
  }

  const std::uint8_t* p = frame.data.data();
  switch (d.id) {
    case puma::Id::SpeedSet:
      r.speed_set = static_cast<std::int32_t>(load_le32(p));
      if (estop_) return;
      w.demand = puma::motor_rpm_to_wheel_rad_s(d.value, config_.gear_ratio) * config_.puma_directions[wheel];
      w.last_demand_s = now_s;
      w.timed_out = false;
      return;
    case puma::Id::VoltageSet: r.voltage_set = static_cast<std::int16_t>(load_le16(p)); return;
    case puma::Id::SpeedP: r.p = static_cast<std::int32_t>(load_le32(p)); return;
    case puma::Id::SpeedI: r.i = static_cast<std::int32_t>(load_le32(p)); return;
    case puma::Id::SpeedD: r.d = static_cast<std::int32_t>(load_le32(p)); return;
    case puma::Id::SpeedRef: r.speed_ref = p[0]; return;
    case puma::Id::PositionRef: r.position_ref = p[0]; return;
    case puma::Id::ConfigEncoderLines: r.encoder_lines = static_cast<std::uint16_t>(d.integer); return;
    case puma::Id::StatusPower:
      // docs/protocols.md 2.2: "host writes 1 and expects 0" -- modelled literally: writing 1 clears
      // the flag (write-one-to-clear, like a hardware status register); any other value leaves
      // it. Odd for a "set" message, but it is what driver.cpp does and checks.
      if (d.integer == 1) r.power_flag = 0;
      return;
    default: return;  // status registers are read-only; the enables never get here
  }
}

void BaseFirmwareModel::reply_puma(std::size_t wheel, puma::Id id) noexcept {
  const Wheel& w = wheels_[wheel];
  const PumaRegisters& r = w.puma;
  const std::uint8_t dev = config_.puma_devices[wheel];
  const double gear = config_.gear_ratio;
  const double dir = config_.puma_directions[wheel];
  const double duty = std::clamp(dir * w.speed / config_.max_wheel_rad_s, -1.0, 1.0);
  const double bus_v = estop_ ? 0.0 : config_.bus_voltage_v;
  using puma::Id;
  switch (id) {
    case Id::StatusSpeed: push(puma::encode_16_16(id, dev, puma::wheel_rad_s_to_motor_rpm(w.speed * dir, gear))); return;
    case Id::StatusPosition: push(puma::encode_16_16(id, dev, w.travel * dir * gear / kTwoPi)); return;
    case Id::StatusBusVoltage: push(puma::encode_8_8(id, dev, bus_v)); return;
    case Id::StatusCurrent: push(puma::encode_8_8(id, dev, current_of(w.speed))); return;
    case Id::StatusTemperature: push(puma::encode_8_8(id, dev, kMotorTemperatureC)); return;
    case Id::StatusOutVoltage: push(puma::encode_8_8(id, dev, duty * bus_v)); return;
    case Id::StatusAnalog: push(puma::encode_8_8(id, dev, 0.0)); return;
    // docs/protocols.md 2.2: VOLTOUT reads back as duty = raw / 32768.
    case Id::StatusVoltageOut:
      push(raw16(id, dev, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(duty * 32767.0)))));
      return;
    case Id::StatusFault: {
      const auto bits = static_cast<std::uint8_t>((w.error_flags & 0xFFu) | (estop_ ? puma::kFaultBusVoltage : 0u));
      push(puma::encode_u8(id, dev, bits));
      return;
    }
    case Id::StatusPower: push(puma::encode_u8(id, dev, r.power_flag)); return;
    case Id::StatusControlMode: push(puma::encode_u8(id, dev, static_cast<std::uint8_t>(r.mode))); return;
    case Id::SpeedRef: push(puma::encode_u8(id, dev, r.speed_ref)); return;
    case Id::PositionRef: push(puma::encode_u8(id, dev, r.position_ref)); return;
    case Id::ConfigEncoderLines: push(puma::encode_u16(id, dev, r.encoder_lines)); return;
    case Id::SpeedSet: push(raw32(id, dev, static_cast<std::uint32_t>(r.speed_set))); return;
    case Id::SpeedP: push(raw32(id, dev, static_cast<std::uint32_t>(r.p))); return;
    case Id::SpeedI: push(raw32(id, dev, static_cast<std::uint32_t>(r.i))); return;
    case Id::SpeedD: push(raw32(id, dev, static_cast<std::uint32_t>(r.d))); return;
    case Id::VoltageSet: push(raw16(id, dev, static_cast<std::uint16_t>(r.voltage_set))); return;
    case Id::VoltageEnable:
    case Id::SpeedEnable: return;
  }
}

bool BaseFirmwareModel::pop(can::Frame& out) noexcept {
  if (count_ == 0) return false;
  out = queue_[head_];
  head_ = (head_ + 1) % kQueueCapacity;
  --count_;
  return true;
}

void BaseFirmwareModel::push(const can::Frame& f) noexcept {
  if (count_ == kQueueCapacity) {  // oldest dropped: the newest state matters to the host
    head_ = (head_ + 1) % kQueueCapacity;
    --count_;
    ++dropped_;
  }
  queue_[(head_ + count_) % kQueueCapacity] = f;
  ++count_;
}

double BaseFirmwareModel::wheel_speed(std::size_t wheel) const noexcept {
  return wheel < wheels_.size() ? wheels_[wheel].speed : 0.0;
}
double BaseFirmwareModel::wheel_travel(std::size_t wheel) const noexcept {
  return wheel < wheels_.size() ? wheels_[wheel].travel : 0.0;
}
double BaseFirmwareModel::demand(std::size_t wheel) const noexcept {
  return wheel < wheels_.size() ? wheels_[wheel].demand : 0.0;
}

void BaseFirmwareModel::set_silent(std::size_t wheel, bool silent) noexcept {
  if (wheel < wheels_.size()) wheels_[wheel].silent = silent;
}
void BaseFirmwareModel::set_error_flags(std::size_t wheel, std::uint32_t flags) noexcept {
  if (wheel < wheels_.size()) wheels_[wheel].error_flags = flags;
}

void BaseFirmwareModel::set_estop(bool engaged) noexcept {
  estop_ = engaged;
  // Demands from before the stop are forgotten: releasing the e-stop must not restart the base.
  if (engaged) {
    for (auto& w : wheels_) w.demand = 0.0;
  }
}

void BaseFirmwareModel::set_bus_off(bool off) noexcept {
  if (off == bus_off_) return;
  bus_off_ = off;
  push(can::make_error_frame(off ? can::kErrBusOff : can::kErrRestarted));
}

}  // namespace tnr::fw
