// The net-strain arrest criterion (docs/arrest.md): a packing has arrested when the cell's net
// deformation over a window much longer than the cell's elastic oscillation is below a rate
// threshold, in both its shear and its volume.
//
// Why not the paper's criterion alone (measure/arrest.hpp, gamma_dot of each output interval
// below 1e-9): an arrested packing is an elastic solid, and the heavy cell rings about its
// shape with a period of ~350 tau0 (omega_g = 0.1) and a strain amplitude of ~4e-6, so the
// interval means stay at 1e-8 - 1e-7 unless a shear drag damps the ringing; the crossing of 1e-9
// then waits for the drag, not for the packing. Over a window W the ringing moves the net strain
// by at most twice its amplitude, so its net rate is below ~2 A / W, while a flow's grows with
// the flow: the window's mean velocity gradient tells the two apart with no drag.
//
// The state is plain data (NetStrainState) so that a checkpoint holds it as it is; the functions
// below advance it.
#pragma once

#include <deque>
#include <optional>
#include <span>

#include "core/types.hpp"

namespace flowarrest {

struct NetStrainSpec {
  double window = 1000.0;        // tau0
  double threshold = 1e-8;       // net rates below this (1/tau0): arrested
  double flow_threshold = 1e-6;  // a run that ends with a window at or above this: flowing
  // The strain tolerance of the back-dating (plateau_start): a quantity of its own rather than
  // the net strain the criterion allows in a window (threshold * window), so that the window can
  // change without changing what t_stop means.
  double plateau_tolerance = 2e-5;
};

// The cell's net rate of deformation over [t_start, t_end]: gamma_dot and tr(D) of the mean
// velocity gradient.
struct WindowRate {
  double t_start = 0.0;
  double t_end = 0.0;
  double shear_rate = 0.0;
  double volumetric_rate = 0.0;
};

// The integral of L dt up to time t (as the stress-controlled integrator accumulates it).
struct StrainSample {
  double t = 0.0;
  Mat3 integral = Mat3::Zero();
};

struct NetStrainState {
  std::optional<double> t_arrest;         // end of the first window below the threshold
  std::optional<WindowRate> last_window;  // the latest full window (once arrested: the one that
                                          // fired)
  // The samples a window still needs: the latest one at or before t - W, and those after it.
  std::deque<StrainSample> samples;
  bool arrested() const { return t_arrest.has_value(); }
};

// Throws InputError naming the field unless window > 0, 0 < threshold <= flow_threshold and
// plateau_tolerance > 0 (all finite).
void validate(const NetStrainSpec& spec);

// The next sample, in time order (throws InputError unless t increases). Once a full window lies
// behind t its rates are computed; the first window with both |rates| below the threshold sets
// t_arrest = t. After that the state does not change.
void observe(NetStrainState& state, const NetStrainSpec& spec, const StrainSample& sample);

// The arrest time back-dated to the start of the final strain plateau: the earliest sample time
// from which the strain sym(integral) stays within `tolerance` of its last value, in shear
// (gamma of the difference) and in volume (|tr| of the difference). t and integral: the history
// up to the end, in time order. Returns the last time if the last two samples already differ by
// more; nullopt for an empty history.
std::optional<double> plateau_start(std::span<const double> t, std::span<const Mat3> integral,
                                    double tolerance);

}  // namespace flowarrest
