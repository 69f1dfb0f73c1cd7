// Upper bounds on the largest non-affine displacements since the neighbour list's build and since
// the candidates' choice (neighbor/neighbor_list.hpp, Staleness), carried from drift to drift, so
// that a drift need not measure the displacements while the bounds alone prove the list and the
// candidates fresh. Measuring them cost 0.8 ns per particle-step at N = 10^4 (3% of a step,
// docs/performance.md); the bound needs the drift's largest speed only.
//
// Why it holds: with s_i a sphere's fractional position in the cell (o, H) before a drift and
// s_ref its reference, u_i = H (s_i - s_ref). The drift carries the sphere to the same fractional
// position in the cell (o', H') after it and adds its displacement dt v_i, stretched by at most
// `stretch` (1 in a fixed cell; integrate/stress_controlled.hpp drift_stretch()), so
//   u_i' = H' H^-1 u_i + (stretched dt v_i) + (round-off),  |u_i'| <= |H' H^-1| |u_i| + step
// with step = stretch dt max|v| plus a bound on the position's round-off. Every decision is still
// made on measured displacements whenever the bounds cannot exclude staleness, so the list is
// rebuilt and the candidates chosen at exactly the steps they would be with a measurement every
// step: the trajectory is the same, bit for bit.
#pragma once

#include "box/box.hpp"
#include "core/types.hpp"

namespace flowarrest {

// An upper bound on the spectral norm of m: sqrt(|m|_1 |m|_inf), the largest absolute column
// and row sums (exact for a diagonal m, within a few parts in 10^16 of the norm for a cell's
// step-to-step map, which is the identity plus a strain of order dt).
double spectral_norm_bound(const Mat3& m);

// A bound on the round-off of one computation with a position in the cell `box` (a drift's maps
// and added displacement, or a measured displacement): a generous multiple of the ulp of the
// cell's extent, within which the positions lie (plus displacements smaller than the skin).
double position_round_off(const Box& box);

class DisplacementBounds {
 public:
  // Bounds on max |u| since the build and since the choice; meaningful only when known().
  bool known() const { return known_; }
  double list() const { return list_; }
  double candidates() const { return candidates_; }
  // The last drift's step (stretch dt max|v| plus round-off), for guessing the next one's.
  double last_step() const { return last_step_; }

  // Nothing is known (the state was changed other than by drifts: set up, deformed, restored).
  void forget() { known_ = false; }
  // The displacements were measured (after drifted()): their maxima replace the bounds.
  void measured(double list_max, double candidate_max);
  // The list was built (both references are the present positions) or the candidates chosen.
  void built();
  void chosen() { candidates_ = 0.0; }
  // A drift from the cell `before` to `after` whose spheres moved by dt v with |v| <=
  // `max_speed`, stretched by at most `stretch`: its step is stretch dt max_speed plus the
  // round-off of the positions in the cell `after`.
  void drifted(const Box& before, const Box& after, double stretch, double dt, double max_speed);

 private:
  bool known_ = false;
  double list_ = 0.0, candidates_ = 0.0;
  double last_step_ = 0.0;
};

}  // namespace flowarrest
