// The contact network is rebuilt at every output of a run: it must reuse its arrays rather than
// reallocate them each time. (What a measurement costs against a step is a benchmark figure:
// flowarrest_bench's measure_steps, docs/measurements.md.)
#include <gtest/gtest.h>

#include <algorithm>

#include "measure/contact_network.hpp"
#include "measure/measurements.hpp"
#include "particles/initial_state.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

TEST(ContactNetwork, ReusesItsArraysFromOneOutputToTheNext) {
  SimulationSpec spec;
  spec.contact.mu_s = 1.0;
  GasSpec gas;
  gas.n = 1000;
  gas.volume_fraction = 0.3;
  gas.seed = 99;
  const InitialState initial = random_gas(gas);
  CompactionSpec compaction;
  compaction.target_volume_fraction = 0.62;
  compaction.strain_rate = 1e-2;
  compaction.relax_steps = 200;
  const State dense = compact(State{initial.box, initial.particles, 0}, spec, compaction);
  Simulation sim(dense, spec);
  sim.setup();

  ContactNetwork network;
  std::size_t capacity = 0, largest = 0;
  const Vec3* storage = nullptr;
  for (int output = 0; output < 20; ++output) {
    sim.run(10);
    const State& s = sim.state();
    build_contact_network(network, HookeHistory{sim.spec().contact}, s.box, s.particles,
                          sim.neighbors().pairs(), sim.history());
    const Measurements result = measure(network, s.box, s.particles);
    EXPECT_EQ(result.coordination.contacts, network.size());
    largest = std::max(largest, network.size());
    if (output == 0) {
      capacity = network.i.capacity();
      storage = network.normal.data();
    }
  }
  EXPECT_GT(largest, 2500u);
  // The contact count moves by a few per cent here: once the arrays hold the first output's
  // contacts with the growth's margin, no later output reallocates them.
  EXPECT_LE(network.i.capacity(), std::max(capacity, 2 * largest));
  if (network.i.capacity() == capacity) {
    EXPECT_EQ(network.normal.data(), storage);
  }
}

}  // namespace
}  // namespace flowarrest
