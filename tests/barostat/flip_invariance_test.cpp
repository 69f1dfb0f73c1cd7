// Modular invariance: a cell flip changes how the lattice is described, not the dynamics. The
// same sheared run with flips (LAMMPS' 0.6) and with the threshold raised so that none happens
// gives the same unwrapped trajectories (to 1e-10) over a strain with at least 3 flips, the same
// velocity-gradient integral and the same cell up to the lattice basis.
//
// The system: a dilute gas of frictional, damped spheres with thermal velocities (so contacts,
// their histories and neighbour rebuilds all take part) under a shear stress that it cannot
// resist, so that the cell shears ever faster, and a pressure near its kinetic pressure.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>

#include "barostat_helpers.hpp"
#include "particles/initial_state.hpp"

namespace flowarrest {
namespace {

struct FlipRun {
  std::uint64_t flips = 0;
  std::map<std::int64_t, Vec3> unwrapped;  // by id
  std::map<std::int64_t, Vec3> velocity;
  Mat3 h = Mat3::Zero();
  Mat3 velocity_gradient_integral = Mat3::Zero();
  Mat3 cell_velocity = Mat3::Zero();
  double max_tilt = 0.0;  // largest |xy| / lx seen
  std::size_t contacts_seen = 0;
  std::uint64_t builds = 0;
};

FlipRun run_sheared(double flip_tilt, std::uint64_t steps) {
  GasSpec gas;
  gas.n = 200;
  gas.volume_fraction = 0.05;
  gas.seed = 11;
  InitialState initial = random_gas(gas);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 0.1);
  for (Vec3& v : initial.particles.velocity) v = Vec3(normal(rng), normal(rng), normal(rng));
  SimulationSpec spec = test::paper_contacts(1.0);
  StressControlSpec sc;
  const double kinetic_pressure = 200 * 0.01 / initial.box.volume();  // sum m v^2 / 3V
  sc.applied_stress = StressControlSpec::paper_stress(kinetic_pressure, 0.03);
  sc.cell_mass = StressControlSpec::paper_cell_mass(gas.n, 0.1);
  sc.volumetric_drag = 2e-3;
  sc.shear_drag = 2e-3;
  sc.flip_tilt = flip_tilt;
  spec.stress_control = sc;
  Simulation sim(State{initial.box, initial.particles, 0}, spec);
  sim.setup();
  FlipRun r;
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step();
    const Box& b = sim.state().box;
    r.max_tilt = std::max(r.max_tilt, std::abs(b.xy()) / b.lx());
    r.contacts_seen += sim.contact_sums().contacts;
  }
  const State& st = sim.state();
  for (std::size_t i = 0; i < st.particles.size(); ++i) {
    r.unwrapped[st.particles.id[i]] =
        st.particles.position[i] + st.box.image_shift(st.particles.image[i]);
    r.velocity[st.particles.id[i]] = st.particles.velocity[i];
  }
  r.flips = sim.flips();
  r.h = st.box.h();
  r.velocity_gradient_integral = sim.stress_control()->velocity_gradient_integral();
  r.cell_velocity = sim.stress_control()->cell_velocity();
  r.builds = sim.neighbors().builds();
  return r;
}

TEST(CellFlips, DoNotChangeTheTrajectories) {
  const std::uint64_t steps = 2400;
  const FlipRun flipped = run_sheared(0.6, steps);
  const FlipRun unflipped = run_sheared(std::numeric_limits<double>::infinity(), steps);
  double position = 0.0, velocity = 0.0;
  for (const auto& [id, u] : flipped.unwrapped) {
    position = std::max(position, (u - unflipped.unwrapped.at(id)).cwiseAbs().maxCoeff());
    velocity = std::max(
        velocity, (flipped.velocity.at(id) - unflipped.velocity.at(id)).cwiseAbs().maxCoeff());
  }
  const double strain = unflipped.h(0, 1) / unflipped.h(1, 1);
  // The flipped cell is the unflipped one in another basis: H_f = H_u M with M integer.
  const Mat3 basis = unflipped.h.inverse() * flipped.h;
  const Mat3 rounded = basis.array().round().matrix();
  const std::string line = fmt::format(
      "{} steps, shear strain xy/ly {:.3f}: {} flips (none without: {}); max |unwrapped position "
      "difference| {:.2e}, max |velocity difference| {:.2e}; |H_u^-1 H_f - integer| {:.1e}; "
      "|diff of int L dt| {:.1e}, |diff of L| {:.1e}; contacts summed over steps {}; builds {} / "
      "{}",
      steps, strain, flipped.flips, unflipped.flips, position, velocity,
      (basis - rounded).cwiseAbs().maxCoeff(),
      (flipped.velocity_gradient_integral - unflipped.velocity_gradient_integral)
          .cwiseAbs()
          .maxCoeff(),
      (flipped.cell_velocity - unflipped.cell_velocity).cwiseAbs().maxCoeff(),
      flipped.contacts_seen, flipped.builds, unflipped.builds);
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
  EXPECT_GE(flipped.flips, 3u);
  EXPECT_EQ(unflipped.flips, 0u);
  EXPECT_GT(flipped.contacts_seen, 1000u);
  EXPECT_LT(position, 1e-10);
  EXPECT_LT(velocity, 1e-10);
  EXPECT_LT((basis - rounded).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(rounded.determinant(), 1.0, 1e-12);
  EXPECT_LT((flipped.velocity_gradient_integral - unflipped.velocity_gradient_integral)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_LT(flipped.max_tilt, 0.6 + 0.05);
}

}  // namespace
}  // namespace flowarrest
