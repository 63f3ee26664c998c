// RobotServer: opening (sockets, files, the start pose, the obstacle), run() around the two
// loops (robot_server_loops.cpp), and meta.json.
#include "robot_server.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "robot_server_state.hpp"
#include "route_path.hpp"

namespace tnr::sim {
namespace {

constexpr double kObstacleSizeM[3] = {0.6, 0.6, 1.0};
constexpr std::size_t kRingSamples = 4096;  // 4 s at 1 kHz: a position packet looks back to its last whole second

fw::BaseModelConfig model_config(const drivers::BaseDriverConfig& base) {
  // As sim:// builds it (tools/tnr/base_bus.cpp): the config's protocol and controller ids.
  fw::BaseModelConfig m;
  m.protocol = base.protocol;
  m.gear_ratio = base.gear_ratio;
  if (m.protocol == fw::BaseProtocol::Puma)
    for (std::size_t i = 0; i < 4; ++i) m.puma_devices[i] = base.nodes[i];
  return m;
}

// The taught start (the route's first point, facing along it), moved sideways.
PlanarPose start_pose(const World& world, double offset_m) {
  const Path path(world.route(), 0.0);
  const Eigen::Vector2d p0 = path.at(0);
  const double yaw = path.heading_at(0);
  return {p0.x() - offset_m * std::sin(yaw), p0.y() + offset_m * std::cos(yaw), yaw};
}

ObstaclePlacement place_obstacle(const World& world, double along_m) {
  const Path path(world.route(), 0.0);
  const Eigen::Vector2d c = path.at(along_m);
  ObstaclePlacement o;
  o.x = c.x();
  o.y = c.y();
  o.along_m = std::clamp(along_m, 0.0, path.length());
  return o;
}

// Standing on the ground: its bottom at the lowest ground under a corner, so no corner floats.
TimedBox obstacle_box(const World& world, const ObstaclePlacement& o, double until_s) {
  double bottom = world.ground_height(o.x, o.y);
  for (const double sx : {-0.5, 0.5})
    for (const double sy : {-0.5, 0.5}) bottom = std::min(bottom, world.ground_height(o.x + sx * o.size_x, o.y + sy * o.size_y));
  TimedBox b;
  b.center = {o.x, o.y, bottom + 0.5 * o.size_z};
  b.half_size = {0.5 * o.size_x, 0.5 * o.size_y, 0.5 * o.size_z};
  b.until_s = until_s;
  return b;
}

const char* protocol_name(fw::BaseProtocol p) { return p == fw::BaseProtocol::Lynx ? "lynx" : "puma"; }

}  // namespace

RobotServer::State::State(const World& w, const RobotServerConfig& c, const fw::BaseModelConfig& m)
    : config(c),
      world(w),
      model(m),
      wheels{c.base.geometry.wheel_radius_m, c.base.geometry.effective_track(), c.wheel_slip},
      ring(kRingSamples, pose_from_xyzrpy(c.lidar_extrinsic)) {
  dt_s = 1.0 / c.physics_hz;
  truth_every = std::max(1L, std::lround(c.physics_hz / c.ground_truth_hz));
  config.lidar.seed = c.seed * 2 + 1;  // a repeat pass's noise (tnr sim --pass repeat)
  pose = start_pose(w, c.start_offset_m);
  start_truth = place_on_ground(w, 0.0, pose);
  if (c.obstacle_along_m) {
    obstacle = place_obstacle(w, *c.obstacle_along_m);
    obstacle->size_x = kObstacleSizeM[0];
    obstacle->size_y = kObstacleSizeM[1];
    obstacle->size_z = kObstacleSizeM[2];
    if (c.obstacle_clear_after_s) obstacle->clear_after_s = *c.obstacle_clear_after_s;
  }
}

RobotServer::RobotServer(std::unique_ptr<State> state) : s_(std::move(state)) {}
RobotServer::~RobotServer() = default;

std::unique_ptr<RobotServer> RobotServer::open(const World& world, const RobotServerConfig& config, std::string& error) {
  auto s = std::make_unique<State>(world, config, model_config(config.base));
  s->bus = drivers::SlcanUdpBus::serve(config.base_ip, config.base_port, error);
  if (!s->bus) return nullptr;
  s->sender = SensorSender::open(config.lidar_ip, config.lidar_to_ip, error);
  if (!s->sender) return nullptr;
  if (!config.out_dir.empty()) {
    s->files = ServeFiles::open(config.out_dir, error);
    if (!s->files) return nullptr;
  }
  return std::unique_ptr<RobotServer>(new RobotServer(std::move(s)));
}

bool RobotServer::run() {
  State& s = *s_;
  s.clock.emplace();
  s.start_time_s = s.clock->utc0_s();
  if (s.obstacle) {
    const double until = s.obstacle->clear_after_s >= 0 ? s.start_time_s + s.obstacle->clear_after_s : 1e300;
    s.world.add_box(obstacle_box(s.world, *s.obstacle, until));
  }
  s.lidar = std::make_unique<Hdl32eSim>(s.config.lidar, s.world);
  if (!write_meta(false)) return false;
  s.serving = true;
  std::thread lidar;
  if (s.config.serve_lidar) lidar = std::thread([this] { lidar_loop(); });
  physics_loop();
  s.physics_done = true;
  if (lidar.joinable()) lidar.join();
  s.serving = false;
  bool ok = true;
  if (s.files && !s.files->close(s.error)) ok = false;
  return write_meta(true) && ok;
}

void RobotServer::stop() noexcept { s_->stop_requested = true; }

std::string RobotServer::lidar_uri() const {
  return "udp://" + s_->config.lidar_ip + ":" + std::to_string(s_->config.lidar_port) +
         "?position_port=" + std::to_string(s_->config.position_port);
}
std::string RobotServer::base_uri() const { return std::string(s_->bus->uri()); }
std::uint16_t RobotServer::base_port() const noexcept { return s_->bus->port(); }
bool RobotServer::serving() const noexcept { return s_->serving; }
double RobotServer::start_time_s() const noexcept { return s_->start_time_s; }
TruthSample RobotServer::truth() const noexcept {
  return s_->ring.size() > 0 ? s_->ring.latest() : s_->start_truth;
}
const std::optional<ObstaclePlacement>& RobotServer::obstacle() const noexcept { return s_->obstacle; }
const std::string& RobotServer::error() const noexcept { return s_->error; }

RobotServerTotals RobotServer::totals() const noexcept {
  const State& s = *s_;
  RobotServerTotals t;
  t.seconds = s.served_s.get();
  t.distance_m = s.distance_m.get();
  t.data_packets = s.data_packets;
  t.position_packets = s.position_packets;
  t.packets_withheld = s.withheld;
  t.send_failures = s.send_failures;
  t.frames_in = s.frames_in;
  t.frames_out = s.frames_out;
  t.frames_unsent = s.frames_unsent;
  t.late_steps = s.late_steps;
  t.max_step_late_s = s.max_step_late_s.get();
  t.max_lidar_lag_s = s.max_lidar_lag_s.get();
  t.base_fault_applied = s.fault_applied;
  return t;
}

bool RobotServer::write_meta(bool final) {
  State& s = *s_;
  if (!s.files) return true;
  const RobotServerConfig& c = s.config;
  nlohmann::json m = {{"world", s.world.name()},          {"world_file", c.world_file},
                      {"seed", c.seed},                   {"pass", "serve"},
                      {"lidar_uri", lidar_uri()},         {"base_uri", base_uri()},
                      {"start_time", s.start_time_s.load()}, {"start_offset", c.start_offset_m},
                      {"protocol", protocol_name(c.base.protocol)}, {"lidar_extrinsic", c.lidar_extrinsic},
                      {"rpm", c.lidar.rpm},               {"dual_return", c.lidar.dual_return},
                      {"wheel_slip", c.wheel_slip},       {"seconds_limit", c.seconds},
                      {"serving", !final}};
  if (s.obstacle) {
    const ObstaclePlacement& o = *s.obstacle;
    m["obstacle"] = {{"x", o.x}, {"y", o.y}, {"size_x", o.size_x}, {"size_y", o.size_y}, {"size_z", o.size_z},
                     {"along_m", o.along_m}};
    if (o.clear_after_s >= 0) m["obstacle"]["clear_after_s"] = o.clear_after_s;
  }
  if (c.lidar_dropout) m["lidar_dropout"] = {{"from_s", c.lidar_dropout->from_s}, {"length_s", c.lidar_dropout->length_s}};
  if (c.base_fault)
    m["base_fault"] = {{"at_s", c.base_fault->at_s}, {"wheel", c.base_fault->wheel},
                       {"node", c.base.nodes[c.base_fault->wheel]}};
  if (final) {
    const RobotServerTotals t = totals();
    m.update({{"seconds", t.seconds}, {"distance_m", t.distance_m}, {"packets", t.data_packets},
              {"position_packets", t.position_packets}, {"packets_withheld", t.packets_withheld},
              {"frames", t.frames_in + t.frames_out}, {"frames_in", t.frames_in}, {"frames_out", t.frames_out},
              {"ground_truth_rows", s.files->truth_rows()}, {"late_steps", t.late_steps},
              {"max_step_late_s", t.max_step_late_s}, {"max_lidar_lag_s", t.max_lidar_lag_s}});
  }
  std::string error;
  if (tools::write_file_atomically(s.files->dir() / "meta.json", m.dump(2) + "\n", error)) return true;
  if (s.error.empty()) s.error = error;
  return false;
}

}  // namespace tnr::sim
