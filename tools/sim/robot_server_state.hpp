#pragma once
// What a RobotServer holds (private to robot_server*.cpp). The physics thread owns the model,
// the pose, the bus and the base files; the lidar thread owns the simulator, the sender and
// the pcap; the ring is theirs to share; counters are atomics, read by totals() anywhere.
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "base_motion.hpp"
#include "hdl32e_sim.hpp"
#include "sensor_sender.hpp"
#include "robot_server.hpp"
#include "serve_clock.hpp"
#include "serve_files.hpp"
#include "tnr/drivers/slcan_udp_bus.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"
#include "truth_ring.hpp"

namespace tnr::sim {

// A double that one thread writes and any reads (relaxed: figures for reports, not sync).
class SharedFigure {
 public:
  void set(double v) noexcept { v_.store(v, std::memory_order_relaxed); }
  void add(double v) noexcept { set(get() + v); }  // one writer only
  void raise_to(double v) noexcept {
    if (v > get()) set(v);
  }
  double get() const noexcept { return v_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> v_{0};
};

using Counter = std::atomic<std::uint64_t>;

struct RobotServer::State {
  State(const World& w, const RobotServerConfig& c, const fw::BaseModelConfig& model_config);

  RobotServerConfig config;
  World world;  // gets the obstacle (timed from the start) in run()
  std::optional<ObstaclePlacement> obstacle;
  PlanarPose pose;  // the base on the ground, physics thread
  TruthSample start_truth;  // where it starts (t = 0): truth() before the first step
  fw::BaseFirmwareModel model;
  WheelBase wheels;
  TruthRing ring;
  double dt_s = 0.001;
  long truth_every = 10;

  std::unique_ptr<drivers::SlcanUdpBus> bus;
  std::unique_ptr<SensorSender> sender;
  std::unique_ptr<ServeFiles> files;  // null without out_dir
  std::unique_ptr<Hdl32eSim> lidar;   // made in run()
  std::optional<ServeClock> clock;    // set in run()

  std::atomic<bool> stop_requested{false}, serving{false}, physics_done{false};
  std::atomic<double> start_time_s{0};
  Counter data_packets{0}, position_packets{0}, withheld{0}, send_failures{0};
  Counter frames_in{0}, frames_out{0}, frames_unsent{0}, late_steps{0};
  SharedFigure distance_m, served_s, max_step_late_s, max_lidar_lag_s;
  std::atomic<bool> fault_applied{false};
  std::string error;
};

}  // namespace tnr::sim
