#pragma once
// Simulating a route into files (tnr sim), shared with tnr demo.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace tnr::tools {

struct SimRequest {
  std::string world;
  std::string pass = "teach";
  double offset = 0;
  double offset_ramp = 0;  // repeat: --offset reached this far along (m), from 0 at the start
  std::uint64_t seed = 1;
  double seconds = 0;
  std::string out;
  std::string config;
  bool dual = false;
  double rpm = 600;
  std::string route;                          // a world's named route (campus: inner, outer); empty: its first
  double slip = -1;                           // fraction of wheel travel lost (odometry overestimates); -1: the world's
  double speed_noise = -1, heading_noise = -1;  // -1: the pass's default (0 teach, 0.02 repeat)
  bool json = false;

  // --serve: the simulator plays the robot's hardware in real time (docs/sim_serve.md). The
  // times and the offset are kept as typed and checked when the serve starts, so NaN, a
  // negative time or a malformed T:S is refused with its own message.
  bool serve = false;
  std::string start_offset, obstacle_at, obstacle_clear_after, lidar_dropout, base_fault;
  int lidar_port = 2368;   // data; position packets to 8308 with it, else to lidar_port + 1
  int base_port = 11412;   // the A300 MCU's slcan port; 0: a free one (named in meta.json)
  // The sensor's address (packets come from it), the robot PC's (they go to it), the MCU's
  // (the base bus is served on it); empty: 127.0.0.1.
  std::string lidar_address, lidar_dest, base_address;
  bool progress = false;   // one line a second on stderr
  bool pass_given = false, offset_given = false, noise_given = false;  // not for --serve
};

// Writes out/lidar.pcap, base.candump, groundtruth.csv, meta.json. Returns an exit code;
// on failure `error` says why in one line. `meta` gets meta.json's content plus timings.
int simulate_route_files(const SimRequest& request, nlohmann::json& meta, std::string& error);

}  // namespace tnr::tools
