// tnr loopclose DENSE.tnrmap -o CLOSED.tnrmap [--report R.json] [--plot P.png] [--json]
// Loop closing of a taught map (seed 002, Section 5; docs/loop_closing.md): loop pairs found
// and verified by the class-aware ICP, the network of every consecutive and loop link
// optimised (Ceres), the seed's outer iteration; the map written again atomically with the
// optimised node poses (its route follows them) and the loop links in its metadata.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "tnr/atomic_file.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/icp_input.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/loop_closing/loop_closer.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/png_image.hpp"
#include "tnr/prune_plot.hpp"

namespace tnr::tools {
namespace {

namespace lc = loc::loop_closing;

struct LoopCloseOptions {
  std::string map, out, report, plot, config;
  double min_separation = 15.0, huber = 0;
  int outer = 5;
  bool json = false;
};

// The chain's links, (k, k + 1) in node order, from the map's edges.
bool chain_links(const mapping::MapReader& reader, std::vector<lc::PoseLink>& links, std::string& error) {
  std::vector<const mapping::MapEdge*> chain;
  if (!mapping::chain_edges(reader, chain, error)) return false;
  for (std::size_t k = 0; k < chain.size(); ++k) links.push_back({k, k + 1, chain[k]->T_from_to, chain[k]->covariance, false});
  return true;
}

std::string links_text(const std::vector<lc::PoseLink>& links, const mapping::MapReader& reader) {
  std::string s;
  char line[256];
  for (const lc::PoseLink& l : links) {
    if (!l.loop) continue;
    const Eigen::Vector3d t = l.T_from_to.translation();
    const Eigen::Quaterniond q(l.T_from_to.linear());
    std::snprintf(line, sizeof line, "%u %u %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", reader.nodes()[l.from].id,
                  reader.nodes()[l.to].id, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    s.append(line);
  }
  return s;
}

// The route from above: the chain grey, the closed map red, the loop links blue.
PngImage loop_plot(const std::vector<Eigen::Isometry3d>& before, const lc::LoopClosingResult& r) {
  const int W = 1000, H = 800, margin = 60;
  PngImage img(W, H);
  Eigen::Vector2d lo(1e300, 1e300), hi = -lo;
  for (const auto* v : {&before, &r.poses})
    for (const auto& T : *v) lo = lo.cwiseMin(T.translation().head<2>()), hi = hi.cwiseMax(T.translation().head<2>());
  const double s = std::min((W - 2.0 * margin) / std::max(hi.x() - lo.x(), 1.0), (H - 2.0 * margin - 40) / std::max(hi.y() - lo.y(), 1.0));
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const auto px = [&](const Eigen::Isometry3d& T) {
    return std::pair<int, int>{static_cast<int>(W / 2.0 + (T.translation().x() - mid.x()) * s),
                               static_cast<int>(H / 2.0 + 20 - (T.translation().y() - mid.y()) * s)};
  };
  const auto polyline = [&](const std::vector<Eigen::Isometry3d>& v, Rgb c) {
    for (std::size_t k = 0; k + 1 < v.size(); ++k) {
      const auto [x0, y0] = px(v[k]);
      const auto [x1, y1] = px(v[k + 1]);
      img.line(x0, y0, x1, y1, c);
    }
  };
  polyline(before, {160, 160, 160});
  polyline(r.poses, {210, 30, 30});
  for (const lc::PoseLink& l : r.links)
    if (l.loop) {
      const auto [x0, y0] = px(r.poses[l.from]);
      const auto [x1, y1] = px(r.poses[l.to]);
      img.line(x0, y0, x1, y1, {30, 60, 220});
    }
  img.text(margin, 14, "tnr loopclose: " + std::to_string(r.loops_found) + " loop links", prune_plot::kInk, 2);
  img.text(margin, 44, "grey: teach chain   red: after loop closing   blue: loop links", prune_plot::kInk, 1);
  return img;
}

int run_loopclose(const LoopCloseOptions& o) {
  const char* name = "loopclose";
  IcpSettings settings;
  try {
    settings = load_icp_settings(config_path(o.config, "icp.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(name, kExitUsage, e.what());
  }
  if (const std::string why = unwritable_any({o.out, o.report, o.plot}); !why.empty()) return fail(name, kExitUsage, why);
  mapping::MapReader reader;
  if (const auto st = reader.open(o.map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  std::string error;
  std::vector<lc::PoseLink> chain;
  if (!chain_links(reader, chain, error)) return fail(name, kExitUsage, o.map + ": " + error);
  std::vector<Eigen::Isometry3d> poses;
  std::size_t max_points = 0;
  for (const auto& n : reader.nodes()) poses.push_back(n.pose), max_points = std::max<std::size_t>(max_points, n.points);
  loc::IcpConfig icp = settings.icp;
  icp.max_source_points = std::max(icp.max_source_points, max_points);
  icp.max_target_points = std::max(icp.max_target_points, max_points);
  std::string load_error;
  const loc::CloudSource clouds = [&](std::size_t i) -> std::shared_ptr<const mapping::FeatureCloud> {
    mapping::MapNode node;
    if (const auto st = reader.load_node(reader.nodes()[i].id, node); !st) {
      load_error = st.error;
      return nullptr;
    }
    return std::make_shared<mapping::FeatureCloud>(icp_input(std::move(node.local_map), settings.voxel_m));
  };
  lc::LoopClosingConfig c;
  c.min_separation_m = o.min_separation;
  c.outer_iterations = o.outer;
  c.graph.huber_loss = o.huber;
  const auto t0 = std::chrono::steady_clock::now();
  const lc::LoopClosingResult r = lc::close_loops(poses, chain, clouds, icp, c);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!load_error.empty()) return fail(name, kExitUsage, o.map + ": " + load_error);

  mapping::TopometricMap map;
  if (const auto st = mapping::read_map(o.map, map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  for (std::size_t k = 0; k < map.nodes.size(); ++k) map.nodes[k].pose = r.poses[k];
  map.metadata.extra["loopclose.links"] = links_text(r.links, reader);
  map.metadata.extra["loopclose.source_map"] = o.map;
  map.metadata.extra["loopclose.loops_found"] = std::to_string(r.loops_found);
  if (const auto st = mapping::write_map(o.out, map); !st) return fail(name, kExitRuntime, with_path(o.out, st.error));

  const auto gap = [](const std::vector<Eigen::Isometry3d>& v) { return (v.back().translation() - v.front().translation()).norm(); };
  const std::size_t links = r.links.size();
  const nlohmann::json j = {{"map", o.map}, {"out", o.out}, {"nodes", poses.size()}, {"loops_found", r.loops_found},
                            {"loops_refused", r.loops_refused}, {"links", links}, {"iterations", r.outer_iterations},
                            {"solver_iterations", r.solver_iterations}, {"seconds", seconds},
                            {"correction_max_m", r.correction_max_m}, {"final_cost", r.final_cost},
                            {"end_to_start_before_m", poses.empty() ? 0.0 : gap(poses)},
                            {"end_to_start_after_m", r.poses.empty() ? 0.0 : gap(r.poses)}};
  if (!o.report.empty()) {
    nlohmann::json rep = j, loops = nlohmann::json::array();
    for (const lc::VerifiedLoop& v : r.loops)
      loops.push_back({{"i", reader.nodes()[v.candidate.i].id}, {"j", reader.nodes()[v.candidate.j].id},
                       {"distance_m", v.candidate.distance_m}, {"gate_m", v.candidate.gate_m}, {"accepted", v.accepted},
                       {"reason", v.reason}, {"inlier_ratio", v.inlier_ratio}, {"residual_m", v.residual_m},
                       {"correction_m", v.correction_m}});
    rep["loops"] = std::move(loops);
    if (!write_file_atomically(o.report, rep.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n", error)) return fail(name, kExitRuntime, error);
  }
  if (!o.plot.empty() && !poses.empty())
    if (const auto e = loop_plot(poses, r).write(o.plot); !e.empty()) return fail(name, kExitRuntime, e);
  if (o.json) print_json(j);
  else
    std::printf("tnr loopclose: %zu loop links (%zu refused), %zu links, %d outer iterations, largest correction %.3f m, "
                "start-end gap %.3f -> %.3f m (%.1f s) -> %s\n",
                r.loops_found, r.loops_refused, links, r.outer_iterations, r.correction_max_m, j["end_to_start_before_m"].get<double>(),
                j["end_to_start_after_m"].get<double>(), seconds, o.out.c_str());
  return kExitOk;
}

}  // namespace

void add_loopclose_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<LoopCloseOptions>();
  CLI::App* app = root.add_subcommand("loopclose", "Close the loops of a taught map (seed 002, Section 5)");
  app->add_option("map", o->map, "The dense map (*.tnrmap)")->required();
  app->add_option("-o,--out", o->out, "The closed map to write")->required();
  app->add_option("--report", o->report, "Write every loop candidate and its verdict as JSON");
  app->add_option("--plot", o->plot, "Write a PNG: the chain and the closed map from above, the loop links");
  app->add_option("--min-separation", o->min_separation, "Loop pairs lie at least this far apart along the route (m)")
      ->check(CLI::Range(1.0, 1e6))->capture_default_str();
  app->add_option("--outer-iterations", o->outer, "The seed's outer iteration: verify and optimise again, at most N times")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app->add_option("--huber", o->huber, "Huber loss on each link at this many sigmas (0: none)")->check(CLI::Range(0.0, 1e3));
  app->add_option("--config", o->config, "ICP settings (default: the shipped icp.yaml)");
  app->add_flag("--json", o->json, "Print one JSON object on stdout");
  commands.push_back({app, [o] { return run_loopclose(*o); }});
}

}  // namespace tnr::tools
