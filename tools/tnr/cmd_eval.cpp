// tnr eval: a repeat run (TRAJ.csv from `tnr repeat`) against the simulator's ground truth.
//   tnr eval --traj traj.csv --map pruned.tnrmap --truth repeat/groundtruth.csv --teach-truth teach/groundtruth.csv
// The map frame is tied to the world by node 0: its scan was taken at a known time of the
// teach pass, whose true pose the teach ground truth gives. Then every localised scan's pose
// is compared with the truth, and its cross-track with the true offset from the taught path.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "tnr/cli_support.hpp"
#include "tnr/localisation/taught_path.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/repeat_records.hpp"

namespace tnr::tools {
namespace {

struct EvalOptions {
  std::string traj, map, truth, teach_truth, rows;
  double max_error = 0.2;
  bool json = false;
};

int run_eval(const EvalOptions& o) {
  const char* name = "eval";
  std::string error;
  JudgedRun run;
  if (!open_judged_run(o.traj, o.map, o.truth, o.teach_truth, run, error)) return fail(name, kExitUsage, error);
  const mapping::NodeInfo& n0 = run.map.nodes().front();
  const Eigen::Isometry3d T_world_map = run.teach_truth.base_at(n0.time_s) * run.base_from_sensor * n0.pose.inverse();
  const std::vector<TrajRow>& traj = run.traj;

  std::ofstream rows;
  if (!o.rows.empty()) {
    rows.open(o.rows);
    if (!rows) return fail(name, kExitRuntime, "cannot write " + o.rows);
    rows << "t,node,localised,position_error_m,yaw_error_rad,cross_track_error_m,true_cross_track_m,"
            "true_along_track_m,map_frame_error_m\n";
  }
  char line[256];
  std::size_t localised = 0, wrong = 0, lost = 0;
  double pos_sum = 0, pos_max = 0, map_sum = 0, map_max = 0, yaw_sum = 0, yaw_max = 0, ct_sum = 0, ct_max = 0, true_ct_sum = 0;
  double true_along = 0;
  for (const TrajRow& r : traj) {
    if (r.state == "lost") ++lost;
    const loc::TrackCoordinates true_track = run.true_track(r, true_along);
    if (!r.localised) {
      if (rows.is_open()) {
        std::snprintf(line, sizeof line, "%.6f,%u,0,,,,%.5f,%.4f,\n", r.t, r.node, true_track.cross_track,
                      true_track.along_track);
        rows << line;
      }
      continue;
    }
    const mapping::NodeInfo& n = *run.map.find(r.node);  // open_judged_run checked every row's node
    const auto [e_pos, e_yaw] = run.relative_error(r, n);
    // The map-frame error includes teach's drift: reported apart from the node-relative one.
    const Eigen::Isometry3d est = T_world_map * n.pose * r.T_node_sensor();
    const double e_map = (est.translation() - run.true_sensor_at(r.t).translation()).head<2>().norm();
    map_sum += e_map;
    map_max = std::max(map_max, e_map);
    const double true_ct = true_track.cross_track;
    const double e_ct = std::abs(r.cross_track - true_ct);
    ++localised;
    wrong += e_pos > o.max_error;
    pos_sum += e_pos;
    pos_max = std::max(pos_max, e_pos);
    yaw_sum += e_yaw;
    yaw_max = std::max(yaw_max, e_yaw);
    ct_sum += e_ct;
    ct_max = std::max(ct_max, e_ct);
    true_ct_sum += true_ct;
    if (rows.is_open()) {
      std::snprintf(line, sizeof line, "%.6f,%u,1,%.5f,%.6f,%.5f,%.5f,%.4f,%.5f\n", r.t, r.node, e_pos, e_yaw, e_ct,
                    true_ct, true_track.along_track, e_map);
      rows << line;
    }
  }
  if (rows.is_open() && !(rows.flush())) return fail(name, kExitRuntime, "cannot write " + o.rows);
  const double k = localised ? 1.0 / static_cast<double>(localised) : 0.0;
  nlohmann::json j = {{"scans", traj.size()},
                      {"localised", localised},
                      {"localised_fraction", traj.empty() ? 0.0 : static_cast<double>(localised) / static_cast<double>(traj.size())},
                      {"lost", lost},
                      {"wrong", wrong},
                      {"max_error_m", o.max_error},
                      {"position_error_mean_m", pos_sum * k},
                      {"position_error_max_m", pos_max},
                      {"yaw_error_mean_rad", yaw_sum * k},
                      {"yaw_error_max_rad", yaw_max},
                      {"cross_track_error_mean_m", ct_sum * k},
                      {"cross_track_error_max_m", ct_max},
                      {"true_cross_track_mean_m", true_ct_sum * k},
                      {"map_frame_error_mean_m", map_sum * k},
                      {"map_frame_error_max_m", map_max}};
  if (o.json) {
    print_json(j, 2);
  } else {
    std::printf("tnr eval: %zu of %zu scans localised (%zu lost, %zu wrong by more than %.2f m)\n", localised, traj.size(),
                lost, wrong, o.max_error);
    std::printf("error relative to the node: position mean %.3f m, max %.3f m; yaw mean %.2f deg, max %.2f deg\n",
                pos_sum * k, pos_max, yaw_sum * k * 180 / M_PI, yaw_max * 180 / M_PI);
    std::printf("map-frame position error (teach drift included): mean %.3f m, max %.3f m\n", map_sum * k, map_max);
    std::printf("cross-track error mean %.3f m, max %.3f m (true offset from the taught path: mean %.3f m)\n", ct_sum * k,
                ct_max, true_ct_sum * k);
  }
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* app = root.add_subcommand("eval", "Compare a repeat run (TRAJ.csv) with the simulator's ground truth");
  app->add_option("--traj", o->traj, "TRAJ.csv written by tnr repeat")->required();
  app->add_option("--map", o->map, "The map the run localised against")->required();
  app->add_option("--truth", o->truth, "The repeat pass's groundtruth.csv (tnr sim)")->required();
  app->add_option("--teach-truth", o->teach_truth, "The teach pass's groundtruth.csv (ties the map to the world)")->required();
  app->add_option("--max-error", o->max_error, "A localised scan farther than this from the truth counts as wrong (m)");
  app->add_option("--rows", o->rows, "Write each scan's errors as CSV (t, node, localised, position_error_m, ...)");
  app->add_flag("--json", o->json, "Print the figures as one JSON object");
  commands.push_back({app, [o] { return run_eval(*o); }});
}

}  // namespace tnr::tools
