// Dijkstra over the localisability graph (seed 000, Section III-B), with Boost.Graph.
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <limits>

#include "tnr/localisation/localisability_graph.hpp"

namespace tnr::loc {

std::vector<std::size_t> fewest_nodes_path(const LocalisabilityGraph& graph) {
  const std::size_t n = graph.nodes;
  if (n == 0) return {};
  if (n == 1) return {0};
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, boost::no_property,
                                      boost::property<boost::edge_weight_t, int>>;
  Graph g(n);
  // Directed k -> l (l > k): the robot localises against a node behind it (seed 000, III-B).
  for (const auto& [k, l] : graph.edges()) boost::add_edge(k, l, 1, g);

  std::vector<Graph::vertex_descriptor> predecessor(n);
  std::vector<int> distance(n, std::numeric_limits<int>::max());
  boost::dijkstra_shortest_paths(
      g, Graph::vertex_descriptor{0},
      boost::predecessor_map(boost::make_iterator_property_map(predecessor.begin(), boost::get(boost::vertex_index, g)))
          .distance_map(boost::make_iterator_property_map(distance.begin(), boost::get(boost::vertex_index, g))));

  // Consecutive links make the last node always reachable.
  std::vector<std::size_t> path;
  for (std::size_t v = n - 1;; v = predecessor[v]) {
    path.push_back(v);
    if (v == 0 || predecessor[v] == v) break;
  }
  return {path.rbegin(), path.rend()};
}

}  // namespace tnr::loc
