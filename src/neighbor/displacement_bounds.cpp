#include "neighbor/displacement_bounds.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace flowarrest {

double spectral_norm_bound(const Mat3& m) {
  const Mat3 a = m.cwiseAbs();
  const double column = a.colwise().sum().maxCoeff();
  const double row = a.rowwise().sum().maxCoeff();
  // Rounded up: the products and the square root may each round down by half an ulp.
  return std::sqrt(column * row) * (1.0 + 8.0 * DBL_EPSILON);
}

double position_round_off(const Box& box) {
  // Each coordinate is rounded some five times by at most half an ulp of the largest number
  // involved.
  const double extent =
      box.origin().cwiseAbs().maxCoeff() + box.h().cwiseAbs().sum() + box.h().norm() + 1.0;
  return 64.0 * DBL_EPSILON * extent;
}

void DisplacementBounds::measured(double list_max, double candidate_max) {
  known_ = true;
  list_ = list_max;
  candidates_ = candidate_max;
}

void DisplacementBounds::built() {
  // The references are the positions as they are, up to the round-off of taking their fractional
  // coordinates, which each comparison covers (NeighborList::surely_fresh()).
  known_ = true;
  list_ = candidates_ = 0.0;
}

void DisplacementBounds::drifted(const Box& before, const Box& after, double stretch, double dt,
                                 double max_speed) {
  last_step_ = stretch * dt * max_speed * (1.0 + 8.0 * DBL_EPSILON) + position_round_off(after);
  if (!known_) return;
  const double growth = spectral_norm_bound(after.h() * before.h_inv());
  list_ = (growth * list_ + last_step_) * (1.0 + 4.0 * DBL_EPSILON);
  candidates_ = (growth * candidates_ + last_step_) * (1.0 + 4.0 * DBL_EPSILON);
}

}  // namespace flowarrest
