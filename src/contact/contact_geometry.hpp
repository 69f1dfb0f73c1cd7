// The geometry of a pair of spheres as the contact models see it, and the few quantities that
// the force loop's scalar and vectorised stages (contact/pair_forces.hpp) and the measurements
// must compute identically: their roundings are spelled out here, fused multiply-adds where the
// target has them (as the compiler would contract the plain expressions), and the vectorised
// stages repeat them lane by lane (checked bit for bit by tests/unit/pair_forces_test.cpp).
//
// Contact is the overlap of the spheres, r < R_i + R_j, for every model (physics.md: contacts
// are the pairs with delta > 0), so the vectorised selection can test it without the model.
#pragma once

#include <cmath>
#include <cstddef>

#include "core/types.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// |r|^2 (in the order in which GCC contracts Eigen's squaredNorm(), which the engine used
// before).
inline double squared_length(const Vec3& r) {
#ifdef __FMA__
  return std::fma(r.x(), r.x(), std::fma(r.z(), r.z(), r.y() * r.y()));
#else
  return r.x() * r.x() + r.y() * r.y() + r.z() * r.z();
#endif
}

// Whether spheres of radii R_i, R_j at squared distance r_sq overlap. Tested on r^2, which the
// caller has anyway, so that no square root is taken for the pairs that do not touch.
inline bool spheres_overlap(double r_sq, double radius_i, double radius_j) {
  const double contact = radius_i + radius_j;
  return r_sq < contact * contact;
}

// A sphere's torque from a contact, R times ContactForce::torque_per_radius, rounded before it is
// added to the sphere's sum: the empty asm hides the product from the compiler, which would fuse
// it into the addition (one rounding) in some of the force loop's versions and not in others.
inline double rounded(double x) {
  asm("" : "+x"(x));
  return x;
}
inline Vec3 contact_torque(double radius, const Vec3& torque_per_radius) {
  return Vec3(rounded(radius * torque_per_radius.x()), rounded(radius * torque_per_radius.y()),
              rounded(radius * torque_per_radius.z()));
}

// R_i omega_i + R_j omega_j (R_j omega_j fused into the sum).
inline Vec3 spin_sum(double radius_i, const Vec3& omega_i, double radius_j, const Vec3& omega_j) {
#ifdef __FMA__
  const Vec3 first = radius_i * omega_i;
  return Vec3(std::fma(radius_j, omega_j.x(), first.x()),
              std::fma(radius_j, omega_j.y(), first.y()),
              std::fma(radius_j, omega_j.z(), first.z()));
#else
  return radius_i * omega_i + radius_j * omega_j;
#endif
}

// The distance r = |r_ij| and the unit normal n = r_ij / r of a pair whose |r_ij|^2 is r_sq: a
// square root, one division and three products, made so by every stage that computes them. The
// force loop's selection computes them for its candidates, lane by lane (contact/
// select_touching.hpp): there the square root and the division cost less than in the model's
// loop, which is bound by its arithmetic (docs/performance.md).
struct ContactNormal {
  double r;
  Vec3 n;
};
inline ContactNormal contact_normal(const Vec3& r_ij, double r_sq) {
  const double r = std::sqrt(r_sq);
  const double r_inv = 1.0 / r;
  return {r, r_ij * r_inv};
}

struct ContactGeometry {
  Vec3 r_ij;  // r_i - r_j, nearest image
  double radius_i, radius_j;
  double m_eff;
  Vec3 v_ij;  // v_i - v_j
  // R_i omega_i + R_j omega_j: the spins add -(spin_sum x n) to the relative velocity at the
  // contact. (Summed where the inputs are gathered: the force loop then moves three numbers per
  // contact instead of six.)
  Vec3 spin_sum;
  double r;  // |r_ij|
  Vec3 n;    // r_ij / r (contact_normal())
};

// The geometry of the listed pair (i, j) at separation r_ij (r_i - r_j at the listed image), from
// the spheres' state as stored; `affine_flow` is added to the relative velocity (the cell's
// L r_ij when contacts see the affine flow, else zero).
inline ContactGeometry contact_geometry(const Particles& p, std::size_t i, std::size_t j,
                                        const Vec3& r_ij, const Vec3& affine_flow = Vec3::Zero()) {
  const ContactNormal normal = contact_normal(r_ij, squared_length(r_ij));
  return ContactGeometry{r_ij,
                         p.radius[i],
                         p.radius[j],
                         p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
                         p.velocity[i] - p.velocity[j] + affine_flow,
                         spin_sum(p.radius[i], p.omega[i], p.radius[j], p.omega[j]),
                         normal.r,
                         normal.n};
}

}  // namespace flowarrest
