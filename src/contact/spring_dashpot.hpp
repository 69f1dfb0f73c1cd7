// The spring-dashpot contact with Coulomb friction and a tangential spring that both of the
// engine's models are (Silbert et al. 2001; LAMMPS pair gran/hooke/history and
// gran/hertz/history): a Hookean law whose stiffnesses and damping are all multiplied by a
// factor s of the pair's geometry, s = 1 for Hooke, s = sqrt(delta R_i R_j / (R_i + R_j)) for
// Hertz-Mindlin (contact/hertz_history.hpp).
//
// Equations (physics.md "Contact model"), for spheres i, j with r_ij = r_i - r_j, n = r_ij / r,
// overlap delta = R_i + R_j - r > 0 and m_eff = m_i m_j / (m_i + m_j):
//   normal:      F_n = s (kn delta - m_eff gamma_n v_n) n,          v_n = v_ij . n
//   sliding:     w = v_t - (R_i omega_i + R_j omega_j) x n,         v_t = v_ij - v_n n
//   history:     xi += w dt, then xi -= (xi . n) n   (rotates the spring into the tangent plane)
//   tangential:  F_t = s (-kt xi - m_eff gamma_t w), capped at mu_s |F_n|; when capped, xi is
//                reset so that s (-kt xi - m_eff gamma_t w) equals the capped force
//   torques:     T_i = -R_i n x F_t, T_j = -R_j n x F_t; the force on j is -(F_n + F_t).
#pragma once

#include <cmath>

#include "contact/contact_model.hpp"
#include "core/types.hpp"

namespace flowarrest {

struct SpringDashpotParameters {
  double kn = 1.0;
  double kt = 1.0;
  double gamma_n = 0.5;  // rate, multiplied by m_eff
  double gamma_t = 0.25;
  double mu_s = 1.0;
  // LAMMPS' limit_damping: a normal force that damping would make attractive is set to zero.
  bool limit_damping = false;
};

namespace detail {

// What a model's `scale_of(overlap, R_i, R_j)` returns to the law.
struct LawScale {
  double s;              // the factor of every stiffness and damping
  double energy_normal;  // the normal spring's energy over kn delta^2 / 2
};

// The law for a touching pair. Written without branches (the Coulomb cap and limit_damping are
// selects) so that a loop over contacts vectorises (contact/pair_forces.hpp). `Scale` computes s
// from the overlap and the radii; for s = 1 every product with it is exact, so that the Hookean
// law is bit for bit what it would be written without it. `energy_normal` is the normal
// spring's energy over kn delta^2 / 2 (1 for Hooke, 4 s / 5 for Hertz).
template <class Scale>
[[gnu::always_inline]] inline ContactForce spring_dashpot(const SpringDashpotParameters& c,
                                                          const ContactGeometry& g, Vec3& xi,
                                                          bool update_history, double dt,
                                                          Scale&& scale_of) {
  const double r = g.r;
  const Vec3 n = g.n;
  const double overlap = g.radius_i + g.radius_j - r;
  const auto [s, energy_normal] = scale_of(overlap, g.radius_i, g.radius_j);

  const double v_n = g.v_ij.dot(n);
  const Vec3 v_t = g.v_ij - v_n * n;
  const Vec3 w = v_t - g.spin_sum.cross(n);

  const double elastic_normal = s * (c.kn * overlap - g.m_eff * c.gamma_n * v_n);
  const double normal = c.limit_damping && elastic_normal < 0.0 ? 0.0 : elastic_normal;

  if (update_history) {
    xi += w * dt;
    xi -= xi.dot(n) * n;
  }
  const Vec3 f_trial = s * (-c.kt * xi - g.m_eff * c.gamma_t * w);
  const double limit = c.mu_s * std::abs(normal);
  // Compared squared; the square root matters only for the (rare) sliding contacts.
  const double f_trial_sq = f_trial.squaredNorm();
  const bool sliding = f_trial_sq > limit * limit;
  // As LAMMPS: a contact with no spring yet (first touch at setup) whose damping alone exceeds
  // the Coulomb limit carries no tangential force.
  const bool has_spring = xi.squaredNorm() != 0.0;
  const double cap = !sliding ? 1.0 : has_spring ? limit / std::sqrt(f_trial_sq) : 0.0;
  const Vec3 f_t = cap * f_trial;
  // A capped spring is reset so that s (-kt xi - m_eff gamma_t w) equals the capped force (s
  // cancels). (Nested selects of single conditions: a loop over contacts vectorises only so.)
  const Vec3 damping_part = (g.m_eff * (c.gamma_t / c.kt)) * w;
  const Vec3 capped = cap * (xi + damping_part) - damping_part;
  xi = Vec3(sliding ? (has_spring ? capped.x() : xi.x()) : xi.x(),
            sliding ? (has_spring ? capped.y() : xi.y()) : xi.y(),
            sliding ? (has_spring ? capped.z() : xi.z()) : xi.z());

  // T_i = -R_i n x F_t = R_i (-(n x F_t)), bitwise: a negation is exact.
  return ContactForce{
      normal * n + f_t, -n.cross(f_t), normal,
      energy_normal * (0.5 * c.kn * overlap * overlap) + s * (0.5 * c.kt * xi.squaredNorm())};
}

}  // namespace detail
}  // namespace flowarrest
