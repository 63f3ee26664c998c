#pragma once
// The topometric map of teach and repeat (seed 000, Section II): a chain of nodes, each a local
// map taken at one place on the taught route, joined by edges, each the relative transform
// between two nodes. A dense teach map has a node every ~0.2 m; pruning keeps a subset and
// recomputes the edges between the kept nodes by compounding (seed 000 eq. 3).
//
// These are plain value types: the store (map_store.hpp) writes and reads them, teach fills
// them, prune and repeat consume them. Nothing here does I/O.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tnr/mapping/feature_cloud.hpp"

namespace tnr::mapping {

struct MapNode {
  std::uint32_t id = 0;   // unique in a map; teach numbers them 0, 1, 2, ... along the route
  double time_s = 0;      // when the node's scan was taken (record clock, seconds)
  // The node's pose estimate in the map frame (T_map_node): teach's odometry chain; the
  // localiser works relative to nodes, so this is for display, route length and the tracker.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // The local map: classified points in the node's sensor frame, as the class-aware ICP uses
  // them (seed 002 eq. 4), with each point's height variance.
  FeatureCloud local_map;
  // Optional: the raw scan points (sensor frame), for re-classifying with another mapper
  // configuration later. Empty = not stored (the usual case: it about doubles a node's size).
  std::vector<Eigen::Vector3f> raw_points;
};

// An edge: the pose of node `to` in the frame of node `from` (seed 000's ^from_to T), as ICP
// between the two nodes' scans found it, with the 6x6 covariance of that estimate, ordered
// (x, y, z, roll, pitch, yaw) in the `from` frame. Teach writes one edge per consecutive pair.
struct MapEdge {
  std::uint32_t from = 0;
  std::uint32_t to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

// A node's localisation envelope (seed 001): how far either side of the taught path (metres,
// left positive, both >= 0) the envelope model predicts that repeat still localises against
// the node with at least the map's `corridor_level` probability. `tnr envelope predict
// --write-map` stores them; repeat's off-path rule and tracker keep inside them.
struct NodeCorridor {
  std::uint32_t node = 0;
  double left_m = 0;
  double right_m = 0;
};

// How the map was made. The named fields are what every map carries; `extra` holds anything
// else a tool wants to keep (key -> value, free text). All of it is stored as text.
struct MapMetadata {
  std::string sensor = "velodyne-hdl32e";
  // T_base_sensor: the sensor's pose on the robot base (the extrinsic the map was taught with).
  Eigen::Matrix4d extrinsic = Eigen::Matrix4d::Identity();
  std::string icp_config;        // the ICP configuration text (YAML) teach used
  std::string elevation_config;  // the elevation mapper configuration text (YAML) teach used
  std::string teach_date;        // ISO 8601, UTC, e.g. "2026-12-14T10:31:00Z"
  std::string tnr_version;       // the tnr that wrote the map
  std::vector<std::string> source_captures;  // the captures / live sources the teach pass read
  // The taught route in the map frame (x, y of every dense node, in order), which a pruned map
  // keeps although it drops most of the nodes: repeat's cross-track and along-track are offsets
  // from the route the robot drove, not from the chords between the kept nodes (which cut every
  // bend by up to metres). Empty in a dense map: there the nodes themselves are the route.
  std::vector<Eigen::Vector2d> taught_path;
  // Where each node's stretch of taught_path begins (one index per node, ascending, the first
  // 0). A pruned map draws each stretch as its node saw it: the dense nodes up to the next kept
  // node where LOCALISES's ICP put them from this one, so repeat, localised against a node,
  // reads its cross-track off that node's stretch only (the stretches meet with a jump: the
  // teach chain's drift between two kept nodes). Empty: the whole path is one stretch.
  std::vector<std::size_t> taught_path_spans;
  // The envelope, one corridor per node in the nodes' order (empty: none predicted; repeat then
  // uses the pruning ellipsoid's y semi-axis), the success probability its edges stand for and
  // the model that predicted it (its file name).
  std::vector<NodeCorridor> corridors;
  double corridor_level = 0;
  std::string corridor_model;
  std::map<std::string, std::string> extra;

  // The metadata as the store keeps it: one key/value pair per field ("sensor", "extrinsic"
  // (16 numbers, row-major, %.17g so it reads back bit-exact), "config.icp",
  // "config.elevation", "teach_date", "tnr_version", "source_captures" (one per line),
  // "taught_path" ("x y" per line, %.17g; absent when empty), "taught_path_spans" (one index
  // per line; absent when empty), "corridors" ("node left right" per line; absent when empty,
  // as are "corridor.level" and "corridor.model") and "extra.KEY" for each extra entry).
  std::map<std::string, std::string> to_key_values() const;
  // The reverse; false (with `error`) when a named field does not parse. Unknown keys that
  // are not "extra.*" are kept in `extra` under their own name, so newer writers' keys survive.
  static bool from_key_values(const std::map<std::string, std::string>& kv, MapMetadata& out, std::string& error);
};

// A whole map in memory (small maps, prune's output, tests). Large maps are read node by node
// with MapReader instead.
struct TopometricMap {
  MapMetadata metadata;
  std::vector<MapNode> nodes;
  std::vector<MapEdge> edges;
};

// Route figures from the edges: length is the sum of the edges' translations; spacing is the
// mean / min / max of those translations (0 without edges).
struct RouteStats {
  std::size_t edges = 0;
  double length_m = 0;
  double spacing_mean_m = 0;
  double spacing_min_m = 0;
  double spacing_max_m = 0;
};
RouteStats route_stats(const std::vector<MapEdge>& edges);

}  // namespace tnr::mapping
