// tnr prune DENSE.tnrmap -o PRUNED.tnrmap [--x 1.5 --y 0.75 --theta 0.18 --eps-pos 0.2
//           --eps-angle 0.09 --samples 25] [--threads N] [--report R.json] [--plot P.png]
//           [--envelope PAIRS_MODEL.json [--envelope-confidence 0.99]] [--json] [--config icp.yaml]
// tnr prune DENSE.tnrmap --study NODE [--study-out F.csv] [--repeats 50] [--plot P.png]
//
// Seed 000's offline pruner (docs/prune.md): LOCALISES over the localisability graph with the
// early stop, Dijkstra, the kept nodes' edges compounded (eq. 3). The dense map is read node by
// node through a bounded cache; the pruned map keeps the metadata and records the parameters.
// --study writes Fig. 6 (e_t, e_r against distance, undisturbed, over repeated sub-samplings).
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <stop_token>

#include "tnr/cli_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/envelope_model.hpp"
#include "tnr/envelope_rows.hpp"
#include "tnr/icp_input.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/localisation/envelope/localises_screen.hpp"
#include "tnr/localisation/prune.hpp"
#include "tnr/localisation/prune_study.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/png_image.hpp"
#include "tnr/prune_plot.hpp"
#include "tnr/stop_signals.hpp"

namespace tnr::tools {
namespace {

constexpr const char* kName = "prune";

struct PruneOptions {
  std::string map, out, report, plot, config, study_out, envelope;
  double envelope_confidence = 0.99;
  double x = 1.5, y = 0.75, theta = 0.18, eps_pos = 0.2, eps_angle = 0.09, min_inlier_ratio = 0;
  int samples = 25, threads = 1, repeats = 50;
  std::uint64_t seed = 1;
  std::size_t max_reach = 0, cache = 64, study_pairs = 0;
  std::string reach_search = "linear";
  std::int64_t study = -1;
  bool json = false, quiet = false;
  // Which LOCALISES options the command line set (the rest come from --config's `localises`).
  CLI::Option *x_opt = nullptr, *y_opt = nullptr, *theta_opt = nullptr, *eps_pos_opt = nullptr,
              *eps_angle_opt = nullptr, *samples_opt = nullptr, *seed_opt = nullptr,
              *min_inlier_opt = nullptr;
};

// Bad input (a corrupt node, a broken chain): exit 2 with the reason.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The dense map, open for reading: the chain's edges in node order and a loader of local maps
// as ICP inputs (voxelised like every other ICP input, config/icp.yaml `input.voxel`).
struct DenseMap {
  mapping::MapReader reader;
  std::mutex reader_mutex;  // one MapReader serves all workers, one load at a time
  std::vector<loc::RelativeEdge> chain;
  std::size_t max_points = 0;
  double voxel_m = 0;

  mapping::FeatureCloud load(std::size_t index) {
    const std::uint32_t id = reader.nodes()[index].id;
    mapping::MapNode node;
    {
      std::lock_guard lock(reader_mutex);
      if (auto s = reader.load_node(id, node); !s) throw BadInput(s.error);
    }
    return icp_input(std::move(node.local_map), voxel_m);
  }
};

// Opens the map and checks it is a chain: nodes by id, one edge from each to the next.
std::string open_dense(const std::string& path, DenseMap& dense) {
  if (auto s = dense.reader.open(path); !s) return with_path(path, s.error);
  const auto& nodes = dense.reader.nodes();
  if (nodes.empty()) return path + ": the map has no nodes";
  std::vector<const mapping::MapEdge*> chain;
  if (std::string error; !mapping::chain_edges(dense.reader, chain, error)) return path + ": " + error;
  for (const mapping::MapEdge* e : chain) dense.chain.push_back({e->T_from_to, e->covariance});
  for (const auto& n : nodes) dense.max_points = std::max<std::size_t>(dense.max_points, n.points);
  return {};
}

std::string ids_text(const std::vector<std::uint32_t>& ids) {
  std::string s;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(ids[i]);
  }
  return s;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Eigen::Vector2d> node_positions(const mapping::MapReader& reader) {
  std::vector<Eigen::Vector2d> xy;
  for (const auto& n : reader.nodes()) xy.push_back(n.pose.translation().head<2>());
  return xy;
}

int run_study(const PruneOptions& o, DenseMap& dense, const IcpSettings& settings, loc::NodeCloudCache& cache) {
  const auto& nodes = dense.reader.nodes();
  const auto it = std::find_if(nodes.begin(), nodes.end(),
                               [&](const mapping::NodeInfo& n) { return static_cast<std::int64_t>(n.id) == o.study; });
  if (it == nodes.end()) return fail(kName, kExitUsage, "--study: no node " + std::to_string(o.study) + " in " + o.map);
  loc::StudyConfig sc;
  sc.node = static_cast<std::size_t>(it - nodes.begin());
  sc.max_pairs = o.study_pairs;
  sc.repeats = o.repeats;
  sc.seed = o.seed_opt->count() ? o.seed : settings.localises.seed;
  sc.threads = o.threads;
  const auto rows = loc::study_error_vs_distance(dense.chain, cache.source(), settings.icp, sc);

  std::ofstream file;
  if (!o.study_out.empty()) {
    file.open(o.study_out);
    if (!file) return fail(kName, kExitRuntime, "cannot write " + o.study_out);
  }
  std::ostream& out = o.study_out.empty() ? std::cout : file;
  out << "reference_id,node_id,distance_m,repeat,status,e_t_m,e_r_rad,inlier_ratio,residual_m\n";
  std::vector<prune_plot::StudyPoint> points;
  for (const auto& r : rows) {
    out << it->id << ',' << nodes[r.l].id << ',' << r.distance_m << ',' << r.repeat << ',' << loc::to_string(r.status)
        << ',' << r.e_t << ',' << r.e_r << ',' << r.inlier_ratio << ',' << r.residual << '\n';
    points.push_back({r.distance_m, r.e_t, r.e_r});
  }
  if (!out) return fail(kName, kExitRuntime, "cannot write " + (o.study_out.empty() ? "stdout" : o.study_out));
  if (!o.plot.empty()) {
    const double eps_pos = o.eps_pos_opt->count() ? o.eps_pos : settings.localises.eps_pos_m;
    const double eps_angle = o.eps_angle_opt->count() ? o.eps_angle : settings.localises.eps_angle_rad;
    const auto img = prune_plot::study_plot(points, eps_pos, eps_angle,
                                            "ICP error vs distance from node " + std::to_string(it->id) + ", " +
                                                std::to_string(sc.repeats) + " repeats, E = I");
    if (auto e = img.write(o.plot); !e.empty()) return fail(kName, kExitRuntime, e);
  }
  return kExitOk;
}

// --envelope: the model of LOCALISES pairs and each dense node's inputs to it (its local map's
// descriptor as the map stores it, the route's curvature there, its distance along the chain),
// as `tnr envelope data --prune-report` made the training rows.
struct EnvelopeScreen {
  std::optional<loc::envelope::GaussianProcess> gp;
  std::unique_ptr<loc::envelope::LocalisesScreen> screen;
};

std::string open_screen(const PruneOptions& o, mapping::MapReader& reader, EnvelopeScreen& out) {
  EnvelopeModel m;
  std::string error;
  if (!load_envelope_model(o.envelope, m, error)) return error;
  if (m.target != RowTarget::Localises)
    return o.envelope + ": a model of repeat scans (a corridor); --envelope needs one trained on LOCALISES pairs "
                        "(tnr envelope data --prune-report, then tnr envelope train)";
  out.gp = loc::envelope::GaussianProcess::fit(m.data, m.theta);
  if (!out.gp) return o.envelope + ": its covariance is not positive definite";
  const loc::TaughtPath route(mapping::taught_route(reader), reader.metadata().taught_path_spans);
  const std::vector<double> along = chain_distances(reader);
  std::vector<loc::envelope::ScreenNode> nodes;
  for (std::size_t i = 0; i < reader.nodes().size(); ++i) {
    EnvelopeRow place;
    if (!describe_node(reader, route, i, place, error)) return o.map + ": " + error;
    nodes.push_back({place.appearance_by(m.descriptor), place.curvature_per_m, along[i]});
  }
  out.screen = std::make_unique<loc::envelope::LocalisesScreen>(*out.gp, std::move(nodes), m.success_quality, o.envelope_confidence);
  return {};
}

int run_prune(PruneOptions& o) {
  IcpSettings settings;
  try {
    settings = load_icp_settings(config_path(o.config, "icp.yaml"));
  } catch (const config::ConfigError& e) {
    return fail(kName, kExitUsage, e.what());
  }
  if (o.study < 0 && o.out.empty()) return fail(kName, kExitUsage, "-o PRUNED.tnrmap is required (or --study NODE)");
  if (const std::string why = unwritable_any({o.out, o.report, o.plot, o.study_out}); !why.empty())
    return fail(kName, kExitUsage, why);

  DenseMap dense;
  if (auto e = open_dense(o.map, dense); !e.empty()) return fail(kName, kExitUsage, e);
  dense.voxel_m = settings.voxel_m;
  loc::PruneConfig pc;
  pc.icp = settings.icp;
  pc.icp.max_source_points = std::max(pc.icp.max_source_points, dense.max_points);
  pc.icp.max_target_points = std::max(pc.icp.max_target_points, dense.max_points);
  settings.icp = pc.icp;
  pc.localises = settings.localises;
  if (o.x_opt->count()) pc.localises.x_m = o.x;
  if (o.y_opt->count()) pc.localises.y_m = o.y;
  if (o.theta_opt->count()) pc.localises.theta_rad = o.theta;
  if (o.eps_pos_opt->count()) pc.localises.eps_pos_m = o.eps_pos;
  if (o.eps_angle_opt->count()) pc.localises.eps_angle_rad = o.eps_angle;
  if (o.samples_opt->count()) pc.localises.samples = o.samples;
  if (o.min_inlier_opt->count()) pc.localises.min_inlier_ratio = o.min_inlier_ratio;
  if (o.seed_opt->count()) pc.localises.seed = o.seed;
  pc.threads = o.threads;
  pc.max_reach = o.max_reach;
  pc.reach_search = o.reach_search == "gallop" ? loc::ReachSearch::Gallop : loc::ReachSearch::Linear;
  EnvelopeScreen screen;
  if (!o.envelope.empty()) {
    if (auto e = open_screen(o, dense.reader, screen); !e.empty()) return fail(kName, kExitUsage, e);
    pc.screen = screen.screen.get();
  }
  // The workers' references sit near each other: a few dozen clouds cover them.
  loc::NodeCloudCache cache([&](std::size_t i) { return dense.load(i); },
                            std::max<std::size_t>(o.cache, 2 * static_cast<std::size_t>(o.threads) + 2));

  StopSignals signals;  // before any worker thread exists, so they inherit the blocked mask
  try {
    if (o.study >= 0) return run_study(o, dense, settings, cache);

    std::stop_source stop;
    std::size_t last_percent = 0;
    const auto progress = [&](const loc::GraphProgress& p) {
      if (signals.requested()) stop.request_stop();
      const std::size_t percent = 100 * p.references_done / std::max<std::size_t>(p.references_total, 1);
      if (!o.quiet && !o.json && percent >= last_percent + 10) {
        last_percent = percent;
        std::cerr << "tnr prune: " << percent << " % of references, " << p.pairs_tested << " pairs, "
                  << p.icp_calls << " ICPs\n";
      }
    };
    const loc::PruneResult r = loc::prune(dense.chain, cache.source(), pc, progress, stop.get_token());
    if (r.graph.cancelled) return fail(kName, kExitRuntime, "interrupted; nothing written");

    const auto& nodes = dense.reader.nodes();
    std::vector<std::uint32_t> kept_ids, dropped_ids;
    std::vector<bool> kept_mask(nodes.size(), false);
    for (std::size_t i : r.kept) kept_mask[i] = true;
    for (std::size_t i = 0; i < nodes.size(); ++i) (kept_mask[i] ? kept_ids : dropped_ids).push_back(nodes[i].id);

    // The pruned map: the metadata kept, the parameters and the node ids recorded.
    mapping::MapMetadata meta = dense.reader.metadata();
    // The route as taught, for repeat's track: the dense nodes seen from the kept nodes by
    // LOCALISES's own ICP, one stretch per kept node. A map pruned again keeps the route it was
    // given, as one stretch: its stretches belonged to nodes now dropped.
    meta.taught_path_spans.clear();
    if (meta.taught_path.empty()) {
      std::vector<Eigen::Isometry3d> poses;
      poses.reserve(nodes.size());
      for (const auto& n : nodes) poses.push_back(n.pose);
      loc::KeptRoute route = loc::route_seen_from_kept(r, poses);
      meta.taught_path = std::move(route.points);
      meta.taught_path_spans = std::move(route.spans);
    }
    const auto put = [&](const std::string& k, const std::string& v) { meta.extra["prune." + k] = v; };
    const auto num = [](double v) { return prune_plot::fmt("%.17g", v); };
    put("source_map", o.map);
    put("x", num(pc.localises.x_m));
    put("y", num(pc.localises.y_m));
    put("theta", num(pc.localises.theta_rad));
    put("eps_pos", num(pc.localises.eps_pos_m));
    put("eps_angle", num(pc.localises.eps_angle_rad));
    put("samples", std::to_string(pc.localises.samples));
    put("min_inlier_ratio", num(pc.localises.min_inlier_ratio));
    put("seed", std::to_string(pc.localises.seed));
    put("max_reach", std::to_string(pc.max_reach));
    put("reach_search", o.reach_search);
    if (!o.envelope.empty()) put("envelope", o.envelope + " (confidence " + num(o.envelope_confidence) + ")");
    put("icp_config", file_text(settings.file.string()));
    put("nodes_before", std::to_string(nodes.size()));
    put("kept_ids", ids_text(kept_ids));
    put("pruned_ids", ids_text(dropped_ids));
    mapping::MapWriter writer;
    if (auto s = writer.open(o.out, meta); !s) return fail(kName, kExitRuntime, with_path(o.out, s.error));
    for (std::size_t i : r.kept) {
      mapping::MapNode node;
      {
        std::lock_guard lock(dense.reader_mutex);
        if (auto s = dense.reader.load_node(nodes[i].id, node); !s) return fail(kName, kExitUsage, with_path(o.map, s.error));
      }
      if (auto s = writer.add_node(node); !s) return fail(kName, kExitRuntime, with_path(o.out, s.error));
    }
    for (std::size_t e = 0; e < r.edges.size(); ++e) {
      mapping::MapEdge edge;
      edge.from = nodes[r.kept[e]].id;
      edge.to = nodes[r.kept[e + 1]].id;
      edge.T_from_to = r.edges[e].T;
      edge.covariance = r.edges[e].covariance;
      if (auto s = writer.add_edge(edge); !s) return fail(kName, kExitRuntime, with_path(o.out, s.error));
    }
    if (auto s = writer.commit(); !s) return fail(kName, kExitRuntime, with_path(o.out, s.error));

    const std::vector<std::size_t> all = [&] {
      std::vector<std::size_t> v(nodes.size());
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
      return v;
    }();
    const auto edges = r.graph.edges();
    nlohmann::json summary;
    summary["map"] = o.map;
    summary["out"] = o.out;
    summary["nodes_before"] = nodes.size();
    summary["nodes_after"] = r.kept.size();
    summary["fraction_kept"] = static_cast<double>(r.kept.size()) / static_cast<double>(nodes.size());
    summary["icp_calls"] = r.graph.icp_calls();
    summary["seconds"] = r.seconds;
    summary["spacing_before_m"] = loc::mean_spacing_m(dense.chain, all);
    summary["spacing_after_m"] = loc::mean_spacing_m(dense.chain, r.kept);
    summary["route_length_m"] = loc::route_distances(dense.chain).back();
    summary["pairs_tested"] = r.graph.pairs_run();
    summary["pairs_inferred"] = r.graph.tested.size() - r.graph.pairs_run();
    summary["pairs_predicted"] = r.graph.pairs_predicted();  // --envelope: decided without ICP
    if (!o.envelope.empty()) summary["envelope"] = {{"model", o.envelope}, {"confidence", o.envelope_confidence}};
    summary["graph_edges"] = edges.size();
    summary["kept_ids"] = kept_ids;
    summary["threads"] = pc.threads;
    summary["parameters"] = {{"x", pc.localises.x_m},         {"y", pc.localises.y_m},
                             {"theta", pc.localises.theta_rad}, {"eps_pos", pc.localises.eps_pos_m},
                             {"eps_angle", pc.localises.eps_angle_rad}, {"samples", pc.localises.samples}, {"min_inlier_ratio", pc.localises.min_inlier_ratio},
                             {"seed", pc.localises.seed},       {"max_reach", pc.max_reach},
                             {"reach_search", o.reach_search}};
    summary["cloud_loads"] = cache.loads();

    if (!o.report.empty()) {
      nlohmann::json rep = summary;
      nlohmann::json pairs = nlohmann::json::array();
      for (const auto& p : r.graph.tested)
        pairs.push_back({{"k", nodes[p.k].id},
                         {"l", nodes[p.l].id},
                         {"localises", p.verdict.localises},
                         {"max_e_t", p.verdict.max_e_t},
                         {"max_e_r", p.verdict.max_e_r},
                         {"min_inlier_ratio", p.verdict.min_inlier_ratio},
                         {"icp_calls", p.verdict.icp_calls},
                         {"inferred", p.inferred},
                         {"predicted", p.verdict.predicted}});
      rep["pairs"] = std::move(pairs);
      nlohmann::json gedges = nlohmann::json::array();
      for (const auto& [k, l] : edges) gedges.push_back({nodes[k].id, nodes[l].id});
      rep["edges"] = std::move(gedges);
      rep["node_ids"] = [&] {
        std::vector<std::uint32_t> v;
        for (const auto& n : nodes) v.push_back(n.id);
        return v;
      }();
      std::ofstream f(o.report);
      f << rep.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
      if (!f) return fail(kName, kExitRuntime, "cannot write " + o.report);
    }
    if (!o.plot.empty()) {
      const auto img = prune_plot::route_plot(node_positions(dense.reader), kept_mask,
                                              "tnr prune: " + std::to_string(r.kept.size()) + " of " +
                                                  std::to_string(nodes.size()) + " nodes kept");
      if (auto e = img.write(o.plot); !e.empty()) return fail(kName, kExitRuntime, e);
    }
    if (o.json) {
      print_json(summary);
    } else {
      std::cout << o.out << ": kept " << r.kept.size() << " of " << nodes.size() << " nodes ("
                << prune_plot::fmt("%.1f", 100.0 * summary["fraction_kept"].get<double>()) << " %), "
                << r.graph.icp_calls() << " ICPs in " << prune_plot::fmt("%.1f", r.seconds) << " s; spacing "
                << prune_plot::fmt("%.3f", summary["spacing_before_m"].get<double>()) << " -> "
                << prune_plot::fmt("%.3f", summary["spacing_after_m"].get<double>()) << " m\n";
    }
    return kExitOk;
  } catch (const BadInput& e) {
    return fail(kName, kExitUsage, o.map + ": " + e.what());
  } catch (const std::exception& e) {
    return fail(kName, kExitRuntime, e.what());
  }
}

}  // namespace

void add_prune_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<PruneOptions>();
  CLI::App* app = root.add_subcommand(
      "prune", "Keep the fewest nodes of a dense map that still localise (seed 000: LOCALISES, Dijkstra)");
  app->add_option("map", o->map, "The dense map (*.tnrmap)")->required();
  app->add_option("-o,--out", o->out, "The pruned map to write");
  o->x_opt = app->add_option("--x", o->x, "Disturbance ellipsoid semi-axis along x, metres (eq. 1)")
                 ->check(CLI::NonNegativeNumber);
  o->y_opt = app->add_option("--y", o->y, "Semi-axis along y, metres")->check(CLI::NonNegativeNumber);
  o->theta_opt = app->add_option("--theta", o->theta, "Semi-axis in heading, radians")->check(CLI::NonNegativeNumber);
  o->eps_pos_opt = app->add_option("--eps-pos", o->eps_pos, "Largest translation error, metres (eq. 8)")
                       ->check(CLI::PositiveNumber);
  o->eps_angle_opt = app->add_option("--eps-angle", o->eps_angle, "Largest rotation error, radians (eq. 8)")
                         ->check(CLI::PositiveNumber);
  o->min_inlier_opt = app->add_option("--min-inlier-ratio", o->min_inlier_ratio,
                                      "A sample whose ICP keeps fewer pairs fails (0: eq. 8 alone, the seed's)")
                          ->check(CLI::Range(0.0, 1.0));
  o->samples_opt = app->add_option("--samples", o->samples, "Disturbances P per LOCALISES")->check(CLI::Range(1, 10000));
  o->seed_opt = app->add_option("--seed", o->seed, "Sub-sampling seed (default: the config's localises.seed)");
  app->add_option("--threads", o->threads, "Worker threads (the result does not depend on it)")
      ->check(CLI::Range(1, 256));
  app->add_option("--max-reach", o->max_reach, "Test l only up to k + N (0: no bound, the seed's choice)");
  app->add_option("--reach-search", o->reach_search,
                  "linear: l = k+1, k+2, ... to the first failure (the seed's); gallop: k+1, k+2, k+4, ... then bisect "
                  "(assumes localisability is monotone along the route; O(log reach) LOCALISES per node)")
      ->check(CLI::IsMember({"linear", "gallop"}));
  app->add_option("--envelope", o->envelope,
                  "MODEL.json of LOCALISES pairs (seed 001's GP): pairs it predicts with confidence run no ICP");
  app->add_option("--envelope-confidence", o->envelope_confidence,
                  "--envelope: a pair is decided without ICP when P(it localises) is at least this, or at most 1 - this")
      ->check(CLI::Range(0.5, 0.999999))->capture_default_str();
  app->add_option("--cache", o->cache, "Local maps held in memory at most");
  app->add_option("--report", o->report, "Write the whole localisability graph as JSON");
  app->add_option("--plot", o->plot, "Write a PNG: the route with kept and dropped nodes (with --study: Fig. 6)");
  app->add_option("--config", o->config, "ICP settings (default: the shipped icp.yaml)");
  app->add_option("--study", o->study, "Fig. 6 instead of pruning: errors vs distance from node ID")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--study-out", o->study_out, "The --study CSV (default: stdout)");
  app->add_option("--repeats", o->repeats, "--study: sub-sampling repeats (the seed: 50)")->check(CLI::Range(1, 100000));
  app->add_option("--study-pairs", o->study_pairs, "--study: at most N nodes after NODE (0: to the end)");
  app->add_flag("--json", o->json, "Print one JSON object on stdout");
  app->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  commands.push_back({app, [o] { return run_prune(*o); }});
}

}  // namespace tnr::tools
