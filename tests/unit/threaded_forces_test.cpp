// Threads within one run (contact/threaded_forces.hpp, core/chunks.hpp): the force loop and a
// whole stress-controlled simulation give the same numbers, bit for bit, on 1, 2 and 3 threads,
// in systems large enough for several blocks of pairs and several chunks of spheres.
#include "contact/threaded_forces.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "contact/contact_history.hpp"
#include "contact/hooke_history.hpp"
#include "contact/pair_forces.hpp"
#include "core/chunks.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/initial_state.hpp"
#include "run/simulation.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

// A random, overlapping packing (phi ~ 0.62) of n spheres in a tilted cell, moving and spinning.
State random_packing(std::size_t n, test::Random& random) {
  const double side = std::cbrt(static_cast<double>(n) * 0.5236 / 0.62);
  State s{Box::from_lammps(Vec3::Zero(), Vec3(side, side, side), 0.2 * side, 0.0, 0.0), {}, 0};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 fractional(random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1));
    const std::size_t i =
        s.particles.add(static_cast<std::int64_t>(k + 1), random.uniform(0.95, 1.05),
                        unit_mass_density, s.box.cartesian(fractional));
    s.particles.velocity[i] = random.vector(-0.05, 0.05);
    s.particles.omega[i] = random.vector(-0.05, 0.05);
  }
  return s;
}

// A random packing of 4000 spheres and its list in `neighbors`: several blocks of the force loop
// and several chunks of spheres.
State listed_packing(test::Random& random, NeighborList& neighbors) {
  State s = random_packing(4000, random);
  neighbors.build(s.box, s.particles);
  EXPECT_GT(neighbors.pairs().pairs(), 2 * detail::one_block_slots) << "several blocks";
  EXPECT_GT(chunk_count(s.particles.size()), 2u) << "several chunks";
  return s;
}

TEST(ThreadedForces, AnyThreadCountGivesTheOneThreadForcesBitwise) {
  test::Random random(31);
  NeighborList neighbors(0.3, 0.05);
  State one = listed_packing(random, neighbors);
  const PairList& list = neighbors.pairs();
  HookeHistory model;
  model.mu_s = 0.5;
  std::vector<State> copies{one, one, one};
  std::vector<ThreadedForces> threaded{ThreadedForces(2), ThreadedForces(3), ThreadedForces(7)};
  ThreadedForces single(1);
  ContactHistory reference;
  reference.slots().assign(list.pairs(), Vec3::Zero());
  std::vector<ContactHistory> histories(copies.size(), reference);
  const std::vector<Vec3> home = one.particles.position;
  std::size_t choices = 0;
  for (int step = 0; step < 12; ++step) {
    const ContactSums a =
        compute_pair_forces(model, one.box, one.particles, list, neighbors.candidates(), reference,
                            true, 0.02, nullptr, &single);
    ASSERT_GT(a.contacts, one.particles.size());
    for (std::size_t t = 0; t < copies.size(); ++t) {
      const ContactSums b = compute_pair_forces(model, copies[t].box, copies[t].particles, list,
                                                neighbors.candidates(), histories[t], true, 0.02,
                                                nullptr, &threaded[t]);
      const int threads = threaded[t].threads();
      ASSERT_EQ(a.contacts, b.contacts) << threads << " threads, step " << step;
      ASSERT_EQ(a.virial, b.virial) << threads << " threads, step " << step;
      ASSERT_EQ(a.elastic_energy, b.elastic_energy) << threads << " threads, step " << step;
      ASSERT_EQ(one.particles.force, copies[t].particles.force) << threads << " threads";
      ASSERT_EQ(one.particles.torque, copies[t].particles.torque) << threads << " threads";
      ASSERT_EQ(reference.slots(), histories[t].slots()) << threads << " threads";
    }
    // New positions near home: contacts form and break, and the candidates are chosen again
    // (the threaded loop then indexes the spheres' candidates anew).
    for (std::size_t i = 0; i < one.particles.size(); ++i) {
      one.particles.position[i] = home[i] + random.vector(-0.02, 0.02);
      for (State& c : copies) c.particles.position[i] = one.particles.position[i];
    }
    ASSERT_FALSE(neighbors.staleness(one.box, one.particles).list);
    if (neighbors.staleness(one.box, one.particles).candidates) {
      neighbors.choose_candidates(one.box, one.particles);
      reference.erase_non_candidates(neighbors.candidates());
      for (ContactHistory& h : histories) h.erase_non_candidates(neighbors.candidates());
      ++choices;
    }
  }
  EXPECT_GT(choices, 3u);
}

// The force loop hands each chunk of spheres to `after_forces` once, when the chunk's forces and
// torques are final (the step's second half-kick runs there, on the chunk's thread), on one
// thread and on several, a thread's chunks in order; the forces are those of a loop without it.
TEST(ThreadedForces, EachChunkIsHandedOnOnceWithItsFinalForces) {
  test::Random random(43);
  NeighborList neighbors(0.3, 0.05);
  const State start = listed_packing(random, neighbors);
  const PairList& list = neighbors.pairs();
  const std::size_t chunks = chunk_count(start.particles.size());
  HookeHistory model;
  model.mu_s = 0.5;
  State reference = start;
  {
    ContactHistory history;
    history.slots().assign(list.pairs(), Vec3::Zero());
    compute_pair_forces(model, reference.box, reference.particles, list, neighbors.candidates(),
                        history, true, 0.02);
  }
  for (int threads : {1, 2, 3}) {
    State s = start;
    ContactHistory history;
    history.slots().assign(list.pairs(), Vec3::Zero());
    ThreadedForces threaded(threads);
    std::vector<std::vector<Vec3>> force_then(chunks), torque_then(chunks);
    std::vector<std::atomic<int>> calls(chunks);
    std::vector<std::vector<std::size_t>> order(threads);
    const ChunkWork record = [&](std::size_t c, std::size_t begin, std::size_t end) {
      ++calls[c];
      force_then[c].assign(s.particles.force.begin() + begin, s.particles.force.begin() + end);
      torque_then[c].assign(s.particles.torque.begin() + begin, s.particles.torque.begin() + end);
      order[omp_get_thread_num()].push_back(c);
    };
    compute_pair_forces(model, s.box, s.particles, list, neighbors.candidates(), history, true,
                        0.02, nullptr, &threaded, &record);
    for (std::size_t c = 0; c < chunks; ++c) {
      ASSERT_EQ(calls[c], 1) << "chunk " << c << ", " << threads << " threads";
      const std::size_t begin = c * chunk_size;
      const std::size_t end = std::min(s.particles.size(), begin + chunk_size);
      const Particles& final = reference.particles;
      EXPECT_EQ(force_then[c],
                std::vector<Vec3>(final.force.begin() + begin, final.force.begin() + end))
          << "chunk " << c << ", " << threads << " threads";
      EXPECT_EQ(torque_then[c],
                std::vector<Vec3>(final.torque.begin() + begin, final.torque.begin() + end))
          << "chunk " << c << ", " << threads << " threads";
    }
    EXPECT_EQ(s.particles.force, reference.particles.force) << threads << " threads";
    for (const std::vector<std::size_t>& o : order) {
      EXPECT_TRUE(std::is_sorted(o.begin(), o.end())) << threads << " threads";
    }
    EXPECT_TRUE(std::any_of(reference.particles.force.begin(), reference.particles.force.end(),
                            [](const Vec3& f) { return f.norm() > 0; }));
  }
}

// A stress-controlled run from an over-compressed packing (the cell expands: neighbour rebuilds,
// memory sorts and new candidates all happen) is the same on 1, 2 and 3 threads.
TEST(ThreadedForces, AStressControlledRunIsTheSameOnAnyNumberOfThreads) {
  test::Random random(7);
  const State start = random_packing(6007, random);
  ASSERT_GT(chunk_count(start.particles.size()), 2u) << "the test needs several chunks";
  auto run = [&](int threads) {
    SimulationSpec spec;
    spec.threads = threads;
    spec.sort_interval = 50;
    StressControlSpec cell;
    cell.applied_stress = StressControlSpec::paper_stress(1e-3, 2e-4);
    cell.cell_mass = StressControlSpec::paper_cell_mass(start.particles.size(), 0.1);
    cell.volumetric_drag = 2e-3;
    spec.stress_control = cell;
    Simulation sim(start, spec);
    sim.run(300);
    EXPECT_GT(sim.neighbors().builds(), 2u) << "the run must rebuild its list";
    EXPECT_GT(sim.neighbors().pairs().pairs(), 2 * detail::one_block_slots) << "several blocks";
    return sim;
  };
  const Simulation one = run(1);
  for (int threads : {2, 3}) {
    const Simulation other = run(threads);
    const Particles &a = one.state().particles, &b = other.state().particles;
    EXPECT_EQ(a.id, b.id) << threads << " threads";
    EXPECT_EQ(a.position, b.position) << threads << " threads";
    EXPECT_EQ(a.velocity, b.velocity) << threads << " threads";
    EXPECT_EQ(a.omega, b.omega) << threads << " threads";
    EXPECT_EQ(one.state().box.h(), other.state().box.h()) << threads << " threads";
    EXPECT_EQ(one.stress_control()->cell_velocity(), other.stress_control()->cell_velocity());
    EXPECT_EQ(one.history().slots(), other.history().slots()) << threads << " threads";
  }
}

// While the list is one block the force loop runs on one thread and the loops over the spheres
// follow it (Simulation::follow_the_force_loop_threads); a gas compressed until its list outgrows
// one block switches them to the team. The run is the same on 1 and 2 threads, bit for bit,
// before and after the switch.
TEST(ThreadedForces, ARunWhoseListOutgrowsOneBlockIsTheSameOnAnyNumberOfThreads) {
  GasSpec gas;
  gas.n = 4000;
  gas.volume_fraction = 0.15;
  gas.seed = 5;
  const InitialState initial = random_gas(gas);
  ASSERT_GT(chunk_count(gas.n), 2u) << "the test needs several chunks";
  auto run = [&](int threads) {
    SimulationSpec spec;
    spec.threads = threads;
    Simulation sim(State{initial.box, initial.particles, 0}, spec);
    sim.run(20);
    EXPECT_LE(sim.neighbors().pairs().pairs(), detail::one_block_slots) << "one block at first";
    sim.deform(0.8 * Mat3::Identity());
    sim.run(100);
    EXPECT_GT(sim.neighbors().pairs().pairs(), detail::one_block_slots) << "several blocks then";
    EXPECT_GT(sim.contact_sums().contacts, 100u);
    return sim;
  };
  const Simulation one = run(1), two = run(2);
  const Particles &a = one.state().particles, &b = two.state().particles;
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(one.history().slots(), two.history().slots());
}

}  // namespace
}  // namespace flowarrest
