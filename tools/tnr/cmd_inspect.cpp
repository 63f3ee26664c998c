// tnr inspect MAP [--json] [--nodes NODES.csv]
// What a *.tnrmap holds: nodes, edges, route length and node spacing (from the edges), file
// size and bytes per node, metadata, the envelope's corridors. --nodes writes each node's
// id, scan time and pose T_map_sensor (x, y, z, roll, pitch, yaw as groundtruth.csv has them). Every node blob is read and its checksum verified, so a
// clean inspect means the whole map loads; a corrupt map exits 2 with the reason.
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "tnr/atomic_file.hpp"
#include "tnr/cli_support.hpp"
#include "tnr/rpy.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::tools {
namespace {

struct InspectOptions {
  std::string map, nodes_csv;
  bool json = false;
};

// NODES.csv: id,t,x,y,z,roll,pitch,yaw (m, rad; %.9f: the record clock's nanoseconds).
std::string nodes_csv(const mapping::MapReader& reader) {
  std::string s = "id,t,x,y,z,roll,pitch,yaw\n";
  char line[256];
  for (const mapping::NodeInfo& n : reader.nodes()) {
    const Eigen::Vector3d p = n.pose.translation(), a = rpy_of(n.pose.linear());
    std::snprintf(line, sizeof line, "%u,%.9f,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f\n", n.id, n.time_s, p.x(), p.y(), p.z(), a.x(),
                  a.y(), a.z());
    s.append(line);
  }
  return s;
}

// Long text values (configuration files) are summarised in the text output.
std::string brief(const std::string& v) {
  const std::size_t nl = v.find('\n');
  if (nl == std::string::npos || nl + 1 == v.size()) return v.substr(0, nl);
  return v.substr(0, nl) + " ... (" + std::to_string(v.size()) + " bytes)";
}

int run_inspect(const InspectOptions& o) {
  const char* name = "inspect";
  mapping::MapReader reader;
  if (auto s = reader.open(o.map); !s) return fail(name, kExitUsage, with_path(o.map, s.error));
  if (auto s = mapping::verify_nodes(reader); !s) return fail(name, kExitUsage, with_path(o.map, s.error));
  std::uint64_t points = 0, raw_points = 0, blob_bytes = 0;
  for (const auto& info : reader.nodes()) {
    points += info.points;
    raw_points += info.raw_points;
    blob_bytes += info.blob_bytes;
  }
  const auto route = mapping::route_stats(reader.edges());
  const std::size_t nodes = reader.nodes().size();
  const double per_node = nodes ? static_cast<double>(reader.file_bytes()) / static_cast<double>(nodes) : 0.0;
  const auto kv = reader.metadata().to_key_values();
  if (std::string error; !o.nodes_csv.empty() && !write_file_atomically(o.nodes_csv, nodes_csv(reader), error))
    return fail(name, kExitRuntime, error);
  const auto& corridors = reader.metadata().corridors;
  double left_min = 1e300, right_min = 1e300, left_mean = 0, right_mean = 0;
  for (const auto& c : corridors) {
    if (!reader.find(c.node)) return fail(name, kExitUsage, o.map + ": metadata 'corridors' names node " + std::to_string(c.node) + ", which the map lacks");
    left_min = std::min(left_min, c.left_m), right_min = std::min(right_min, c.right_m);
    left_mean += c.left_m / static_cast<double>(corridors.size());
    right_mean += c.right_m / static_cast<double>(corridors.size());
  }

  if (o.json) {
    nlohmann::json j;
    j["map"] = o.map;
    j["format_version"] = reader.format_version();
    j["nodes"] = nodes;
    j["edges"] = reader.edges().size();
    j["route_length_m"] = route.length_m;
    j["spacing_mean_m"] = route.spacing_mean_m;
    j["spacing_min_m"] = route.spacing_min_m;
    j["spacing_max_m"] = route.spacing_max_m;
    j["file_bytes"] = reader.file_bytes();
    j["bytes_per_node"] = per_node;
    j["points"] = points;
    j["raw_points"] = raw_points;
    j["blob_bytes"] = blob_bytes;
    // A pruned map keeps the route as taught (repeat's cross-track is measured from it); 0: dense.
    j["taught_path_points"] = reader.metadata().taught_path.size();
    j["taught_path_spans"] = reader.metadata().taught_path_spans.size();
    if (!corridors.empty()) {  // the envelope (seed 001): `tnr envelope predict --write-map`
      nlohmann::json per_node = nlohmann::json::array();
      for (const auto& c : corridors) per_node.push_back({{"node", c.node}, {"left_m", c.left_m}, {"right_m", c.right_m}});
      j["corridors"] = {{"count", corridors.size()}, {"level", reader.metadata().corridor_level},
                        {"model", reader.metadata().corridor_model}, {"left_min_m", left_min}, {"left_mean_m", left_mean},
                        {"right_min_m", right_min}, {"right_mean_m", right_mean}, {"nodes", per_node}};
    }
    if (nodes) {
      j["first_time_s"] = reader.nodes().front().time_s;
      j["last_time_s"] = reader.nodes().back().time_s;
    }
    j["metadata"] = kv;
    print_json(j);
    return kExitOk;
  }
  std::cout << o.map << ": tnrmap format " << reader.format_version() << ", " << nodes << " nodes, "
            << reader.edges().size() << " edges, all checksums good\n"
            << "route " << route.length_m << " m; node spacing mean " << route.spacing_mean_m << " m, min "
            << route.spacing_min_m << " m, max " << route.spacing_max_m << " m\n"
            << "points " << points << " (raw " << raw_points << "); file " << reader.file_bytes() << " bytes, "
            << static_cast<std::uint64_t>(per_node) << " bytes per node\n";
  if (!corridors.empty())
    std::cout << "envelope: " << corridors.size() << " of " << nodes << " nodes have a corridor at P >= "
              << reader.metadata().corridor_level << " (" << reader.metadata().corridor_model << "): left mean "
              << left_mean << " m, min " << left_min << " m; right mean " << right_mean << " m, min " << right_min << " m\n";
  for (const auto& [k, v] : kv) std::cout << "  " << k << ": " << brief(v) << '\n';
  return kExitOk;
}

}  // namespace

void add_inspect_command(CLI::App& root, CommandList& commands) {
  auto o = std::make_shared<InspectOptions>();
  CLI::App* app = root.add_subcommand("inspect", "Describe and verify a topometric map (*.tnrmap)");
  app->add_option("map", o->map, "The map file")->required();
  app->add_flag("--json", o->json, "Print one JSON object on stdout");
  app->add_option("--nodes", o->nodes_csv, "Write NODES.csv: id,t,x,y,z,roll,pitch,yaw (T_map_sensor of each node)");
  commands.push_back({app, [o] { return run_inspect(*o); }});
}

}  // namespace tnr::tools
