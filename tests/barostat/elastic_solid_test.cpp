// The stress-controlled cell on an elastic solid: an FCC crystal of slightly overlapping,
// frictionless spheres with undamped contacts, and drag on the cell only. The crystal is a
// Bravais lattice, so under any affine deformation every sphere stays an inversion centre and
// feels no force: its stress is a function of the cell alone, and the cell must settle where that
// stress equals the applied one.
//  - hydrostatic target p: the pressure converges to p (1e-4 relative);
//  - a shear stress tau added in xy: the tilt converges to tau / G, with G measured here by a
//    small imposed strain at the same pressure, and the stress equals the target componentwise.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "barostat_helpers.hpp"

namespace flowarrest {
namespace {

using test::elastic_contacts;
using test::fcc_crystal;
using test::full_pressure;

constexpr int cells = 3;                                  // 108 spheres
constexpr double overlap = 1e-3;                          // of nearest neighbours, initially
const double lattice = std::sqrt(2.0) * (1.0 - overlap);  // cubic cell side
constexpr double target_pressure = 2e-3;

void report(const std::string& line) {
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

SimulationSpec cell_spec(std::size_t n, const Mat3& applied) {
  SimulationSpec spec = elastic_contacts();
  StressControlSpec sc;
  sc.applied_stress = applied;
  sc.cell_mass = StressControlSpec::paper_cell_mass(n, 0.1);  // omega_g = 0.1
  sc.volumetric_drag = 0.1;
  sc.shear_drag = 0.05;
  sc.reference_reset_interval = 1;
  spec.stress_control = sc;
  return spec;
}

double max_abs(const Mat3& m) {
  return m.cwiseAbs().maxCoeff();
}

// The crystal relaxed under the hydrostatic target, shared by the tests.
class ElasticCrystal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    State crystal = fcc_crystal(cells, lattice);
    const std::size_t n = crystal.particles.size();
    Simulation sim(crystal, cell_spec(n, target_pressure * Mat3::Identity()));
    sim.setup();
    initial_pressure_ = full_pressure(sim).trace() / 3.0;
    sim.run(20000);
    relaxed_ = new State(sim.state());
    relaxed_stress_ = full_pressure(sim);
    relaxed_velocity_ = sim.stress_control()->cell_velocity();
  }
  static void TearDownTestSuite() { delete relaxed_; }

  static inline State* relaxed_ = nullptr;
  static inline Mat3 relaxed_stress_ = Mat3::Zero();
  static inline Mat3 relaxed_velocity_ = Mat3::Zero();
  static inline double initial_pressure_ = 0.0;
};

TEST_F(ElasticCrystal, PressureConvergesToHydrostaticTarget) {
  const double p = relaxed_stress_.trace() / 3.0;
  const double relative = std::abs(p - target_pressure) / target_pressure;
  const Mat3 off = relaxed_stress_ - p * Mat3::Identity();
  report(fmt::format(
      "hydrostatic: initial p {:.4e}, target {:.4e}, after 20000 steps p {:.10e} "
      "(relative error {:.2e}), max |P - p I| {:.2e}, max |L| {:.2e}",
      initial_pressure_, target_pressure, p, relative, max_abs(off), max_abs(relaxed_velocity_)));
  EXPECT_GT(std::abs(initial_pressure_ - target_pressure), 0.2 * target_pressure);
  EXPECT_LT(relative, 1e-4);
  EXPECT_LT(max_abs(off), 1e-4 * target_pressure);
  // No forces on the spheres, so no velocities: the stress is the contact stress alone.
  double v_max = 0.0;
  for (const Vec3& v : relaxed_->particles.velocity) v_max = std::max(v_max, v.norm());
  EXPECT_LT(v_max, 1e-12);
  // The cell stays cubic.
  const Mat3& h = relaxed_->box.h();
  EXPECT_LT(std::abs(h(0, 1)) + std::abs(h(0, 2)) + std::abs(h(1, 2)), 1e-10 * h(0, 0));
  EXPECT_NEAR(h(1, 1), h(0, 0), 1e-10 * h(0, 0));
}

// G = -dP_xy/d(strain): a tilt xy = +-eps ly of the relaxed crystal in a fixed cell.
double shear_modulus(const State& relaxed, double eps) {
  double pxy[2];
  for (int side = 0; side < 2; ++side) {
    Simulation fixed(relaxed, elastic_contacts());
    Mat3 f = Mat3::Identity();
    f(0, 1) = side == 0 ? eps : -eps;
    fixed.deform(f);
    fixed.setup();
    pxy[side] = test::contact_pressure(fixed)(0, 1);
  }
  return -(pxy[0] - pxy[1]) / (2.0 * eps);
}

TEST_F(ElasticCrystal, TiltConvergesToShearStressOverModulus) {
  const double g = shear_modulus(*relaxed_, 1e-6);
  const double g_check = shear_modulus(*relaxed_, 1e-4);
  // A strain of 1e-5, small against the overlaps (7e-4): P_xy is odd in the strain, so the
  // nonlinear correction is of order (strain / overlap)^2 ~ 2e-4.
  const double tau = 1e-5 * g;
  const Mat3 applied = StressControlSpec::paper_stress(target_pressure, tau);
  Simulation sim(*relaxed_, cell_spec(relaxed_->particles.size(), applied));
  sim.setup();
  sim.run(40000);
  const Box& start = relaxed_->box;
  const Box& box = sim.state().box;
  const double strain = (box.xy() - start.xy()) / box.ly();
  const double expected = tau / g;
  const double relative = std::abs(strain - expected) / expected;
  const Mat3 stress = full_pressure(sim);
  const double stress_error = max_abs(stress - applied) / target_pressure;
  report(
      fmt::format("shear: G = {:.8e} (from strain 1e-6; {:.8e} from 1e-4), tau = {:.4e}; "
                  "tilt strain {:.8e}, tau/G {:.8e}, relative difference {:.2e}; "
                  "max |P - P_a| / p_a = {:.2e}; xz/lx {:.1e}, yz/ly {:.1e}",
                  g, g_check, tau, strain, expected, relative, stress_error, box.xz() / box.lx(),
                  box.yz() / box.ly()));
  EXPECT_GT(g, 0.0);
  EXPECT_LT(relative, 1e-3);
  EXPECT_LT(stress_error, 1e-4);
  EXPECT_LT(std::abs(box.xz()) + std::abs(box.yz()), 1e-8 * box.lx());
}

}  // namespace
}  // namespace flowarrest
