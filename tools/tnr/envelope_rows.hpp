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

namespace tnr::tools {

struct EnvelopeRow {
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

}  // namespace tnr::tools
