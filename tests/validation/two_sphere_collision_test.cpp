// Two-sphere collisions against the closed-form solutions of the contact model (physics.md
// "Contact model"): the normal damped oscillator (restitution and contact duration), Coulomb
// sliding (tangential impulse = mu_s times the integral of the normal force), sticking (the
// tangential damped oscillator of the contact point) and the momentum balances.
//
// The spheres fly in a large periodic cube, so that they meet once and no image interferes.
// Forces and impulses are read after every step (the force of a step acts for dt in velocity
// Verlet, so the sum of dt F over the steps is exactly the momentum change).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include "box/box.hpp"
#include "contact/hooke_history.hpp"
#include "measure/energy.hpp"
#include "particles/particles.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

constexpr double pi = 3.14159265358979323846;

struct Sphere {
  double diameter;
  double density;
  Vec3 position;
  Vec3 velocity;
};

// What a collision did, measured from outside the engine.
struct Collision {
  double t_start = -1.0, t_end = -1.0;  // contact start and end, interpolated between steps
  double mass[2], inertia[2], radius[2];
  Vec3 velocity_before[2], velocity_after[2], omega_after[2];
  Vec3 n_first, n_last;  // contact normal (from 2 to 1) at the first and last contact step
  double max_overlap = 0.0;
  // Per contact step: normal component N and tangential magnitude |F_t| of the force on 1.
  std::vector<double> normal, tangential;
  // Angular momentum of the pair about the initial midpoint, before and after, and the time
  // integral of the torque that the torque arms R_i (instead of the distances from the centres
  // to the contact point, which sum to R_1 + R_2 - overlap) leave on the pair:
  // sum over steps of dt * (r - R_1 - R_2) n x F_t.
  Vec3 angular_before, angular_after, arm_defect = Vec3::Zero();
};

std::size_t index_of(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  ADD_FAILURE() << "no particle with id " << id;
  return 0;
}

Vec3 unwrapped(const State& s, std::size_t i) {
  return s.particles.position[i] + s.box.image_shift(s.particles.image[i]);
}

Vec3 angular_momentum(const State& s, const Vec3& about) {
  const Particles& p = s.particles;
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    l += (unwrapped(s, i) - about).cross(p.mass[i] * p.velocity[i]) + p.inertia[i] * p.omega[i];
  }
  return l;
}

Collision collide(const Sphere& a, const Sphere& b, const HookeHistory& model, double dt) {
  State state{Box::cube(20.0), Particles{}, 0};
  state.particles.add(1, a.diameter, a.density, a.position);
  state.particles.add(2, b.diameter, b.density, b.position);
  state.particles.velocity[0] = a.velocity;
  state.particles.velocity[1] = b.velocity;
  SimulationSpec spec;
  spec.contact = model;
  spec.dt = dt;
  Simulation sim(state, spec);
  sim.setup();

  Collision c;
  const Vec3 about = 0.5 * (a.position + b.position);
  c.angular_before = angular_momentum(sim.state(), about);
  const double contact = 0.5 * (a.diameter + b.diameter);
  auto separation = [&] {
    const Particles& p = sim.state().particles;
    return Vec3(unwrapped(sim.state(), index_of(p, 1)) - unwrapped(sim.state(), index_of(p, 2)));
  };
  double gap_before = separation().norm() - contact;
  const auto max_steps = static_cast<std::uint64_t>(100.0 / dt);
  for (std::uint64_t k = 1; k <= max_steps; ++k) {
    sim.step();
    const Vec3 r_12 = separation();
    const double r = r_12.norm();
    const double gap = r - contact;
    if (gap < 0.0) {
      const Particles& p = sim.state().particles;
      const Vec3 n = r_12 / r;
      const Vec3 f = p.force[index_of(p, 1)];
      const double f_n = f.dot(n);
      const Vec3 f_t = f - f_n * n;
      if (c.normal.empty()) c.n_first = n;
      c.n_last = n;
      c.normal.push_back(f_n);
      c.tangential.push_back(f_t.norm());
      c.max_overlap = std::max(c.max_overlap, -gap);
      c.arm_defect += dt * gap * n.cross(f_t);
    }
    // Linear interpolation of the gap between steps locates the crossings to O(dt^2).
    const double crossing = (static_cast<double>(k) - 1.0 + gap_before / (gap_before - gap)) * dt;
    if (gap_before >= 0.0 && gap < 0.0) c.t_start = crossing;
    if (gap_before < 0.0 && gap >= 0.0) {
      c.t_end = crossing;
      sim.run(3);
      break;
    }
    gap_before = gap;
  }
  EXPECT_GT(c.t_start, 0.0) << "the spheres never touched";
  EXPECT_GT(c.t_end, c.t_start) << "the spheres did not separate";

  const Particles& p = sim.state().particles;
  for (int s = 0; s < 2; ++s) {
    const std::size_t i = index_of(p, s + 1);
    c.mass[s] = p.mass[i];
    c.inertia[s] = p.inertia[i];
    c.radius[s] = p.radius[i];
    c.velocity_before[s] = s == 0 ? a.velocity : b.velocity;
    c.velocity_after[s] = p.velocity[i];
    c.omega_after[s] = p.omega[i];
  }
  c.angular_after = angular_momentum(sim.state(), about);
  return c;
}

double effective_mass(const Collision& c) {
  return c.mass[0] * c.mass[1] / (c.mass[0] + c.mass[1]);
}

// The normal motion: m_eff x'' = -kn x - m_eff gamma_n x' for the overlap x, x(0) = 0, x'(0) = v0.
struct NormalOscillator {
  double kn, gamma_n, m_eff;
  double omega() const { return std::sqrt(kn / m_eff - 0.25 * gamma_n * gamma_n); }
  double duration() const { return pi / omega(); }
  double restitution() const { return std::exp(-0.5 * gamma_n * duration()); }
  // Overlap rate x'(t) for v0 = 1.
  double rate(double t) const {
    const double w = omega();
    return std::exp(-0.5 * gamma_n * t) * (std::cos(w * t) - 0.5 * gamma_n / w * std::sin(w * t));
  }
  // Integral over the contact of |kn x + m_eff gamma_n x'| for v0 = 1. The normal force turns
  // attractive (the dashpot pulls) from t* with kn x + m_eff gamma_n x' = 0 until separation, and
  // there the integral of the force is m_eff (x'(t*) - x'(t_c)) by the equation of motion.
  double absolute_normal_impulse() const {
    const double w = omega();
    const double t_star =
        (pi - std::atan(m_eff * gamma_n * w / (kn - 0.5 * m_eff * gamma_n * gamma_n))) / w;
    const double signed_impulse = m_eff * (1.0 + restitution());
    return signed_impulse + 2.0 * m_eff * (rate(duration()) - rate(t_star));
  }
};

// Two spheres approaching along x with relative normal speed v_normal and relative tangential
// speed v_tangent (along y), placed so that their centres are aligned along x at first touch.
std::pair<Sphere, Sphere> oblique_pair(double d2, double density2, double v_normal,
                                       double v_tangent) {
  const double contact = 0.5 * (1.0 + d2);
  const double time_to_contact = 0.02;  // a couple hundred steps of free flight
  const Vec3 centre(10.0, 10.0, 10.0);
  const Sphere first{
      1.0, unit_mass_density,
      centre - Vec3(contact + v_normal * time_to_contact, v_tangent * time_to_contact, 0),
      Vec3(v_normal, v_tangent, 0)};
  const Sphere second{d2, density2, centre, Vec3::Zero()};
  return {first, second};
}

// --- Head-on collisions: restitution and contact duration of the damped oscillator ----------

void check_head_on(double d2, double density2, const Vec3& v1, const Vec3& v2) {
  HookeHistory model;  // paper values: kn = kt = 1, gamma_n = 0.5, gamma_t = 0.25, mu_s = 1
  const double dt = 1e-4;
  const double contact = 0.5 * (1.0 + d2);
  const Sphere a{1.0, unit_mass_density, Vec3(10.0 - 0.5 * contact - 0.03, 10, 10), v1};
  const Sphere b{d2, density2, Vec3(10.0 + 0.5 * contact + 0.03, 10, 10), v2};
  const Collision c = collide(a, b, model, dt);

  const NormalOscillator osc{model.kn, model.gamma_n, effective_mass(c)};
  const double v_in = (v1 - v2).x();
  const double e = -(c.velocity_after[0] - c.velocity_after[1]).x() / v_in;
  const double t_c = c.t_end - c.t_start;
  std::printf(
      "[ measured ] head-on d2=%.2f m_eff=%.4f: e=%.7f (oscillator %.7f, rel err %.2e), "
      "t_c=%.6f (oscillator %.6f, rel err %.2e)\n",
      d2, osc.m_eff, e, osc.restitution(), e / osc.restitution() - 1.0, t_c, osc.duration(),
      t_c / osc.duration() - 1.0);
  EXPECT_NEAR(e / osc.restitution(), 1.0, 1e-3);
  EXPECT_NEAR(t_c / osc.duration(), 1.0, 1e-3);

  // Newton's third law: the momentum of the pair is unchanged, and nothing leaves the x axis.
  const Vec3 p_before = c.mass[0] * v1 + c.mass[1] * v2;
  const Vec3 p_after = c.mass[0] * c.velocity_after[0] + c.mass[1] * c.velocity_after[1];
  const double p_scale = c.mass[0] * v1.norm() + c.mass[1] * v2.norm();
  EXPECT_LT((p_after - p_before).norm(), 1e-13 * p_scale);
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(c.velocity_after[s].y(), 0.0);
    EXPECT_EQ(c.velocity_after[s].z(), 0.0);
    EXPECT_EQ(c.omega_after[s].norm(), 0.0);
  }
}

TEST(HeadOnCollision, EqualSpheresFollowTheDampedOscillator) {
  check_head_on(1.0, unit_mass_density, Vec3(0.5, 0, 0), Vec3(-0.5, 0, 0));
}

TEST(HeadOnCollision, UnequalSpheresFollowTheDampedOscillatorOfTheEffectiveMass) {
  // m_2 = 0.7 * 1.4^3 = 1.92 against m_1 = 1; the second sphere is at rest.
  check_head_on(1.4, 0.7 * unit_mass_density, Vec3(0.8, 0, 0), Vec3::Zero());
}

// --- Oblique collisions ----------------------------------------------------------------------
// The contact model is linear in the velocities except for the rotation of the contact normal
// while the spheres roll or slide past each other, which is of order v t_c / d. The velocities are
// therefore small (1e-5 d/tau0), so that the normal turns by 2e-5 rad and the decomposition of the
// impulses along a fixed normal holds to ~1e-5; everything else is scale free.

struct Impulses {
  Vec3 normal_direction;
  double normal;      // J . n on sphere 1
  double tangential;  // |J - (J . n) n|
  Vec3 total;         // J_1 + J_2, zero by Newton's third law
  Vec3 j1;
};

Impulses impulses(const Collision& c) {
  Impulses j;
  j.normal_direction = (c.n_first + c.n_last).normalized();
  j.j1 = c.mass[0] * (c.velocity_after[0] - c.velocity_before[0]);
  const Vec3 j2 = c.mass[1] * (c.velocity_after[1] - c.velocity_before[1]);
  j.normal = j.j1.dot(j.normal_direction);
  j.tangential = (j.j1 - j.normal * j.normal_direction).norm();
  j.total = j.j1 + j2;
  return j;
}

// The torques -R_i n x F_t on both spheres: I_i delta omega_i = -R_i n x J_1.
void check_spins(const Collision& c, const Impulses& j) {
  for (int s = 0; s < 2; ++s) {
    const Vec3 expected = -c.radius[s] * j.normal_direction.cross(j.j1);
    const Vec3 measured = c.inertia[s] * c.omega_after[s];
    EXPECT_LT((measured - expected).norm(), 1e-3 * expected.norm()) << "sphere " << s + 1;
  }
}

// Total angular momentum of the pair changes only by the torque that the arms R_i leave
// (physics.md: T_i = -R_i n x F_t, as LAMMPS), to round-off, and that change is of relative order
// overlap / radius. Central forces plus tangential forces with arms summing to the centre
// distance would conserve it exactly; these arms sum to R_1 + R_2 = r + overlap.
void check_angular_momentum(const Collision& c, const Impulses& j) {
  const Vec3 change = c.angular_after - c.angular_before;
  const double scale = c.radius[0] * j.tangential;  // angular impulse on sphere 1
  std::printf(
      "[ measured ] |dL| / (R_1 J_t) = %.2e, |dL - arm defect| / (R_1 J_t) = %.2e, "
      "max overlap / R_1 = %.2e\n",
      change.norm() / scale, (change - c.arm_defect).norm() / scale, c.max_overlap / c.radius[0]);
  EXPECT_LT((change - c.arm_defect).norm(), 1e-9 * scale);
  EXPECT_LT(change.norm(), 2.0 * c.max_overlap / c.radius[0] * scale);
}

void check_newton(const Collision& c, const Impulses& j) {
  const double scale =
      c.mass[0] * c.velocity_before[0].norm() + c.mass[1] * c.velocity_before[1].norm();
  EXPECT_LT(j.total.norm(), 1e-12 * scale);
}

// With a small mu_s the contact slides at the Coulomb limit from first touch to separation:
// at every step |F_t| = mu_s |N|, so the tangential impulse is mu_s times the integral of |N|.
Collision sliding_collision(const HookeHistory& model, double d2, double density2) {
  const auto [a, b] = oblique_pair(d2, density2, 1e-5, 1e-5);
  const Collision c = collide(a, b, model, 1e-4);
  std::size_t off_limit = 0;
  for (std::size_t k = 0; k < c.normal.size(); ++k) {
    if (std::abs(c.tangential[k] - model.mu_s * std::abs(c.normal[k])) >
        1e-9 * model.mu_s * std::abs(c.normal[k]))
      ++off_limit;
  }
  EXPECT_EQ(off_limit, 0u) << "of " << c.normal.size() << " contact steps";
  return c;
}

TEST(ObliqueCollision, SlidingTangentialImpulseIsMuTimesIntegralOfNormalForce) {
  for (const auto& [d2, density2] :
       {std::pair{1.0, unit_mass_density}, {1.3, 0.8 * unit_mass_density}}) {
    HookeHistory model;
    model.mu_s = 0.065;
    const Collision c = sliding_collision(model, d2, density2);
    const Impulses j = impulses(c);
    const NormalOscillator osc{model.kn, model.gamma_n, effective_mass(c)};
    const double v0 = 1e-5;
    // Without limit_damping the Coulomb limit follows |N| through the attractive end of the
    // contact, so J_t exceeds mu_s J_n (by ~5 % here).
    const double expected_t = model.mu_s * v0 * osc.absolute_normal_impulse();
    const double expected_n = v0 * osc.m_eff * (1.0 + osc.restitution());
    std::printf(
        "[ measured ] sliding d2=%.2f: J_n rel err %.2e, J_t / (mu int|N|) - 1 = %.2e, "
        "J_t / (mu J_n) - 1 = %.2e\n",
        d2, j.normal / expected_n - 1.0, j.tangential / expected_t - 1.0,
        j.tangential / (model.mu_s * j.normal) - 1.0);
    EXPECT_NEAR(j.normal / expected_n, 1.0, 1e-3);
    EXPECT_NEAR(j.tangential / expected_t, 1.0, 1e-3);
    check_newton(c, j);
    check_spins(c, j);
    check_angular_momentum(c, j);
  }
}

TEST(ObliqueCollision, SlidingWithLimitDampingHasTangentialImpulseMuTimesNormalImpulse) {
  for (const auto& [d2, density2] :
       {std::pair{1.0, unit_mass_density}, {1.3, 0.8 * unit_mass_density}}) {
    HookeHistory model;
    model.mu_s = 0.065;
    model.limit_damping = true;  // N >= 0 throughout, so J_t = mu_s J_n exactly
    const Collision c = sliding_collision(model, d2, density2);
    const Impulses j = impulses(c);
    std::printf("[ measured ] sliding, limit_damping, d2=%.2f: J_t / (mu J_n) - 1 = %.2e\n", d2,
                j.tangential / (model.mu_s * j.normal) - 1.0);
    EXPECT_NEAR(j.tangential / (model.mu_s * j.normal), 1.0, 1e-3);
    for (double n : c.normal) EXPECT_GE(n, 0.0);
    check_newton(c, j);
    check_spins(c, j);
    check_angular_momentum(c, j);
  }
}

// With a (practically) infinite mu_s the contact point sticks, and its slip velocity
// w = v_t - (R_1 omega_1 + R_2 omega_2) x n obeys a damped oscillator of its own: with the spring
// xi (xi' = w) and F_t = -kt xi - m_eff gamma_t w, dw/dt = F_t / m_t with
// 1/m_t = 1/m_eff + R_1^2/I_1 + R_2^2/I_2 (= 3.5/m_eff for solid spheres). So
// m_t xi'' = -kt xi - m_eff gamma_t xi', and the tangential restitution at separation is
// w(t_c)/w(0) = exp(-beta t_c) (cos(W t_c) - beta/W sin(W t_c)), beta = m_eff gamma_t / (2 m_t),
// W^2 = kt/m_t - beta^2, with t_c the normal contact duration.
//
// mu_s is 1e6 rather than 1e3: with gamma_n > 0 the normal force passes through zero before
// separation (where the dashpot starts to pull), and within |F_t| / (mu_s |dN/dt|) of that
// instant any finite mu_s lets the contact slide, whereupon the rescaled spring is preloaded to
// -m_eff gamma_t w / kt. For mu_s = 1e3 that window (~1e-4 tau0) catches a step at dt = 1e-4
// and changes the tangential restitution by ~35 %; at 1e6 no step falls in it (checked below).
TEST(ObliqueCollision, StickingContactIsATangentialDampedOscillator) {
  for (const auto& [d2, density2] :
       {std::pair{1.0, unit_mass_density}, {1.3, 0.8 * unit_mass_density}}) {
    HookeHistory model;
    model.mu_s = 1e6;
    const double v0 = 1e-5;
    const auto [a, b] = oblique_pair(d2, density2, v0, v0);
    const Collision c = collide(a, b, model, 1e-4);
    std::size_t at_limit = 0;
    for (std::size_t k = 0; k < c.normal.size(); ++k) {
      if (c.tangential[k] >= (1.0 - 1e-9) * model.mu_s * std::abs(c.normal[k])) ++at_limit;
    }
    EXPECT_EQ(at_limit, 0u) << "contact steps at the Coulomb limit";

    const double m_eff = effective_mass(c);
    const double m_t = 1.0 / (1.0 / m_eff + c.radius[0] * c.radius[0] / c.inertia[0] +
                              c.radius[1] * c.radius[1] / c.inertia[1]);
    const NormalOscillator osc{model.kn, model.gamma_n, m_eff};
    const double t_c = osc.duration();
    const double beta = 0.5 * m_eff * model.gamma_t / m_t;
    const double w_t = std::sqrt(model.kt / m_t - beta * beta);
    const double expected =
        std::exp(-beta * t_c) * (std::cos(w_t * t_c) - beta / w_t * std::sin(w_t * t_c));

    auto slip = [&](const Vec3& v1, const Vec3& v2, const Vec3& w1, const Vec3& w2, const Vec3& n) {
      const Vec3 v = v1 - v2;
      return Vec3(v - v.dot(n) * n - (c.radius[0] * w1 + c.radius[1] * w2).cross(n));
    };
    const Vec3 w_in =
        slip(c.velocity_before[0], c.velocity_before[1], Vec3::Zero(), Vec3::Zero(), c.n_first);
    const Vec3 w_out = slip(c.velocity_after[0], c.velocity_after[1], c.omega_after[0],
                            c.omega_after[1], c.n_last);
    const double e_t = w_out.dot(w_in) / w_in.squaredNorm();
    std::printf(
        "[ measured ] sticking d2=%.2f: tangential restitution %.6f (oscillator %.6f, "
        "rel err %.2e)\n",
        d2, e_t, expected, e_t / expected - 1.0);
    EXPECT_NEAR(e_t / expected, 1.0, 1e-3);
    // The normal motion is the same damped oscillator as head on.
    const Impulses j = impulses(c);
    EXPECT_NEAR(j.normal / (v0 * m_eff * (1.0 + osc.restitution())), 1.0, 1e-3);
    EXPECT_NEAR((c.t_end - c.t_start) / t_c, 1.0, 1e-3);
    check_newton(c, j);
    check_spins(c, j);
    check_angular_momentum(c, j);
  }
}

// The Coulomb rescaling xi = s (xi + D) - D, D = m_eff gamma_t w / kt (physics.md, as LAMMPS)
// stores spring energy that no force paid for whenever it lengthens the spring. In the extreme
// mu_s = 0 the tangential force vanishes at every step, yet the spring is set to xi = -D, so the
// elastic energy kn delta^2/2 + kt |xi|^2/2 holds (m_eff gamma_t |w|)^2 / (2 kt) more than the
// normal spring, and the total energy jumps up by that amount at first touch. This is the source
// of the energy increases that DampedFrictionalPacking (dense_energy_test) documents.
TEST(ObliqueCollision, CoulombRescalingStoresSpringEnergyWithoutWork) {
  HookeHistory model;
  model.mu_s = 0.0;
  const double v = 1e-5;
  const auto [a, b] = oblique_pair(1.0, unit_mass_density, v, v);
  State state{Box::cube(20.0), Particles{}, 0};
  state.particles.add(1, a.diameter, a.density, a.position);
  state.particles.add(2, b.diameter, b.density, b.position);
  state.particles.velocity[0] = a.velocity;
  SimulationSpec spec;
  spec.contact = model;
  spec.dt = 1e-4;
  Simulation sim(state, spec);
  sim.setup();
  const double m_eff = 0.5;
  // No tangential force acts, so the slip velocity stays w = (0, v, 0) (up to the 2e-5 rad turn
  // of the normal).
  const double stored = 0.5 * std::pow(m_eff * model.gamma_t * v, 2) / model.kt;
  auto energy = [&sim] {
    const Particles& p = sim.state().particles;
    return translational_kinetic_energy(p) + rotational_kinetic_energy(p) +
           sim.contact_sums().elastic_energy;
  };
  double previous = energy();
  bool touched = false;
  for (int k = 0; k < 40000; ++k) {
    sim.step();
    const Particles& p = sim.state().particles;
    const Vec3 r_12 =
        unwrapped(sim.state(), index_of(p, 1)) - unwrapped(sim.state(), index_of(p, 2));
    const double overlap = 1.0 - r_12.norm();
    const double e = energy();
    if (overlap > 0.0) {
      const Vec3 n = r_12.normalized();
      const Vec3 f = p.force[index_of(p, 1)];
      EXPECT_LT((f - f.dot(n) * n).norm(), 1e-12 * std::abs(f.dot(n)));  // frictionless
      const double spring = sim.contact_sums().elastic_energy - 0.5 * model.kn * overlap * overlap;
      EXPECT_NEAR(spring / stored, 1.0, 1e-3) << "step " << k;
      if (!touched) {
        std::printf(
            "[ measured ] mu_s = 0: first contact step raises the total energy by %.3e "
            "(spring energy stored without work %.3e, slip kinetic energy %.3e)\n",
            e - previous, stored, 0.5 * m_eff * v * v);
        EXPECT_GT(e - previous, 0.9 * stored);
      }
      touched = true;
    } else if (touched) {
      break;
    }
    previous = e;
  }
  EXPECT_TRUE(touched);
}

}  // namespace
}  // namespace flowarrest
