#pragma once
// Training rows of the localisation envelope (seed 001, Section V-A): one per repeat scan,
// its node's appearance descriptors (every candidate, so one file serves each), the true
// signed cross-track offset d, the taught path's curvature c at the node, the quality y (the
// ICP's inlier ratio: what repeat's acceptance test judges) and whether the scan localised
// with its pose right (simulator truth). DATA.csv is this table.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tnr/localisation/envelope/appearance.hpp"
#include "tnr/localisation/envelope/gaussian_process.hpp"
#include "tnr/localisation/taught_path.hpp"
#include "tnr/mapping/map_store.hpp"

namespace tnr::tools {

// What the rows measure: repeat scans against their node (DATA.csv, the envelope proper), or
// LOCALISES pairs of a pruned map's graph (PAIRS.csv: `tnr prune --envelope`'s screen), where
// `offset_m` is the distance along the route from k to l, `quality` 1 when it localised and 0
// when not (`success` the same), `t` the id of l and `position_error_m` its max e_t.
enum class RowTarget : std::uint8_t { Repeat, Localises };
const char* to_string(RowTarget t) noexcept;  // "repeat", "localises" (MODEL.json's "target")

struct EnvelopeRow {
  RowTarget target = RowTarget::Repeat;
  double t = 0;
  std::uint32_t node = 0;
  double offset_m = 0;          // d: true, signed, positive left
  double curvature_per_m = 0;   // c: of the taught path at the node, signed, left positive
  double quality = 0;           // y: the inlier ratio (0 when no ICP ran)
  bool success = false;         // localised (acceptance test passed) and within max error of the truth
  double position_error_m = -1; // against the truth, relative to the node (-1: not localised)
  // The node's appearance by every candidate descriptor, indexed by loc::envelope::Descriptor.
  std::array<std::vector<double>, loc::envelope::kDescriptorCount> appearance;

  const std::vector<double>& appearance_by(loc::envelope::Descriptor d) const noexcept {
    return appearance[static_cast<std::size_t>(d)];
  }
};

bool write_envelope_rows(const std::string& file, const std::vector<EnvelopeRow>& rows, std::string& error);
bool read_envelope_rows(const std::string& file, std::vector<EnvelopeRow>& rows, std::string& error);

// The GP's inputs x = [a, d, c] (eq. 1) and outputs y of these rows, with descriptor `d`.
loc::envelope::TrainingSet training_set(const std::vector<EnvelopeRow>& rows, loc::envelope::Descriptor d);

// Where node `index` sits on the map's taught path: its own stretch (a pruned map has one per
// node) and its along-track station there.
struct NodeStation {
  std::size_t span = 0;
  double along_m = 0;
};
NodeStation node_station(const mapping::MapReader& reader, const loc::TaughtPath& route, std::size_t index);

// What a row takes from its node: the appearance by every descriptor (of the local map as the
// map stores it) and the taught path's curvature there (over 2 m of path).
bool describe_node(mapping::MapReader& reader, const loc::TaughtPath& route, std::size_t index, EnvelopeRow& place,
                   std::string& error);
// The distance along the chain (mapping::chain_edges) from the first node to each node; the
// straight lines between the nodes' positions where the map is not a chain.
std::vector<double> chain_distances(const mapping::MapReader& reader);

}  // namespace tnr::tools
