#pragma once
// The envelope as a decision (seed 001, Section IV-C): a prediction N(mean, variance) of the
// quality y (eq. 5-6) becomes the probability that the acceptance test passes, and a node's
// predictions across offsets become its corridor: the widest stretch around the taught path
// (d = 0) in which that probability stays at or above a level.
#include <span>

#include "tnr/localisation/envelope/gaussian_process.hpp"

namespace tnr::loc::envelope {

// P(y >= threshold) under N(p.mean, p.variance).
double success_probability(const Prediction& p, double threshold) noexcept;

struct Corridor {
  double left_m = 0;    // >= 0: the farthest offset left (positive d) still inside
  double right_m = 0;   // >= 0: the farthest offset right (negative d), as a distance
  bool on_path = false; // the taught path itself (the offset nearest 0) is inside
};

// `offsets_m` ascending, `p_success` beside them. The edges are grid offsets that pass (no
// interpolation past the last one that does): the corridor never claims an offset whose
// prediction was below the level. Not on the path: both edges 0.
Corridor corridor_from(std::span<const double> offsets_m, std::span<const double> p_success, double level) noexcept;

}  // namespace tnr::loc::envelope
