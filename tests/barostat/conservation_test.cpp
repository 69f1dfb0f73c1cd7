// The conserved quantity of the stress-controlled dynamics (no drag, no contact damping, a fixed
// reference cell): kinetic + contact energy + the cell's W L^2/2 + p_a (V - V0) + the strain
// energy tr(Sigma (H^T H - H0^T H0))/2 stays constant over 1e5 steps to 1e-6 relative.
//
// A small FCC crystal, compressed enough that thermal motion never opens a contact, with random
// velocities, under an applied stress with pressure and shear parts away from its own stress, so
// that the cell oscillates (all six components) for the whole run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "barostat_helpers.hpp"

namespace flowarrest {
namespace {

struct Drift {
  double max_deviation = 0.0;  // max |E(t) - E(0)| / |E(0)|
  double drift = 0.0;          // |mean over the last tenth - mean over the first tenth| / |E(0)|
  double e0 = 0.0;
  double cell_energy_max = 0.0;
  double tilt_max = 0.0;
  double volume_change_max = 0.0;
};

Drift run_crystal(std::uint64_t steps, bool rotational_kinetic_stress, bool spin) {
  State crystal = test::fcc_crystal(3, std::sqrt(2.0) * (1.0 - 1e-2));
  std::mt19937_64 rng(17);
  // Thermal speeds of 3e-4: the spheres' own Verlet energy error (it scales as (v dt)^2, 1.8e-6
  // of E0 at 1e-3) stays well below the bound, while the cell carries up to 16% of E0.
  std::normal_distribution<double> normal(0.0, 3e-4);
  std::normal_distribution<double> spin_normal(0.0, 1e-2);
  for (Vec3& v : crystal.particles.velocity) v = Vec3(normal(rng), normal(rng), normal(rng));
  if (spin) {
    for (Vec3& w : crystal.particles.omega)
      w = Vec3(spin_normal(rng), spin_normal(rng), spin_normal(rng));
  }
  SimulationSpec spec = test::elastic_contacts();
  Simulation probe(crystal, spec);
  probe.setup();
  const double p0 = test::full_pressure(probe).trace() / 3.0;

  StressControlSpec sc;
  sc.applied_stress = StressControlSpec::paper_stress(0.95 * p0, 0.02 * p0);
  sc.applied_stress(1, 2) = sc.applied_stress(2, 1) = 0.01 * p0;
  sc.applied_stress(2, 2) += 0.02 * p0;
  sc.cell_mass = StressControlSpec::paper_cell_mass(crystal.particles.size(), 0.1);
  sc.volumetric_drag = sc.shear_drag = 0.0;
  sc.reference_reset_interval = 0;
  sc.rotational_kinetic_stress = rotational_kinetic_stress;
  spec.stress_control = sc;
  Simulation sim(crystal, spec);
  sim.setup();
  Drift d;
  const double v0 = sim.state().box.volume();
  d.e0 = sim.conserved_quantity();
  const std::uint64_t tenth = steps / 10;
  double first = 0.0, last = 0.0;
  for (std::uint64_t s = 1; s <= steps; ++s) {
    sim.step();
    const double e = sim.conserved_quantity();
    d.max_deviation = std::max(d.max_deviation, std::abs(e - d.e0));
    if (s <= tenth) first += e;
    if (s > steps - tenth) last += e;
    d.cell_energy_max =
        std::max(d.cell_energy_max, std::abs(sim.stress_control()->cell_energy(sim.state().box)));
    d.tilt_max = std::max(d.tilt_max, std::abs(sim.state().box.xy() / sim.state().box.ly()));
    d.volume_change_max =
        std::max(d.volume_change_max, std::abs(sim.state().box.volume() / v0 - 1.0));
  }
  d.drift = std::abs(last - first) / tenth / std::abs(d.e0);
  d.max_deviation /= std::abs(d.e0);
  return d;
}

void report(const std::string& name, const Drift& d) {
  const std::string line = fmt::format(
      "{}: E0 {:.6e}, max |E - E0|/E0 {:.2e}, drift (last tenth - first tenth)/E0 {:.2e}; "
      "cell energy up to {:.2e}, |xy|/ly up to {:.2e}, |V/V0 - 1| up to {:.2e}",
      name, d.e0, d.max_deviation, d.drift, d.cell_energy_max, d.tilt_max, d.volume_change_max);
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

TEST(ConservedQuantity, DriftsLessThan1e6Over1e5Steps) {
  const Drift d = run_crystal(100000, true, false);
  report("no spin, kinetic tensor as LAMMPS", d);
  // The cell really moves: its energy is a sizeable part of the total.
  EXPECT_GT(d.cell_energy_max, 1e-3 * std::abs(d.e0));
  EXPECT_GT(d.tilt_max, 1e-5);
  EXPECT_LT(d.max_deviation, 1e-6);
  EXPECT_LT(d.drift, 1e-6);
}

// With spinning spheres the rotational terms that LAMMPS' temp/sphere adds to the kinetic tensor
// push the cell without any matching energy (the barostat does not scale omega), so the quantity
// is conserved only with the translational kinetic tensor.
TEST(ConservedQuantity, SpinningSpheresNeedTheTranslationalKineticTensor) {
  const Drift translational = run_crystal(20000, false, true);
  report("spinning spheres, translational kinetic tensor", translational);
  EXPECT_LT(translational.max_deviation, 1e-6);
  const Drift lammps = run_crystal(20000, true, true);
  report("spinning spheres, kinetic tensor with rotation (LAMMPS)", lammps);
  EXPECT_GT(lammps.max_deviation, 10.0 * translational.max_deviation);
}

}  // namespace
}  // namespace flowarrest
