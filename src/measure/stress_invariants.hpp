// The contact stress of a contact network and the stress invariants p, tau, mu
// (physics.md "Measurements"; the paper's Eq. 0 and the text before it).
//
// Convention: compressive positive, as LAMMPS' pressure tensor, P = (1/V) sum_c r_c (x) f_c with
// r_c = r_i - r_j and f_c the force on i from j (the paper writes sigma = sum f (x) r, negative
// in compression: the same tensor up to sign and transposition).
#pragma once

#include <cmath>

#include "box/box.hpp"
#include "core/types.hpp"
#include "measure/contact_network.hpp"

namespace flowarrest {

// P = (1/V) sum_c r_c (x) F_c, F_c = f^n n + f^t, not symmetrised: P(a, b) = sum r_a F_b / V,
// so P(0, 1) is LAMMPS' pxy. O(Nc).
Mat3 contact_stress(const ContactNetwork& network, const Box& box);

struct StressInvariants {
  Mat3 deviator = Mat3::Zero();  // s = sym(P) - p I
  double pressure = 0.0;         // p = tr(P) / 3
  double shear = 0.0;            // tau = sqrt(s : s / 2)
  double ratio = 0.0;            // mu = tau / p (NaN when p = 0)
  // sqrt(W : W / 2) of W = (P - P^T) / 2. The contact stress is symmetric only on average (its
  // antisymmetric part is the net moment density of the tangential forces, which vanishes in
  // static equilibrium); s, tau and mu use the symmetric part, as a Cauchy stress, so that a
  // fluctuating couple does not count as shear. Reported to show how large the neglected part is.
  double antisymmetric = 0.0;
};

StressInvariants stress_invariants(const Mat3& stress);

// sqrt(X : X / 2), the norm in which tau and the fabric invariants are measured.
inline double half_norm(const Mat3& x) {
  return std::sqrt(0.5 * x.cwiseProduct(x).sum());
}
// X : Y.
inline double double_dot(const Mat3& x, const Mat3& y) {
  return x.cwiseProduct(y).sum();
}
inline Mat3 symmetric_part(const Mat3& x) {
  return 0.5 * (x + x.transpose());
}
inline Mat3 deviatoric_part(const Mat3& x) {
  return x - (x.trace() / 3.0) * Mat3::Identity();
}

}  // namespace flowarrest
