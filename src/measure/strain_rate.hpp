// The cell's rate of deformation (physics.md "Measurements"): the velocity gradient
// L = dH/dt H^-1, the strain-rate tensor D = (L + L^T)/2 and the shear rate
// gamma_dot = sqrt(D_dev : D_dev / 2), where D_dev = D - tr(D)/3 I. Simple shear at rate g
// (L = g e1 e2) gives gamma_dot = g/2.
//
// L is a property of the lattice's motion, so it does not change when the cell is flipped
// (H -> H M with M constant gives dH/dt H^-1 unchanged). Means over an interval come from the
// integral of L dt, which the stress-controlled integrator accumulates step by step.
#pragma once

#include "core/types.hpp"

namespace flowarrest {

// Output times are sums of steps, so two times meant to be equal (an interval's end, a window's
// start) differ by round-off: the arrest criteria match them within this fraction of the span
// compared.
inline constexpr double relative_time_tolerance = 1e-9;

struct StrainRate {
  Mat3 velocity_gradient = Mat3::Zero();  // L
  Mat3 strain_rate = Mat3::Zero();        // D = sym(L)
  double volumetric_rate = 0.0;           // tr(D) = dV/dt / V
  double shear_rate = 0.0;                // gamma_dot = sqrt(D_dev : D_dev / 2)
};

StrainRate strain_rate(const Mat3& velocity_gradient);

// The mean rate over [t0, t1] from the integrals of L dt up to t0 and up to t1.
// Throws InputError unless duration > 0.
StrainRate mean_strain_rate(const Mat3& integral_at_start, const Mat3& integral_at_end,
                            double duration);

// gamma_dot of a strain-rate tensor (symmetric part taken).
double shear_rate(const Mat3& velocity_gradient);

}  // namespace flowarrest
