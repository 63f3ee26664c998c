#include "tnr/drivers/base_driver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "tnr/firmware_iface/can_error.hpp"
#include "tnr/firmware_iface/lynx.hpp"

namespace tnr::drivers {
namespace lynx = fw::lynx;
namespace puma = fw::puma;

namespace {
// A tick interval beyond this is a stall (debugger, suspended process), not a control period:
// the acceleration limiter must not take it as permission for a large step.
constexpr double kMaxTickInterval = 0.1;
}  // namespace

const char* to_string(BaseState s) noexcept {
  switch (s) {
    case BaseState::Stopped: return "stopped";
    case BaseState::Running: return "running";
    case BaseState::Fault: return "fault";
  }
  return "unknown";
}

const char* to_string(CommandStatus s) noexcept {
  switch (s) {
    case CommandStatus::Accepted: return "accepted";
    case CommandStatus::NotFinite: return "not a finite number";
    case CommandStatus::OutOfRange: return "beyond the configured limits";
  }
  return "unknown";
}

const char* describe_faults(std::uint32_t faults, std::span<char> buffer) noexcept {
  if (buffer.empty()) return "";
  buffer[0] = '\0';
  if (faults == kFaultNone) {
    std::snprintf(buffer.data(), buffer.size(), "none");
    return buffer.data();
  }
  struct Name {
    std::uint32_t bit;
    const char* text;
  };
  constexpr Name names[] = {{kFaultFeedbackLost, "feedback_lost"},
                            {kFaultBusOff, "bus_off"},
                            {kFaultEstop, "estop"},
                            {kFaultController, "controller_error"}};
  std::size_t used = 0;
  for (const Name& n : names) {
    if ((faults & n.bit) == 0) continue;
    const int w = std::snprintf(buffer.data() + used, buffer.size() - used, "%s%s", used ? "," : "", n.text);
    if (w < 0 || static_cast<std::size_t>(w) >= buffer.size() - used) break;
    used += static_cast<std::size_t>(w);
  }
  return buffer.data();
}

BaseDriver::BaseDriver(const BaseDriverConfig& config)
    : config_(config), odometry_(config.geometry, config.noise) {
  // The Puma start-up frames depend only on the configuration: built once, here, so that a
  // reconfiguration on the control path copies them instead of allocating.
  if (config_.protocol == fw::BaseProtocol::Puma) {
    for (std::size_t i = 0; i < 4; ++i) {
      const auto frames = puma::startup_sequence(config_.nodes[i], config_.puma_startup);
      puma_startup_count_[i] = std::min(frames.size(), kMaxStartupFrames);
      std::copy_n(frames.begin(), puma_startup_count_[i], puma_startup_[i].begin());
    }
  }
}

CommandStatus BaseDriver::command(double v, double w, double now_s) noexcept {
  if (!std::isfinite(v) || !std::isfinite(w)) return CommandStatus::NotFinite;
  if (std::abs(v) > config_.limits.max_v_m_s || std::abs(w) > config_.limits.max_w_rad_s)
    return CommandStatus::OutOfRange;
  target_v_ = v;
  target_w_ = w;
  last_command_s_ = now_s;
  return CommandStatus::Accepted;
}

std::uint32_t BaseDriver::present_causes(double now_s) const noexcept {
  std::uint32_t causes = kFaultNone;
  for (const NodeStatus& n : status_.nodes)
    if (!n.seen || now_s - n.last_feedback_s > config_.feedback_timeout_s) causes |= kFaultFeedbackLost;
  if (status_.bus_off) causes |= kFaultBusOff;
  if (status_.estop) causes |= kFaultEstop;
  for (const NodeStatus& n : status_.nodes)
    if (n.error_flags != 0) causes |= kFaultController;
  return causes;
}

ResumeStatus BaseDriver::resume(double now_s) noexcept {
  const std::uint32_t causes = present_causes(now_s);
  if (causes != kFaultNone) {
    status_.faults |= causes;
    return ResumeStatus::FaultPresent;
  }
  status_.faults = kFaultNone;
  status_.state = BaseState::Running;
  limiter_.reset();
  return ResumeStatus::Running;
}

void BaseDriver::stop() noexcept {
  if (status_.state == BaseState::Running) status_.state = BaseState::Stopped;
  limiter_.reset();
}

void BaseDriver::raise(std::uint32_t fault) noexcept {
  if ((status_.faults & fault) != fault) ++status_.faults_raised;
  status_.faults |= fault;
  status_.state = BaseState::Fault;
  limiter_.reset();
}

int BaseDriver::wheel_of(std::uint8_t node) const noexcept {
  for (std::size_t i = 0; i < config_.nodes.size(); ++i)
    if (config_.nodes[i] == node) return static_cast<int>(i);
  return -1;
}

void BaseDriver::on_frame(const fw::can::Frame& frame, double now_s) noexcept {
  ++status_.frames;
  status_.stamp_s = now_s;
  if (frame.error()) {
    on_bus_error(frame);
    return;
  }
  if (config_.protocol == fw::BaseProtocol::Lynx)
    on_lynx(frame, now_s);
  else
    on_puma(frame, now_s);
}

void BaseDriver::on_bus_error(const fw::can::Frame& frame) noexcept {
  fw::can::BusError e;
  if (!fw::can::decode_error_frame(frame, e)) return;
  if (e.bus_off) {
    ++status_.bus_off_events;
    status_.bus_off = true;
    raise(kFaultBusOff);
  }
  if (e.restarted) {
    // The kernel restarted the controller (restart-ms): the bus is usable again, but the
    // base stays stopped until resume(), and the feedback must be fresh again first.
    ++status_.restarts;
    status_.bus_off = false;
  }
  if (e.error_passive) status_.error_passive = true;
  if (e.back_to_active) status_.error_passive = false;
}

void BaseDriver::on_lynx(const fw::can::Frame& frame, double now_s) noexcept {
  lynx::Decoded d;
  switch (lynx::decode(frame, d)) {
    case lynx::DecodeStatus::Ok: break;
    case lynx::DecodeStatus::NotLynx: ++status_.ignored; return;
    case lynx::DecodeStatus::WrongLength: ++status_.wrong_length; return;
    case lynx::DecodeStatus::UnknownIndex: ++status_.unknown_index; return;
  }
  const int wheel = wheel_of(d.node);
  if (wheel < 0) {
    ++status_.ignored;  // another node on the bus
    return;
  }
  const auto wu = static_cast<std::size_t>(wheel);
  NodeStatus& n = status_.nodes[wu];
  ++n.frames;
  const double dir = config_.directions[wu];
  if (d.message == lynx::Message::Feedback) {
    n.seen = true;
    n.last_feedback_s = now_s;
    switch (static_cast<lynx::FeedbackIndex>(d.index)) {
      case lynx::FeedbackIndex::Current: n.current_a = d.value; break;
      case lynx::FeedbackIndex::Voltage: {
        n.voltage_v = d.value;
        double sum = 0;
        int count = 0;
        for (const NodeStatus& m : status_.nodes)
          if (m.voltage_v > 0) sum += m.voltage_v, ++count;
        status_.battery_v = count ? sum / count : 0;
        break;
      }
      case lynx::FeedbackIndex::Velocity: wheel_speed(wu, d.value * dir, now_s); break;
      case lynx::FeedbackIndex::Travel: wheel_travel(wu, d.value * dir, now_s); break;
    }
  } else if (d.message == lynx::Message::Status) {
    switch (static_cast<lynx::StatusIndex>(d.index)) {
      case lynx::StatusIndex::MotorTemperature: n.motor_temp_c = d.value; break;
      case lynx::StatusIndex::McuTemperature: n.mcu_temp_c = d.value; break;
      case lynx::StatusIndex::PcbTemperature: n.pcb_temp_c = d.value; break;
      case lynx::StatusIndex::StatusFlags: {
        n.status_flags = d.integer;
        bool any = false;
        for (const NodeStatus& m : status_.nodes) any = any || (m.status_flags & lynx::kStatusFlagEstop);
        status_.estop = any;
        if (status_.estop) raise(kFaultEstop);
        break;
      }
      case lynx::StatusIndex::WarningFlags: n.warning_flags = d.integer; break;
      case lynx::StatusIndex::ErrorFlags:
        n.error_flags = d.integer;
        if (n.error_flags != 0) raise(kFaultController);
        break;
      case lynx::StatusIndex::Version: break;
    }
  }
}

void BaseDriver::on_puma(const fw::can::Frame& frame, double now_s) noexcept {
  puma::Decoded d;
  switch (puma::decode(frame, d)) {
    case puma::DecodeStatus::Ok: break;
    case puma::DecodeStatus::ReadRequest: return;  // our own request echoed, or another host's
    case puma::DecodeStatus::NotPuma: ++status_.ignored; return;
    case puma::DecodeStatus::WrongLength: ++status_.wrong_length; return;
  }
  const int wheel = wheel_of(d.device);
  if (wheel < 0) {
    ++status_.ignored;
    return;
  }
  const auto wu = static_cast<std::size_t>(wheel);
  NodeStatus& n = status_.nodes[wu];
  ++n.frames;
  const double dir = config_.directions[wu];
  switch (d.id) {
    case puma::Id::StatusPosition:
      n.seen = true;
      n.last_feedback_s = now_s;
      wheel_travel(wu, puma::motor_rev_to_wheel_rad(d.value, config_.gear_ratio) * dir, now_s);
      break;
    case puma::Id::StatusSpeed:
      n.seen = true;
      n.last_feedback_s = now_s;
      wheel_speed(wu, puma::motor_rpm_to_wheel_rad_s(d.value, config_.gear_ratio) * dir, now_s);
      break;
    case puma::Id::StatusBusVoltage: n.voltage_v = d.value; status_.battery_v = d.value; break;
    case puma::Id::StatusCurrent: n.current_a = d.value; break;
    case puma::Id::StatusTemperature: n.motor_temp_c = d.value; break;
    case puma::Id::StatusFault:
      n.error_flags = d.integer;
      if (n.error_flags != 0) raise(kFaultController);
      break;
    case puma::Id::StatusPower:
      // A set power flag means the controller rebooted and lost its configuration.
      if (d.integer != 0) puma_configure_[wu] = true;
      break;
    default: break;
  }
}

void BaseDriver::wheel_travel(std::size_t wheel, double travel_rad, double now_s) noexcept {
  NodeStatus& n = status_.nodes[wheel];
  n.travel_rad = travel_rad;
  ++n.travel_frames;
  if (config_.odometry_source != BaseDriverConfig::OdometrySource::Travel) return;
  reading_[wheel] = travel_rad;
  fresh_[wheel] = true;
  if (!std::all_of(fresh_.begin(), fresh_.end(), [](bool f) { return f; })) return;
  fresh_.fill(false);
  if (!odometry_primed_) {  // the first full set of readings is the origin
    integrated_ = reading_;
    odometry_primed_ = true;
    last_integration_s_ = now_s;
    return;
  }
  const double r = config_.geometry.wheel_radius_m;
  const double dl = 0.5 * ((reading_[kRearLeft] - integrated_[kRearLeft]) + (reading_[kFrontLeft] - integrated_[kFrontLeft]));
  const double dr = 0.5 * ((reading_[kRearRight] - integrated_[kRearRight]) + (reading_[kFrontRight] - integrated_[kFrontRight]));
  integrated_ = reading_;
  last_integration_s_ = now_s;
  odometry_.integrate(dl * r, dr * r, now_s);
}

void BaseDriver::wheel_speed(std::size_t wheel, double speed_rad_s, double now_s) noexcept {
  status_.nodes[wheel].speed_rad_s = speed_rad_s;
  ++status_.nodes[wheel].speed_frames;
  if (config_.odometry_source != BaseDriverConfig::OdometrySource::Velocity) return;
  reading_[wheel] = speed_rad_s;
  fresh_[wheel] = true;
  if (!std::all_of(fresh_.begin(), fresh_.end(), [](bool f) { return f; })) return;
  fresh_.fill(false);
  if (!odometry_primed_) {
    odometry_primed_ = true;
    last_integration_s_ = now_s;
    return;
  }
  // The speeds hold over the interval since the last set (the controllers sample at 50 Hz).
  const double dt = now_s - last_integration_s_;
  last_integration_s_ = now_s;
  if (dt <= 0) return;
  const double r = config_.geometry.wheel_radius_m;
  const double left = 0.5 * (reading_[kRearLeft] + reading_[kFrontLeft]);
  const double right = 0.5 * (reading_[kRearRight] + reading_[kFrontRight]);
  odometry_.integrate(left * r * dt, right * r * dt, now_s);
}

std::size_t BaseDriver::tick(double now_s, std::span<fw::can::Frame> out) noexcept {
  status_.stamp_s = now_s;
  const double dt = ticked_ ? std::clamp(now_s - last_tick_s_, 0.0, kMaxTickInterval) : 0.0;
  ticked_ = true;
  last_tick_s_ = now_s;

  // Watchdogs. Feedback is only required once the base is meant to run.
  const std::uint32_t causes = present_causes(now_s);
  if (status_.state == BaseState::Running && causes != kFaultNone) raise(causes);
  status_.holding = now_s - last_command_s_ > config_.command_timeout_s;

  if (status_.state != BaseState::Running || status_.holding) {
    limiter_.reset();  // zero at once: a stop is not ramped
  } else {
    limiter_.step(target_v_, target_w_, dt, config_.limits);
  }
  if (status_.bus_off) return 0;  // nothing can be sent; the kernel restarts the controller

  const WheelSpeeds wheels = wheel_speeds_for(limiter_.v, limiter_.w, config_.geometry);
  std::size_t n = 0;
  const auto emit = [&](const fw::can::Frame& f) {
    if (n < out.size()) out[n++] = f;
  };
  if (config_.protocol == fw::BaseProtocol::Lynx) {
    for (std::size_t i = 0; i < 4; ++i)
      emit(lynx::encode_velocity_demand(config_.nodes[i], static_cast<float>(wheels[i] * config_.directions[i])));
    if (now_s - last_protection_s_ >= config_.protection_period_s) {
      last_protection_s_ = now_s;
      for (std::size_t i = 0; i < 4; ++i)
        emit(lynx::encode_system_protection(config_.nodes[i], lynx::ProtectionState::Normal));
    }
  } else {
    for (std::size_t i = 0; i < 4; ++i) {
      const std::uint8_t dev = config_.nodes[i];
      if (puma_configure_[i]) {  // after boot, or after the power flag showed a reboot
        for (std::size_t k = 0; k < puma_startup_count_[i]; ++k) emit(puma_startup_[i][k]);
        puma_configure_[i] = false;
      }
      emit(puma::encode_speed_set(dev, puma::wheel_rad_s_to_motor_rpm(wheels[i] * config_.directions[i], config_.gear_ratio)));
      emit(puma::encode_read_request(config_.odometry_source == BaseDriverConfig::OdometrySource::Travel
                                         ? puma::Id::StatusPosition
                                         : puma::Id::StatusSpeed,
                                     dev));
    }
    if (now_s - last_protection_s_ >= config_.protection_period_s / 4) {  // slower polls
      last_protection_s_ = now_s;
      for (std::size_t i = 0; i < 4; ++i) {
        emit(puma::encode_read_request(puma::Id::StatusFault, config_.nodes[i]));
        emit(puma::encode_read_request(puma::Id::StatusPower, config_.nodes[i]));
        emit(puma::encode_read_request(puma::Id::StatusBusVoltage, config_.nodes[i]));
      }
    }
  }
  return n;
}

}  // namespace tnr::drivers
