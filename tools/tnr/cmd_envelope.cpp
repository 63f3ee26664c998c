// tnr envelope data | train | eval: the localisation envelope of seed 001 (docs/envelope.md).
//   tnr envelope data --map MAP --traj TRAJ.csv --truth REPEAT/groundtruth.csv --teach-truth TEACH/groundtruth.csv -o DATA.csv
//   tnr envelope train --data A.csv [B.csv ...] -o MODEL.json [--descriptor D] [--json]
//   tnr envelope eval --model MODEL.json --data TEST.csv [--json]
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "tnr/cli_support.hpp"
#include "tnr/envelope_model.hpp"
#include "tnr/envelope_rows.hpp"
#include "tnr/localisation/envelope/hyperparameter_fit.hpp"
#include "tnr/localisation/taught_path.hpp"
#include "tnr/mapping/map_store.hpp"
#include "tnr/repeat_records.hpp"
#include "tnr/teach_repeat_settings.hpp"

namespace tnr::tools {
namespace {

namespace env = loc::envelope;

struct EnvelopeOptions {
  std::string map, traj, truth, teach_truth, out, model, config;
  std::vector<std::string> data;
  std::string descriptor = "class_histogram";
  double max_error = 0.2, success_quality = -1;
  std::size_t max_rows = 1500, restarts = 4;
  bool json = false;
};

// What a row takes from its node: the appearance by every descriptor, the taught path's
// curvature there (over 2 m of path). The same for every scan matched against the node.
bool describe_node(mapping::MapReader& reader, const loc::TaughtPath& route, std::size_t index, EnvelopeRow& place,
                   std::string& error) {
  const mapping::NodeInfo& info = reader.nodes()[index];
  mapping::MapNode node;
  if (const mapping::MapStatus st = reader.load_node(info.id, node); !st) return error = st.error, false;
  for (const env::Descriptor d : env::kDescriptors)
    place.appearance[static_cast<std::size_t>(d)] = env::describe(node.local_map, d);
  const Eigen::Vector2d at = info.pose.translation().head<2>();
  const std::size_t span = route.span_count() == reader.nodes().size() ? index : 0;
  const double s = route.locate_in_span(at, route.locate(at).along_track, span).along_track;
  place.curvature_per_m = route.direction_at(s, span, 1.0).curvature_per_m;
  return true;
}

int run_envelope_data(const EnvelopeOptions& o) {
  const char* name = "envelope data";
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
  if (o.json) std::cout << j.dump(2) << '\n';
  else std::printf("tnr envelope data: %zu rows (%zu successes) over %zu nodes -> %s\n", rows.size(), ok, places.size(), o.out.c_str());
  return kExitOk;
}

double shipped_success_quality(const std::string& config) {
  return load_teach_repeat_settings(config_path(config, "teach_repeat.yaml")).repeat.min_inlier_ratio;
}

int run_envelope_train(const EnvelopeOptions& o) {
  const char* name = "envelope train";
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
  try {
    m.success_quality = o.success_quality >= 0 ? o.success_quality : shipped_success_quality(o.config);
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
  if (o.json) std::cout << j.dump(2) << '\n';
  else std::printf("tnr envelope train: %zu rows (%s), log marginal likelihood %.2f, l_a %.3g l_d %.3g l_c %.3g sigma_f %.3g sigma_n %.3g (%.1f s) -> %s\n",
                   rows.size(), o.descriptor.c_str(), m.log_likelihood, m.theta.l_a, m.theta.l_d, m.theta.l_c, m.theta.sigma_f,
                   m.theta.sigma_n, seconds, o.out.c_str());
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
    const bool predicted = success_probability(p, m.success_quality) >= 0.5;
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
  if (o.json) std::cout << j.dump(2) << '\n';
  else std::printf("tnr envelope eval: F1 %.3f (precision %.3f, recall %.3f), RMSE of y %.4f over %zu rows\n", f1, precision,
                   recall, rmse, rows.size());
  return kExitOk;
}

}  // namespace

void add_envelope_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<EnvelopeOptions>();
  CLI::App* app = root.add_subcommand("envelope", "The localisation envelope (seed 001): data, train, eval");
  app->require_subcommand(1);
  CLI::App* data = app->add_subcommand("data", "Training rows from a simulated repeat run (TRAJ.csv + ground truth)");
  data->add_option("--map", o->map, "The map the run localised against")->required();
  data->add_option("--traj", o->traj, "TRAJ.csv written by tnr repeat")->required();
  data->add_option("--truth", o->truth, "The repeat pass's groundtruth.csv")->required();
  data->add_option("--teach-truth", o->teach_truth, "The teach pass's groundtruth.csv")->required();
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
  CLI::App* eval = app->add_subcommand("eval", "F1, precision, recall and RMSE of a model on DATA.csv rows");
  eval->add_option("--model", o->model, "MODEL.json from tnr envelope train")->required();
  eval->add_option("--data", o->data, "DATA.csv files to test on")->required();
  eval->add_flag("--json", o->json, "Print the figures as one JSON object");
  commands.push_back({data, [o] { return run_envelope_data(*o); }});
  commands.push_back({train, [o] { return run_envelope_train(*o); }});
  commands.push_back({eval, [o] { return run_envelope_eval(*o); }});
}

}  // namespace tnr::tools
