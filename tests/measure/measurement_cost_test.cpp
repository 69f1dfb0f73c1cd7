// The cost of the measurements against the cost of a step, on a dense packing of 1000 spheres:
// the contact network (one evaluation of the contact model per contact, as the force loop) and
// everything measure() derives from it must be cheap enough to run at every output interval.
// Timings on a shared machine are noisy: the best of several repetitions is used, and the bound
// checked is loose (it catches a measurement that grows beyond O(Nc), not a few per cent).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <iostream>

#include "measure/contact_network.hpp"
#include "measure/measurements.hpp"
#include "particles/initial_state.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

TEST(MeasurementCost, SmallAgainstTheStepLoop) {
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
  sim.run(50);

  constexpr int steps = 200;
  constexpr int measurements = 200;
  double step_time = 1e300, measure_time = 1e300;
  ContactNetwork network;
  std::size_t capacity = 0;
  double checksum = 0.0;
  for (int repeat = 0; repeat < 3; ++repeat) {
    auto t0 = Clock::now();
    sim.run(steps);
    step_time = std::min(step_time, seconds_since(t0) / steps);

    t0 = Clock::now();
    for (int m = 0; m < measurements; ++m) {
      const State& s = sim.state();
      build_contact_network(network, HookeHistory{sim.spec().contact}, s.box, s.particles,
                            sim.neighbors().pairs(), sim.history());
      const Measurements result = measure(network, s.box, s.particles);
      checksum += result.stress.ratio;
    }
    measure_time = std::min(measure_time, seconds_since(t0) / measurements);
    if (repeat == 0) capacity = network.i.capacity();
  }
  const double ratio = measure_time / step_time;
  const std::string line = fmt::format(
      "N = 1000, {} contacts: step {:.3f} ms, network + measure() {:.3f} ms = {:.2f} steps; at one "
      "output per 100 steps that is {:.2f}% of the run (checksum {:.3f})",
      network.size(), 1e3 * step_time, 1e3 * measure_time, ratio, 100.0 * ratio / (100.0 + ratio),
      checksum);
  std::cout << line << std::endl;
  RecordProperty("measured", line);
  EXPECT_GT(network.size(), 2500u);
  // 2.6 steps on the AVX-512 machine of 2026-12-18, whose step is the fastest measured (a
  // measurement quadratic in the contacts would be hundreds); the bound leaves room for load.
  EXPECT_LT(ratio, 6.0);
  // The network reuses its arrays: no reallocation once the contact count has peaked (it moves
  // little here).
  EXPECT_LE(network.i.capacity(), std::max<std::size_t>(capacity, network.size()) * 2);
}

}  // namespace
}  // namespace flowarrest
