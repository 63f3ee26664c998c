#pragma once
// A trained envelope model (MODEL.json): the descriptor it was trained with, theta, eq. (7)'s
// value, the quality a success needs and the training set itself (a GP predicts from its data).
#include <filesystem>
#include <optional>
#include <string>

#include "tnr/localisation/envelope/appearance.hpp"
#include "tnr/localisation/envelope/corridor.hpp"
#include "tnr/localisation/envelope/gaussian_process.hpp"
#include "tnr/envelope_rows.hpp"

namespace tnr::tools {

struct EnvelopeModel {
  RowTarget target = RowTarget::Repeat;  // what it predicts: repeat scans (a corridor) or LOCALISES pairs (prune)
  loc::envelope::Descriptor descriptor = loc::envelope::Descriptor::ClassHistogram;
  loc::envelope::Theta theta;
  double log_likelihood = 0;
  double success_quality = 0.8;  // y at or above this: the acceptance test passes (repeat.min_inlier_ratio)
  loc::envelope::TrainingSet data;
};

bool save_envelope_model(const std::filesystem::path& file, const EnvelopeModel& m, std::string& error);
// Refused with the reason: not JSON, a key missing or of the wrong kind, a non-finite or
// non-positive theta, rows of the wrong width for the descriptor.
bool load_envelope_model(const std::filesystem::path& file, EnvelopeModel& m, std::string& error);

}  // namespace tnr::tools
