// Fabric tensors of the contact and force networks, their anisotropies, and the
// stress-force-fabric relation (physics.md "Measurements"; the paper's Eqs. 2-6).
//
// Over the Nc contacts, with unit normals n, normal forces f^n and tangential forces f^t:
//   R   = (1/Nc) sum n (x) n                                     A^c = (15/2) dev(R)
//   H^n = (1/Nc) sum f^n n (x) n / (1 + A^c : n n)   f0 = tr H^n,  A^n = (15/2) dev(H^n) / f0
//   H^t = (1/Nc) sum f^t (x) n / (1 + A^c : n n)                 A^t = 5 sym(H^t) / f0
// If the normals are distributed as P(n) = (1 + A^c:nn)/(4 pi) and the forces as
// f^n(n) = f0 (1 + A^n:nn), f^t_i(n) = f0 (A^t_ik n_k - (A^t:nn) n_i) (Eqs. 3-4), these are
// unbiased estimates of A^c, f0, A^n and A^t: the weight 1/(1 + A^c:nn) undoes the contact
// density, so that H^n and H^t are averages over the sphere, where
// <n_i n_j> = d_ij/3 and <n_i n_j n_k n_l> = (d_ij d_kl + d_ik d_jl + d_il d_jk)/15 give
// H^n = f0 (I/3 + (2/15) A^n) and H^t = f0 A^t / 5. (The weight uses the measured A^c, as
// LAMMPS does; f0 is the normal force averaged over directions, which differs from the mean
// over contacts by f0 (2/15) A^n:A^c.) tr(H^t) = 0 exactly, since f^t is normal to n, so
// sym(H^t) needs no deviatoric projection.
//
// Invariants of an anisotropy A against the stress deviator s (Eq. 6 and the text after it):
//   a = sign(A:s) sqrt(A:A/2) (the paper's second invariant, signed), and the projection
//   (A:s)/(2 tau) on the unit stress direction, which equals a when A and s are co-axial and
//   proportional, and for which the first-order relation mu = (2/5)(a_c + a_n + 3/2 a_t) holds
//   without co-axiality (see docs/measurements.md).
#pragma once

#include <limits>

#include "core/types.hpp"
#include "measure/contact_network.hpp"
#include "measure/stress_invariants.hpp"

namespace flowarrest {

struct FabricOptions {
  // Also build the tangential tensor as LAMMPS' compute fabric (force/tangential) does, from
  // the magnitude of the tangential force: H^t_L = (1/Nc) sum |f^t| n (x) n / (1 + A^c:nn),
  // A^t_L = 5 dev(H^t_L) / f0. It is not the A^t of Eq. 4 (it measures how the tangential force
  // magnitude varies with direction, not the tangential force field), so use it only to compare.
  bool lammps_tangential = false;
};

struct Anisotropy {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Mat3 tensor = Mat3::Constant(nan);  // A: symmetric, deviatoric
  double magnitude = nan;             // a = sign(A:s) sqrt(A:A/2) (sign +1 when A:s = 0)
  double projection = nan;            // (A:s)/(2 tau); NaN when tau = 0
  // Angle in radians, in [0, pi/2], between the major principal directions (eigenvector of the
  // largest eigenvalue) of A and of s; NaN when either largest eigenvalue is degenerate or
  // either tensor is isotropic to round-off (sqrt(A:A/2) <= 1e-12, tau <= 1e-12 p): an isotropic
  // tensor has no major direction. For s, compressive positive, the major direction is the most
  // compressive one.
  double coaxiality = nan;
};

// With no contacts, every tensor and invariant is NaN (and contacts is 0).
struct Fabric {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t contacts = 0;
  Mat3 contact_tensor = Mat3::Constant(nan);           // R
  Mat3 normal_force_tensor = Mat3::Constant(nan);      // H^n
  Mat3 tangential_force_tensor = Mat3::Constant(nan);  // H^t as summed (not symmetrised)
  double mean_normal_force = nan;                      // f0 = tr H^n
  // Smallest 1 + A^c:nn over the contacts: where it is not well above 0 the second-order
  // expansion of P(n) does not describe the contacts and the weighted tensors mean little.
  double min_weight_denominator = nan;
  Anisotropy contact;     // A^c
  Anisotropy normal;      // A^n
  Anisotropy tangential;  // A^t
  // Only with FabricOptions::lammps_tangential.
  bool has_lammps_tangential = false;
  Mat3 lammps_tangential_force_tensor = Mat3::Constant(nan);  // H^t_L
  Anisotropy lammps_tangential;                               // A^t_L
};

// O(Nc), two passes (A^c is needed for the weights). Allocates nothing.
Fabric fabric(const ContactNetwork& network, const StressInvariants& stress,
              const FabricOptions& options = {});

// The invariants of a symmetric deviatoric tensor against the stress.
Anisotropy anisotropy(const Mat3& tensor, const StressInvariants& stress);

// Angle in [0, pi/2] between the eigenvectors of the largest eigenvalues of sym(a) and sym(b);
// NaN when either largest eigenvalue is degenerate (relative gap below 1e-12) or the tensor is 0.
double coaxiality_angle(const Mat3& a, const Mat3& b);

// The scaled anisotropies a_c* = (2/5) a_c / mu, a_n* = (2/5) a_n / mu, a_t* = (3/5) a_t / mu,
// their sum (1 where Eq. 6 holds), and the stress ratio Eq. 6 predicts,
// (2/5)(a_c + a_n + (3/2) a_t).
struct ScaledAnisotropies {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double contact = nan;
  double normal = nan;
  double tangential = nan;
  double sum = nan;
  double predicted_ratio = nan;
};

struct StressForceFabric {
  double ratio = std::numeric_limits<double>::quiet_NaN();  // mu = tau / p of the stress
  ScaledAnisotropies magnitude;   // from a = sign(A:s) sqrt(A:A/2) (the paper's form)
  ScaledAnisotropies projection;  // from (A:s)/(2 tau)
};

StressForceFabric stress_force_fabric(const Fabric& fabric, const StressInvariants& stress);

}  // namespace flowarrest
