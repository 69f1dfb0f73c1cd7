// The contact candidates (neighbor/candidate_pairs.hpp) are a speed setting: a simulation must
// give the same trajectory, bitwise, whatever the candidate gap, here while a stress-controlled
// cell relaxes an overlapping packing, contacts break and form by the thousand and the spheres are
// reordered in memory. (Pairs that jump out of the candidates while touching are tested in
// pair_forces_test.cpp.) In the same run: the steps at which the simulation decides staleness by
// bounds instead of measured displacements (neighbor/displacement_bounds.hpp) are steps at which
// the measurement would have found nothing stale.
#include <gtest/gtest.h>

#include "run/simulation.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

State overlapping_packing() {
  test::Random random(31);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  Particles p;
  for (std::size_t k = 0; k < 1300; ++k) {  // phi ~ 0.66
    const Vec3 fractional(random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1));
    const std::size_t i = p.add(static_cast<std::int64_t>(k + 1), random.uniform(0.95, 1.05),
                                unit_mass_density, box.cartesian(fractional));
    p.velocity[i] = random.vector(-0.05, 0.05);
    p.omega[i] = random.vector(-0.05, 0.05);
  }
  return State{box, std::move(p), 0};
}

struct Outcome {
  Simulation::Internals internals;
  State state;
  std::uint64_t candidate_choices = 0, builds = 0;
  std::size_t candidates = 0, listed = 0;
};

Outcome run_with_gap(double gap) {
  SimulationSpec spec;
  spec.contact.mu_s = 0.3;  // sliding contacts too
  spec.candidate_gap = gap;
  spec.sort_interval = 500;  // the particles are reordered on the way
  State start = overlapping_packing();
  spec.stress_control = StressControlSpec::lammps_nph_sphere(
      StressControlSpec::paper_stress(1e-3, 3e-4), start.particles.size(), 10.0, 1.0, 0.01);
  Simulation sim(std::move(start), spec);
  sim.setup();
  sim.run(1500);
  return Outcome{sim.internals(),
                 sim.state(),
                 sim.neighbors().candidate_choices(),
                 sim.neighbors().builds(),
                 sim.neighbors().candidates().size(),
                 sim.neighbors().pairs().pairs()};
}

TEST(CandidateGap, TrajectoryDoesNotDependOnIt) {
  const Outcome small = run_with_gap(NeighborList::default_candidate_gap);
  const Outcome all = run_with_gap(0.3);  // the skin: every listed pair is tested
  ASSERT_EQ(small.builds, all.builds);
  // The small gap chose its candidates again many times between builds and tested fewer pairs.
  EXPECT_GT(small.candidate_choices, 3 * small.builds);
  EXPECT_EQ(all.candidate_choices, all.builds);
  EXPECT_LT(small.candidates, 0.8 * small.listed);

  const Particles& a = small.state.particles;
  const Particles& b = all.state.particles;
  ASSERT_EQ(a.size(), b.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differing += a.id[i] != b.id[i] || a.position[i] != b.position[i] ||
                 a.velocity[i] != b.velocity[i] || a.omega[i] != b.omega[i];
  }
  EXPECT_EQ(differing, 0u) << "spheres with another state";
  EXPECT_EQ(small.state.box.h(), all.state.box.h());
  EXPECT_EQ(small.internals.springs, all.internals.springs);
  EXPECT_EQ(small.internals.sums.virial, all.internals.sums.virial);
  // The run did break contacts and move the spheres: the packing relaxed.
  EXPECT_GT(small.state.box.volume(), 1.03 * overlapping_packing().box.volume());
}

TEST(DisplacementBounds, TheSimulationSkipsOnlyMeasurementsThatWouldFindNothingStale) {
  SimulationSpec spec;
  spec.contact.mu_s = 0.3;
  spec.sort_interval = 500;
  State start = overlapping_packing();
  spec.stress_control = StressControlSpec::lammps_nph_sphere(
      StressControlSpec::paper_stress(1e-3, 3e-4), start.particles.size(), 10.0, 1.0, 0.01);
  Simulation sim(std::move(start), spec);
  sim.setup();
  constexpr int steps = 1500;
  int renewing_steps = 0;
  for (int step = 0; step < steps; ++step) {
    const std::uint64_t builds = sim.neighbors().builds();
    const std::uint64_t choices = sim.neighbors().candidate_choices();
    sim.step();
    if (sim.neighbors().builds() != builds || sim.neighbors().candidate_choices() != choices) {
      ++renewing_steps;
      continue;
    }
    // Nothing renewed: the references are those the step's check used, the positions those it
    // checked (the step moves the spheres only in its drift).
    const NeighborList::Staleness stale =
        sim.neighbors().staleness(sim.state().box, sim.state().particles);
    ASSERT_FALSE(stale.list) << "step " << step;
    ASSERT_FALSE(stale.candidates) << "step " << step;
  }
  EXPECT_GT(renewing_steps, 3);
  // Once the packing has relaxed, the bounds decide most steps (some 40% are measured here, where
  // the small gap has the candidates chosen again every few steps; 18 of 2000 steps in the
  // paper's workload at N = 10^4, docs/performance.md).
  const std::uint64_t before = sim.displacement_measurements();
  sim.run(3000);
  EXPECT_LT(sim.displacement_measurements() - before, 1800u);
}

}  // namespace
}  // namespace flowarrest
