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
  std::uint64_t seed = 1;
  double seconds = 0;
  std::string out;
  std::string config;
  bool dual = false;
  double rpm = 600;
  double slip = 0;                            // fraction of wheel travel lost (odometry overestimates)
  double speed_noise = -1, heading_noise = -1;  // -1: the pass's default (0 teach, 0.02 repeat)
  bool json = false;
};

// Writes out/lidar.pcap, base.candump, groundtruth.csv, meta.json. Returns an exit code;
// on failure `error` says why in one line. `meta` gets meta.json's content plus timings.
int simulate_route_files(const SimRequest& request, nlohmann::json& meta, std::string& error);

}  // namespace tnr::tools
