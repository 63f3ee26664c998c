#pragma once
// The simulator as the robot's hardware, in real time (`tnr sim --serve`): the Husky A300's
// motor bus as its MCU serves it (slcan over UDP, drivers::SlcanUdpBus::serve) and the
// HDL-32E's UDP stream, on the host clock. The base moves ONLY as the demands on its bus make
// it move: each 1 kHz physics step, the frames received go to fw::BaseFirmwareModel, the
// frames it sends go out, and the true pose integrates its wheel speeds (drive_arc, as
// `tnr sim` does). The lidar ray-casts each packet at its own firings' true poses, read from
// a ring of the recent truth, and sends it at real pace. Faults can be scheduled: a lidar
// dropout, a silent controller, an obstacle on the route that may be taken away.
//
// Threads: run() is the physics loop (the caller's thread) and starts one lidar thread; stop()
// and the accessors may be called from any thread. Destroy it only after run() has returned.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "hdl32e_sim.hpp"
#include "route_sim.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "world.hpp"

namespace tnr::sim {

// Seconds after the serve started (its first physics step).
struct ServeWindow {
  double from_s = 0, length_s = 0;
};
struct ServeBaseFault {
  double at_s = 0;
  unsigned wheel = 0;  // RL FL FR RR
};

struct RobotServerConfig {
  std::uint64_t seed = 1;  // meta.json; the lidar's noise seed is derived from it (below)
  double seconds = 0;      // 0: until stop()
  // Sideways from the taught start (the route's first point, facing along it), positive left.
  double start_offset_m = 0;
  std::optional<double> obstacle_along_m;        // a 0.6 x 0.6 x 1.0 m box on the route here
  std::optional<double> obstacle_clear_after_s;  // taken away this long after the start
  std::optional<ServeWindow> lidar_dropout;      // no lidar packets (data or position) then
  std::optional<ServeBaseFault> base_fault;      // that controller silent from then on
  std::uint16_t lidar_port = 2368, position_port = 8308;  // to lidar_to_ip
  std::uint16_t base_port = 11412;                        // bound on base_ip; 0: a free one
  // Addresses: loopback by default; the robot's own (sensor 192.168.1.201, the A300's MCU
  // 192.168.131.2) inside a network namespace that holds them (docs/sim_serve.md).
  std::string lidar_ip = "127.0.0.1";     // the sensor's: its packets come from here
  std::string lidar_to_ip = "127.0.0.1";  // the robot PC's: where they go
  std::string base_ip = "127.0.0.1";      // the MCU's: the base bus is served here
  bool serve_lidar = true;  // false: the base alone (no lidar thread; bench tests of the bus)
  std::string out_dir;  // groundtruth.csv, lidar.pcap, base.candump, meta.json; empty: none
  std::string world_file;  // for meta.json
  drivers::BaseDriverConfig base;  // protocol, controller ids, wheel geometry (the robot's config)
  double wheel_slip = 0;
  std::array<double, 6> lidar_extrinsic = {0.05, 0.0, 0.62, 0.0, 0.0, 0.0};  // base <- lidar
  // rpm, return mode, noise. Its seed is replaced by seed * 2 + 1, a repeat pass's (`tnr sim`).
  LidarSimConfig lidar;
  double physics_hz = 1000, ground_truth_hz = 100;
};

// The obstacle as placed, in the world frame (metres; the box stands on the ground).
struct ObstaclePlacement {
  double x = 0, y = 0, size_x = 0.6, size_y = 0.6, size_z = 1.0, along_m = 0;
  double clear_after_s = -1;  // -1: stays
};

struct RobotServerTotals {
  double seconds = 0, distance_m = 0;                 // served; driven (wheel travel)
  std::uint64_t data_packets = 0, position_packets = 0;  // sent
  std::uint64_t packets_withheld = 0;                 // inside the dropout window
  std::uint64_t send_failures = 0;                    // lidar datagrams the kernel refused
  std::uint64_t frames_in = 0, frames_out = 0;        // on the bus, as logged
  std::uint64_t frames_unsent = 0;                    // the model's frames before a peer was heard
  std::uint64_t late_steps = 0;                       // physics steps run > 1 ms after their deadline
  double max_step_late_s = 0;
  double max_lidar_lag_s = 0;  // a packet's send time past its last firing, at worst
  bool base_fault_applied = false;
};

class RobotServer {
 public:
  // Binds the base bus (slcan+udp on base_ip:base_port) and the lidar's socket and creates the
  // output files; null with a one-line `error` when one cannot be had (a port in use, ...).
  // The static world is `world`'s; load it as `tnr sim` does for the pass to repeat
  // (World::load(file, seed, seed * 2 + 1)) to serve the world a teach pass of `seed` saw.
  static std::unique_ptr<RobotServer> open(const World& world, const RobotServerConfig& config, std::string& error);
  ~RobotServer();
  RobotServer(const RobotServer&) = delete;
  RobotServer& operator=(const RobotServer&) = delete;

  // Serves in real time until stop() or config.seconds: writes meta.json (the URIs, the
  // start time, the obstacle) before the first packet, and again with the totals at the end.
  // False with error() when a file could not be written; the serve itself does not fail.
  bool run();
  // Ends run() within one physics step. Any thread, any time (also before run()).
  void stop() noexcept;

  std::string lidar_uri() const;  // udp://LIDAR_IP:P?position_port=Q, as `tnr repeat --lidar` takes it
  std::string base_uri() const;   // slcan+udp://BASE_IP:PORT
  std::uint16_t base_port() const noexcept;
  bool serving() const noexcept;       // run() has written meta.json and is stepping
  double start_time_s() const noexcept;  // UTC of the first physics step (0 before)
  // The latest true pose of the base; before the first step, the start pose with t = 0.
  TruthSample truth() const noexcept;
  RobotServerTotals totals() const noexcept;
  const std::optional<ObstaclePlacement>& obstacle() const noexcept;
  const std::string& error() const noexcept;

 private:
  struct State;
  explicit RobotServer(std::unique_ptr<State> state);
  void physics_loop();
  void physics_step(long k, double t_s);
  void apply_faults(double elapsed_s);
  void lidar_loop();
  void send_packet(const drivers::LidarPacket& packet);
  bool write_meta(bool final);

  std::unique_ptr<State> s_;
};

}  // namespace tnr::sim
