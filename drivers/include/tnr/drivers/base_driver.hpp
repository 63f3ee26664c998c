#pragma once
// The Husky base driver: (v, w) commands in, wheel demands out at 50 Hz; wheel feedback in,
// odometry and one typed status out; watchdogs that stop the base. Pure logic over CAN frames
// and a caller-given clock: it owns no thread and no socket (the runtime, `tnr base drive` and
// the tests pump it), so the same code runs on the robot, on a log and on a fake clock.
//
// Safety rules:
//  - no command from upstream for command_timeout_s (250 ms): zero demands ("holding") until
//    the next valid command;
//  - no feedback from some node for feedback_timeout_s (100 ms), an e-stop, a controller error
//    flag or bus-off: fault, zero demands at once, reported. A faulted or stopped base never
//    restarts by itself: resume() is required, and it succeeds only once every cause is gone
//    (fresh feedback from all four nodes, bus back on after the kernel's restart, e-stop
//    released, error flags clear).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "tnr/drivers/base_kinematics.hpp"
#include "tnr/drivers/wheel_odometry.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"
#include "tnr/firmware_iface/can_frame.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace tnr::drivers {

struct BaseDriverConfig {
  fw::BaseProtocol protocol = fw::BaseProtocol::Lynx;
  BaseGeometry geometry;
  BaseLimits limits;
  OdometryNoise noise;
  // Controller ids and their sense, wheel order RL FL FR RR.
  std::array<std::uint8_t, 4> nodes = {101, 102, 103, 104};  // Lynx nodes / Puma devices
  std::array<int, 4> directions = {+1, +1, -1, -1};
  // Puma only: motor revolutions per wheel revolution, encoder counts, speed-loop gains.
  double gear_ratio = 79.0;
  fw::puma::StartupSettings puma_startup;
  double demand_hz = 50.0;
  double command_timeout_s = 0.25;
  double feedback_timeout_s = 0.1;
  double protection_period_s = 1.0;  // Lynx system protection state broadcast
  enum class OdometrySource : std::uint8_t { Travel, Velocity } odometry_source = OdometrySource::Travel;
};

enum class BaseState : std::uint8_t { Stopped, Running, Fault };
const char* to_string(BaseState s) noexcept;

// Fault causes (a bit mask: several can hold at once).
enum BaseFault : std::uint32_t {
  kFaultNone = 0,
  kFaultFeedbackLost = 1u << 0,  // a node sent no feedback for feedback_timeout_s
  kFaultBusOff = 1u << 1,        // the CAN controller went bus-off
  kFaultEstop = 1u << 2,         // the base reports its e-stop engaged
  kFaultController = 1u << 3,    // a controller reports error flags / fault bits
};
// "feedback_lost,bus_off" for the set bits, "none" for 0. Writes into `buffer`.
const char* describe_faults(std::uint32_t faults, std::span<char> buffer) noexcept;

struct NodeStatus {
  bool seen = false;
  double last_feedback_s = -1e300;
  double speed_rad_s = 0;    // forward sense
  double travel_rad = 0;     // forward sense
  double current_a = 0, voltage_v = 0;
  double motor_temp_c = 0, mcu_temp_c = 0, pcb_temp_c = 0;
  std::uint32_t status_flags = 0, warning_flags = 0, error_flags = 0;
  std::uint64_t frames = 0;
  std::uint64_t travel_frames = 0, speed_frames = 0;  // of frames: feedback that reached the odometry's inputs
};

struct BaseStatus {
  BaseState state = BaseState::Stopped;
  std::uint32_t faults = kFaultNone;  // latched causes; cleared by a successful resume()
  bool holding = true;                // no fresh command: demands are zero
  bool estop = false;
  bool bus_off = false, error_passive = false;
  double battery_v = 0;  // mean of the controllers' bus voltage
  std::array<NodeStatus, 4> nodes{};
  std::uint64_t frames = 0, ignored = 0, wrong_length = 0, unknown_index = 0;
  std::uint64_t bus_off_events = 0, restarts = 0, faults_raised = 0;
  double stamp_s = 0;  // the latest frame or tick
};

enum class CommandStatus : std::uint8_t { Accepted, NotFinite, OutOfRange };
enum class ResumeStatus : std::uint8_t { Running, FaultPresent };
const char* to_string(CommandStatus s) noexcept;

class BaseDriver {
 public:
  // Frames one tick may produce at most (demands, protection, Puma reads and start-up).
  static constexpr std::size_t kMaxFramesPerTick = 48;

  explicit BaseDriver(const BaseDriverConfig& config);

  // An upstream command (m/s, rad/s). NaN/inf or beyond the configured limits is refused.
  CommandStatus command(double v_m_s, double w_rad_s, double now_s) noexcept;
  // Leaves Stopped/Fault if no fault cause remains.
  ResumeStatus resume(double now_s) noexcept;
  // Operator stop: zero demands until resume().
  void stop() noexcept;

  // A frame received from the bus (feedback, status, error frames; others are counted, ignored).
  void on_frame(const fw::can::Frame& frame, double now_s) noexcept;
  // Runs the watchdogs and writes the frames to send now into `out` (at least
  // kMaxFramesPerTick long); returns how many. Call it at demand_hz.
  std::size_t tick(double now_s, std::span<fw::can::Frame> out) noexcept;

  const BaseStatus& status() const noexcept { return status_; }
  const WheelOdometry& odometry() const noexcept { return odometry_; }
  const BaseDriverConfig& config() const noexcept { return config_; }
  // The (v, w) the last tick demanded, after limits.
  double demanded_v() const noexcept { return limiter_.v; }
  double demanded_w() const noexcept { return limiter_.w; }

 private:
  void on_lynx(const fw::can::Frame& frame, double now_s) noexcept;
  void on_puma(const fw::can::Frame& frame, double now_s) noexcept;
  void on_bus_error(const fw::can::Frame& frame) noexcept;
  void wheel_travel(std::size_t wheel, double travel_rad, double now_s) noexcept;
  void wheel_speed(std::size_t wheel, double speed_rad_s, double now_s) noexcept;
  void raise(std::uint32_t fault) noexcept;
  std::uint32_t present_causes(double now_s) const noexcept;
  int wheel_of(std::uint8_t node) const noexcept;

  BaseDriverConfig config_;
  BaseStatus status_;
  WheelOdometry odometry_;
  TwistLimiter limiter_;
  double target_v_ = 0, target_w_ = 0, last_command_s_ = -1e300;
  double last_tick_s_ = 0, last_protection_s_ = -1e300;
  bool ticked_ = false;
  // Odometry: per wheel, the latest reading and whether it is new since the last integration.
  std::array<double, 4> reading_{}, integrated_{};
  std::array<bool, 4> fresh_{};
  bool odometry_primed_ = false;
  double last_integration_s_ = 0;
  // Puma: start-up configuration pending for each device, and its frames.
  static constexpr std::size_t kMaxStartupFrames = 16;
  std::array<bool, 4> puma_configure_{true, true, true, true};
  std::array<std::array<fw::can::Frame, kMaxStartupFrames>, 4> puma_startup_{};
  std::array<std::size_t, 4> puma_startup_count_{};
};

}  // namespace tnr::drivers
