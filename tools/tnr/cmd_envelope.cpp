// tnr envelope data | train | predict | eval: the localisation envelope of seed 001 (docs/envelope.md).
//   tnr envelope data --map MAP --traj TRAJ.csv --truth REPEAT/groundtruth.csv --teach-truth TEACH/groundtruth.csv -o DATA.csv
//   tnr envelope train --data A.csv [B.csv ...] -o MODEL.json [--descriptor D] [--json]
//   tnr envelope predict [--model MODEL.json] --map MAP [--offsets -1:1:0.05] -o ENV.csv [--png ENV.png] [--write-map OUT.tnrmap]
//   tnr envelope eval --model MODEL.json --data TEST.csv [--json]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "tnr/atomic_file.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/envelope_plot.hpp"
#include "tnr/envelope_model.hpp"
#include "tnr/envelope_rows.hpp"
#include "tnr/localisation/envelope/corridor.hpp"
#include "tnr/localisation/envelope/hyperparameter_fit.hpp"
#include "tnr/localisation/taught_path.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/repeat_records.hpp"
#include "tnr/text_fields.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace tnr::tools {
namespace {

namespace env = loc::envelope;

struct EnvelopeOptions {
  std::string map, traj, truth, teach_truth, out, model, config, offsets, png, write_map, prune_report;
  std::vector<std::string> data, measured;
  double level = -1;
  std::string descriptor = "class_histogram";
  double max_error = 0.2, success_quality = -1;
  std::size_t max_rows = 1500, restarts = 4;
  bool json = false;
};

// PAIRS.csv from `tnr prune --report`: one row per LOCALISES pair the pruner ran (not those it
// inferred or predicted), x = [a_k, distance from k to l, c_k], y = 1 if it localised, else 0.
int run_envelope_pairs(const EnvelopeOptions& o) {
  const char* name = "envelope data";
  std::string error;
  mapping::MapReader reader;
  if (const auto st = reader.open(o.map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  nlohmann::json report;
  {
    std::ifstream in(o.prune_report);
    if (!in) return fail(name, kExitUsage, "cannot read " + o.prune_report);
    try {
      report = nlohmann::json::parse(in);
      if (report.value("map", "").empty() || !report.contains("pairs")) throw std::runtime_error("no \"pairs\": not a tnr prune --report");
    } catch (const std::exception& e) {
      return fail(name, kExitUsage, o.prune_report + ": " + e.what());
    }
  }
  const loc::TaughtPath route(mapping::taught_route(reader), reader.metadata().taught_path_spans);
  const std::vector<double> along = chain_distances(reader);
  std::map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < reader.nodes().size(); ++i) index[reader.nodes()[i].id] = i;
  std::map<std::uint32_t, EnvelopeRow> places;
  std::vector<EnvelopeRow> rows;
  try {
    for (const auto& p : report.at("pairs")) {
      if (p.value("inferred", false) || p.value("predicted", false)) continue;
      const auto k = p.at("k").get<std::uint32_t>(), l = p.at("l").get<std::uint32_t>();
      if (!index.count(k) || !index.count(l))
        return fail(name, kExitUsage, o.prune_report + ": pair (" + std::to_string(k) + ", " + std::to_string(l) + ") names a node " + o.map + " lacks: the report of another map?");
      auto it = places.find(k);
      if (it == places.end()) {
        EnvelopeRow place;
        if (!describe_node(reader, route, index[k], place, error)) return fail(name, kExitRuntime, o.map + ": " + error);
        it = places.emplace(k, std::move(place)).first;
      }
      EnvelopeRow row = it->second;
      row.target = RowTarget::Localises;
      row.node = k;
      row.t = l;
      row.offset_m = along[index[l]] - along[index[k]];
      // y: 1 when the pair localised, else 0. Its least inlier ratio does not say: in a
      // hallway most failures keep 0.9 of their points, converged to the wrong place along it
      // (eq. 8 fails on e_t), so the GP regresses the outcome itself (least-squares
      // classification, Rasmussen & Williams 2006, Section 6.5), thresholded at 0.5.
      row.success = p.at("localises").get<bool>();
      row.quality = row.success ? 1.0 : 0.0;
      row.position_error_m = p.at("max_e_t").get<double>();
      rows.push_back(std::move(row));
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(name, kExitUsage, o.prune_report + ": " + e.what());
  }
  if (rows.empty()) return fail(name, kExitUsage, o.prune_report + ": no tested pairs");
  if (!write_envelope_rows(o.out, rows, error)) return fail(name, kExitRuntime, error);
  std::size_t ok = 0;
  for (const auto& r : rows) ok += r.success;
  const nlohmann::json j = {{"rows", rows.size()}, {"successes", ok}, {"nodes", places.size()}, {"out", o.out}, {"target", "localises"}};
  if (o.json) print_json(j, 2);
  else std::printf("tnr envelope data: %zu LOCALISES pairs (%zu localise) from %zu references -> %s\n", rows.size(), ok, places.size(), o.out.c_str());
  return kExitOk;
}

int run_envelope_data(const EnvelopeOptions& o) {
  const char* name = "envelope data";
  if (const std::string why = unwritable(o.out); !why.empty()) return fail(name, kExitUsage, why);
  if (!o.prune_report.empty()) return run_envelope_pairs(o);
  if (o.traj.empty() || o.truth.empty() || o.teach_truth.empty())
    return fail(name, kExitUsage, "--traj, --truth and --teach-truth are required (or --prune-report)");
  std::string error;
  JudgedRun run;
  if (!open_judged_run(o.traj, o.map, o.truth, o.teach_truth, run, error)) return fail(name, kExitUsage, error);
  const loc::TaughtPath map_route(mapping::taught_route(run.map), run.map.metadata().taught_path_spans);
  std::map<std::uint32_t, EnvelopeRow> places;  // by node id: what its rows share
  std::vector<EnvelopeRow> rows;
  double true_along = 0;
  for (const TrajRow& r : run.traj) {
    const mapping::NodeInfo& n = *run.map.find(r.node);  // open_judged_run checked every row's node
    auto it = places.find(r.node);
    if (it == places.end()) {
      EnvelopeRow p;
      if (!describe_node(run.map, map_route, static_cast<std::size_t>(&n - run.map.nodes().data()), p, error))
        return fail(name, kExitRuntime, o.map + ": node " + std::to_string(r.node) + ": " + error);
      it = places.emplace(r.node, std::move(p)).first;
    }
    EnvelopeRow row = it->second;
    row.t = r.t;
    row.node = r.node;
    row.offset_m = run.true_track(r, true_along).cross_track;  // d: as `tnr eval` measures it
    row.quality = r.inlier_ratio;
    if (r.localised) {
      row.position_error_m = run.relative_error(r, n).position_m;
      row.success = row.position_error_m <= o.max_error;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) return fail(name, kExitUsage, o.traj + ": no scans");
  if (!write_envelope_rows(o.out, rows, error)) return fail(name, kExitRuntime, error);
  std::size_t ok = 0;
  for (const auto& r : rows) ok += r.success;
  const nlohmann::json j = {{"rows", rows.size()}, {"successes", ok}, {"nodes", places.size()}, {"out", o.out}};
  if (o.json) print_json(j, 2);
  else std::printf("tnr envelope data: %zu rows (%zu successes) over %zu nodes -> %s\n", rows.size(), ok, places.size(), o.out.c_str());
  return kExitOk;
}

// What passes: repeat's acceptance test; for LOCALISES pairs (y is 1 or 0), one half.
double shipped_success_quality(const std::string& config, RowTarget target) {
  if (target == RowTarget::Localises) return 0.5;
  return load_teach_repeat_settings(config_path(config, "teach_repeat.yaml")).repeat.min_inlier_ratio;
}

int run_envelope_train(const EnvelopeOptions& o) {
  const char* name = "envelope train";
  if (const std::string why = unwritable(o.out); !why.empty()) return fail(name, kExitUsage, why);
  std::string error;
  const auto d = env::descriptor_from_string(o.descriptor);
  if (!d) return fail(name, kExitUsage, "--descriptor: one of class_histogram, ring_sector, geometry");
  std::vector<EnvelopeRow> all;
  for (const std::string& f : o.data)
    if (!read_envelope_rows(f, all, error)) return fail(name, kExitUsage, error);
  // An exact GP is O(n^3): rows on an even stride over all the passes, at most max_rows.
  std::vector<EnvelopeRow> rows;
  const double stride = std::max(1.0, static_cast<double>(all.size()) / static_cast<double>(o.max_rows));
  for (double k = 0; k < static_cast<double>(all.size()) && rows.size() < o.max_rows; k += stride)
    rows.push_back(all[static_cast<std::size_t>(k)]);
  EnvelopeModel m;
  m.descriptor = *d;
  m.target = all.front().target;
  try {
    m.success_quality = o.success_quality >= 0 ? o.success_quality : shipped_success_quality(o.config, m.target);
  } catch (const std::exception& e) {
    return fail(name, kExitUsage, e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  env::FitOptions fo;
  fo.restarts = o.restarts;
  const env::TrainingSet set = training_set(rows, *d);
  const auto fit = env::fit_hyperparameters(set, fo);
  if (!fit) return fail(name, kExitRuntime, "no start of the hyperparameter search reached a positive definite covariance");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.theta = fit->theta;
  m.log_likelihood = fit->log_likelihood;
  m.data = set;
  if (!save_envelope_model(o.out, m, error)) return fail(name, kExitRuntime, error);
  const nlohmann::json j = {{"n", rows.size()}, {"rows_read", all.size()}, {"descriptor", o.descriptor},
                            {"theta", {{"l_a", m.theta.l_a}, {"l_d", m.theta.l_d}, {"l_c", m.theta.l_c},
                                       {"sigma_f", m.theta.sigma_f}, {"sigma_n", m.theta.sigma_n}}},
                            {"log_marginal_likelihood", m.log_likelihood}, {"evaluations", fit->evaluations},
                            {"start_optima", fit->start_optima}, {"success_quality", m.success_quality},
                            {"seconds", seconds}, {"out", o.out}};
  if (o.json) print_json(j, 2);
  else std::printf("tnr envelope train: %zu rows (%s), log marginal likelihood %.2f, l_a %.3g l_d %.3g l_c %.3g sigma_f %.3g sigma_n %.3g (%.1f s) -> %s\n",
                   rows.size(), o.descriptor.c_str(), m.log_likelihood, m.theta.l_a, m.theta.l_d, m.theta.l_c, m.theta.sigma_f,
                   m.theta.sigma_n, seconds, o.out.c_str());
  return kExitOk;
}

// lo, lo + step, ..., hi (the end kept when the step reaches it within rounding).
std::vector<double> offset_grid(double lo, double hi, double step) {
  std::vector<double> out;
  const auto n = static_cast<long>(std::floor((hi - lo) / step + 1e-9));
  for (long k = 0; k <= n; ++k) out.push_back(lo + static_cast<double>(k) * step);
  return out;
}

// "-1:1:0.05" -> -1, -0.95, ..., 1.
bool parse_offsets(const std::string& spec, std::vector<double>& out, std::string& error) {
  const auto f = text::split(spec, ':');
  double lo = 0, hi = 0, step = 0;
  if (f.size() != 3 || !text::parse_double(f[0], lo) || !text::parse_double(f[1], hi) || !text::parse_double(f[2], step))
    return error = "--offsets: FROM:TO:STEP, e.g. -1:1:0.05 (got \"" + spec + "\")", false;
  if (!(step > 0) || !(hi > lo) || (hi - lo) / step > 10000)
    return error = "--offsets: FROM < TO and 0 < STEP, at most 10000 steps (got \"" + spec + "\")", false;
  out = offset_grid(lo, hi, step);
  return true;
}

struct NodePrediction {
  std::uint32_t node = 0;
  std::vector<env::Prediction> at;  // one per offset
  std::vector<double> p_success;
  env::Corridor corridor;
};

// Eq. (5)-(6) at every offset of every node: x = [a, d, c] (eq. 1) from the node's local map
// and the taught path's curvature there, as `tnr envelope data` made the training rows.
bool predict_nodes(mapping::MapReader& reader, const EnvelopeModel& m, const env::GaussianProcess& gp,
                   const std::vector<double>& offsets, double level, std::vector<NodePrediction>& out, std::string& error) {
  const loc::TaughtPath route(mapping::taught_route(reader), reader.metadata().taught_path_spans);
  const std::size_t na = env::descriptor_size(m.descriptor);
  std::vector<double> x(na + 2);
  for (std::size_t i = 0; i < reader.nodes().size(); ++i) {
    EnvelopeRow place;
    if (!describe_node(reader, route, i, place, error))
      return error = "node " + std::to_string(reader.nodes()[i].id) + ": " + error, false;
    const std::vector<double>& a = place.appearance_by(m.descriptor);
    std::copy(a.begin(), a.end(), x.begin());
    x[na + 1] = place.curvature_per_m;
    NodePrediction np;
    np.node = reader.nodes()[i].id;
    for (const double d : offsets) {
      x[na] = d;
      np.at.push_back(gp.predict(x));
      np.p_success.push_back(env::success_probability(np.at.back(), m.success_quality));
    }
    np.corridor = env::corridor_from(offsets, np.p_success, level);
    out.push_back(std::move(np));
  }
  return true;
}

std::string env_csv(const std::vector<NodePrediction>& nodes, const std::vector<double>& offsets) {
  std::string s = "node,offset_m,quality_mean,quality_sd,p_success\n";
  char line[128];
  for (const NodePrediction& n : nodes)
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      std::snprintf(line, sizeof line, "%u,%.4f,%.6f,%.6f,%.6f\n", n.node, offsets[k], n.at[k].mean,
                    std::sqrt(std::max(n.at[k].variance, 0.0)), n.p_success[k]);
      s.append(line);
    }
  return s;
}

// The map again with each node's corridor in its metadata (the nodes and edges untouched).
bool write_corridor_map(const EnvelopeOptions& o, const std::vector<NodePrediction>& nodes, double level, std::string& error) {
  mapping::TopometricMap map;
  if (const auto st = mapping::read_map(o.map, map); !st) return error = with_path(o.map, st.error), false;
  map.metadata.corridors.clear();
  for (const NodePrediction& n : nodes) map.metadata.corridors.push_back({n.node, n.corridor.left_m, n.corridor.right_m});
  map.metadata.corridor_level = level;
  map.metadata.corridor_model = std::filesystem::path(o.model).filename().string();
  if (const auto st = mapping::write_map(o.write_map, map); !st) return error = with_path(o.write_map, st.error), false;
  return true;
}

bool plot_envelope(const EnvelopeOptions& o, mapping::MapReader& reader, const std::vector<NodePrediction>& nodes,
                   const std::vector<double>& offsets, const EnvelopeModel& m, std::string& error) {
  const loc::TaughtPath route(mapping::taught_route(reader), reader.metadata().taught_path_spans);
  std::map<std::uint32_t, std::pair<Eigen::Vector2d, Eigen::Vector2d>> place;  // node -> (at, left normal)
  std::vector<envelope_plot::NodeBar> bars;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const NodeStation at = node_station(reader, route, i);
    const double heading = route.direction_at(at.along_m, at.span, 1.0).heading_rad;
    envelope_plot::NodeBar b;
    b.at = route.point_at(at.along_m, at.span);
    b.left = Eigen::Vector2d(-std::sin(heading), std::cos(heading));
    b.offsets_m = offsets;
    for (const env::Prediction& p : nodes[i].at) b.quality.push_back(p.mean);
    b.left_m = nodes[i].corridor.left_m;
    b.right_m = nodes[i].corridor.right_m;
    place[nodes[i].node] = {b.at, b.left};
    bars.push_back(std::move(b));
  }
  std::vector<envelope_plot::Measured> measured;
  for (const std::string& f : o.measured) {
    std::vector<EnvelopeRow> rows;
    if (!read_envelope_rows(f, rows, error)) return false;
    for (const EnvelopeRow& r : rows)
      if (const auto it = place.find(r.node); it != place.end())
        measured.push_back({it->second.first + r.offset_m * it->second.second, r.quality});
  }
  const PngImage img = envelope_plot::plot(bars, measured, m.success_quality,
                                           "envelope of " + std::filesystem::path(o.map).filename().string());
  error = img.write(o.png);
  return error.empty();
}

int run_envelope_predict(const EnvelopeOptions& o_in) {
  const char* name = "envelope predict";
  if (const std::string why = unwritable_any({o_in.out, o_in.png, o_in.write_map}); !why.empty()) return fail(name, kExitUsage, why);
  EnvelopeOptions o = o_in;
  std::string error;
  EnvelopeSettings settings;
  try {
    settings = load_teach_repeat_settings(config_path(o.config, "teach_repeat.yaml")).envelope;
  } catch (const std::exception& e) {
    return fail(name, kExitUsage, e.what());
  }
  if (o.model.empty()) o.model = settings.model_file.string();
  const double level = o.level > 0 ? o.level : settings.level;
  std::vector<double> offsets = offset_grid(-settings.max_offset_m, settings.max_offset_m, settings.offset_step_m);
  if (!o.offsets.empty() && !parse_offsets(o.offsets, offsets, error)) return fail(name, kExitUsage, error);
  EnvelopeModel m;
  if (!load_envelope_model(o.model, m, error)) return fail(name, kExitUsage, error);
  if (m.target != RowTarget::Repeat)
    return fail(name, kExitUsage, o.model + ": a model of LOCALISES pairs (for tnr prune --envelope), not of repeat scans");
  const auto gp = env::GaussianProcess::fit(m.data, m.theta);
  if (!gp) return fail(name, kExitUsage, o.model + ": its covariance is not positive definite");
  mapping::MapReader reader;
  if (const auto st = reader.open(o.map); !st) return fail(name, kExitUsage, with_path(o.map, st.error));
  std::vector<NodePrediction> nodes;
  const auto t0 = std::chrono::steady_clock::now();
  if (!predict_nodes(reader, m, *gp, offsets, level, nodes, error)) return fail(name, kExitRuntime, o.map + ": " + error);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!write_file_atomically(o.out, env_csv(nodes, offsets), error)) return fail(name, kExitRuntime, error);
  if (!o.png.empty() && !plot_envelope(o, reader, nodes, offsets, m, error)) return fail(name, kExitRuntime, error);
  if (!o.write_map.empty() && !write_corridor_map(o, nodes, level, error)) return fail(name, kExitRuntime, error);
  std::size_t on_path = 0;
  double left = 0, right = 0, narrowest = 1e300;
  for (const NodePrediction& n : nodes) {
    on_path += n.corridor.on_path;
    left += n.corridor.left_m / static_cast<double>(nodes.size());
    right += n.corridor.right_m / static_cast<double>(nodes.size());
    narrowest = std::min(narrowest, n.corridor.left_m + n.corridor.right_m);
  }
  const nlohmann::json j = {{"nodes", nodes.size()}, {"offsets", offsets.size()}, {"level", level}, {"model", o.model},
                            {"nodes_on_path", on_path}, {"corridor_left_mean_m", left}, {"corridor_right_mean_m", right},
                            {"corridor_narrowest_m", nodes.empty() ? 0.0 : narrowest}, {"seconds", seconds},
                            {"out", o.out}, {"png", o.png}, {"map_out", o.write_map}};
  if (o.json) print_json(j, 2);
  else std::printf("tnr envelope predict: %zu nodes x %zu offsets; corridor at P >= %.2f: left %.2f m, right %.2f m on average, "
                   "%zu of %zu nodes localise on the path (%.1f s) -> %s\n",
                   nodes.size(), offsets.size(), level, left, right, on_path, nodes.size(), seconds, o.out.c_str());
  return kExitOk;
}

int run_envelope_eval(const EnvelopeOptions& o) {
  const char* name = "envelope eval";
  std::string error;
  EnvelopeModel m;
  if (!load_envelope_model(o.model, m, error)) return fail(name, kExitUsage, error);
  std::vector<EnvelopeRow> rows;
  for (const std::string& f : o.data)
    if (!read_envelope_rows(f, rows, error)) return fail(name, kExitUsage, error);
  const auto gp = env::GaussianProcess::fit(m.data, m.theta);
  if (!gp) return fail(name, kExitUsage, o.model + ": its covariance is not positive definite");
  const env::TrainingSet test = training_set(rows, m.descriptor);
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double se = 0;
  for (Eigen::Index i = 0; i < test.X.rows(); ++i) {
    const Eigen::VectorXd x = test.X.row(i).transpose();
    const env::Prediction p = gp->predict({x.data(), static_cast<std::size_t>(x.size())});
    se += (p.mean - test.y(i)) * (p.mean - test.y(i));
    const bool predicted = env::success_probability(p, m.success_quality) >= 0.5;
    const bool actual = rows[static_cast<std::size_t>(i)].success;
    (predicted ? (actual ? tp : fp) : (actual ? fn : tn))++;
  }
  const double precision = tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 0.0;
  const double recall = tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 0.0;
  const double f1 = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
  const double rmse = std::sqrt(se / static_cast<double>(rows.size()));
  const nlohmann::json j = {{"f1", f1}, {"precision", precision}, {"recall", recall}, {"rmse", rmse}, {"n", rows.size()},
                            {"true_positives", tp}, {"false_positives", fp}, {"false_negatives", fn}, {"true_negatives", tn},
                            {"success_quality", m.success_quality}, {"descriptor", std::string(env::to_string(m.descriptor))}};
  if (o.json) print_json(j, 2);
  else std::printf("tnr envelope eval: F1 %.3f (precision %.3f, recall %.3f), RMSE of y %.4f over %zu rows\n", f1, precision,
                   recall, rmse, rows.size());
  return kExitOk;
}

}  // namespace

void add_envelope_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<EnvelopeOptions>();
  CLI::App* app = root.add_subcommand("envelope", "The localisation envelope (seed 001): data, train, predict, eval");
  app->require_subcommand(1);
  CLI::App* data = app->add_subcommand("data", "Training rows from a simulated repeat run (TRAJ.csv + ground truth)");
  data->add_option("--map", o->map, "The map the run localised against")->required();
  data->add_option("--traj", o->traj, "TRAJ.csv written by tnr repeat");
  data->add_option("--truth", o->truth, "The repeat pass's groundtruth.csv");
  data->add_option("--teach-truth", o->teach_truth, "The teach pass's groundtruth.csv");
  data->add_option("--prune-report", o->prune_report,
                   "Instead: PAIRS.csv rows from `tnr prune --report` of --map (the dense map), for tnr prune --envelope");
  data->add_option("-o,--out", o->out, "DATA.csv to write")->required();
  data->add_option("--max-error", o->max_error, "A localised scan counts as a success within this of the truth (m)")
      ->check(CLI::Range(0.0, 10.0));
  data->add_flag("--json", o->json, "Print the figures as one JSON object");
  CLI::App* train = app->add_subcommand("train", "Fit the GP's hyperparameters (eq. 7) to DATA.csv rows");
  train->add_option("--data", o->data, "DATA.csv files from tnr envelope data")->required();
  train->add_option("-o,--out", o->out, "MODEL.json to write")->required();
  train->add_option("--descriptor", o->descriptor, "class_histogram | ring_sector | geometry")->capture_default_str();
  train->add_option("--max-rows", o->max_rows, "At most this many rows (an even stride over all)")
      ->check(CLI::Range(2, 20000))->capture_default_str();
  train->add_option("--restarts", o->restarts, "Starts of the L-BFGS search")->check(CLI::Range(1, 32))->capture_default_str();
  train->add_option("--success-quality", o->success_quality,
                    "The quality a success needs (default: teach_repeat.yaml repeat.min_inlier_ratio)")
      ->check(CLI::Range(0.0, 1.0));
  train->add_option("--config", o->config, "teach_repeat.yaml (default: the shipped one)");
  train->add_flag("--json", o->json, "Print the figures as one JSON object");
  CLI::App* predict = app->add_subcommand("predict", "Each node's predicted quality across the path, and its corridor");
  predict->add_option("--model", o->model, "MODEL.json (default: teach_repeat.yaml envelope_model, the shipped model)");
  predict->add_option("--map", o->map, "The map to predict the envelope of")->required();
  predict->add_option("--offsets", o->offsets, "FROM:TO:STEP in m (default: teach_repeat.yaml envelope, -1:1:0.05)");
  predict->add_option("-o,--out", o->out, "ENV.csv to write: node,offset_m,quality_mean,quality_sd,p_success")->required();
  predict->add_option("--png", o->png, "Draw the route with the predicted quality across it (seed 001 Figs. 5-7)");
  predict->add_option("--measured", o->measured, "DATA.csv rows drawn beside the prediction in --png");
  predict->add_option("--write-map", o->write_map, "Write the map again with each node's corridor (may be --map itself)");
  predict->add_option("--level", o->level, "A corridor's edge: P(success) below this (default: teach_repeat.yaml envelope.level)")
      ->check(CLI::Range(0.5, 0.999));
  predict->add_option("--config", o->config, "teach_repeat.yaml (default: the shipped one)");
  predict->add_flag("--json", o->json, "Print the figures as one JSON object");
  CLI::App* eval = app->add_subcommand("eval", "F1, precision, recall and RMSE of a model on DATA.csv rows");
  eval->add_option("--model", o->model, "MODEL.json from tnr envelope train")->required();
  eval->add_option("--data", o->data, "DATA.csv files to test on")->required();
  eval->add_flag("--json", o->json, "Print the figures as one JSON object");
  commands.push_back({data, [o] { return run_envelope_data(*o); }});
  commands.push_back({train, [o] { return run_envelope_train(*o); }});
  commands.push_back({predict, [o] { return run_envelope_predict(*o); }});
  commands.push_back({eval, [o] { return run_envelope_eval(*o); }});
}

}  // namespace tnr::tools
