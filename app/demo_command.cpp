#include "demo_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "io/lammps_data.hpp"
#include "measure/energy.hpp"
#include "measure/stress.hpp"
#include "run/compaction.hpp"

namespace flowarrest::app {
namespace {

struct DemoOptions {
  std::size_t n = 2000;
  std::uint64_t seed = 1;
  double mu_s = 1.0;
  double volume_fraction = 0.6;
  std::uint64_t steps = 20000;
  std::string write_data;
};

void print_state(const Simulation& sim, const char* label) {
  const State& s = sim.state();
  const ContactSums& c = sim.contact_sums();
  const Mat3 stress = contact_stress(c.virial, s.box);
  const double ke = translational_kinetic_energy(s.particles);
  const double rot = rotational_kinetic_energy(s.particles);
  fmt::print(
      "{:>10}  step {:>7}  phi {:.4f}  z {:.3f}  p {:.4e}  tau_xy {:+.3e}  "
      "E_kin {:.3e}  E_rot {:.3e}  E_el {:.3e}\n",
      label, s.step, volume_fraction(s.box, s.particles),
      2.0 * static_cast<double>(c.contacts) / static_cast<double>(s.particles.size()),
      pressure(stress), stress(0, 1), ke, rot, c.elastic_energy);
}

void run_demo(const DemoOptions& o) {
  SimulationSpec spec;
  spec.contact.mu_s = o.mu_s;
  GasSpec gas;
  gas.n = o.n;
  gas.seed = o.seed;
  gas.volume_fraction = 0.3;
  const auto start = std::chrono::steady_clock::now();
  const InitialState initial = random_gas(gas);
  CompactionSpec compaction;
  compaction.target_volume_fraction = o.volume_fraction;
  State dense = compact(State{initial.box, initial.particles, 0}, spec, compaction);
  const double compaction_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print("compacted {} spheres (mu_s = {}) from phi = 0.3 to {:.3f} in {} steps, {:.1f} s\n",
             o.n, o.mu_s, o.volume_fraction, dense.step, compaction_seconds);
  if (!o.write_data.empty()) {
    write_lammps_data(o.write_data, dense.box, dense.particles, "flowarrest demo dense packing");
    fmt::print("wrote {}\n", o.write_data);
  }

  dense.step = 0;
  Simulation sim(std::move(dense), spec);
  sim.setup();
  print_state(sim, "start");
  sim.run(o.steps);
  print_state(sim, "end");
  const PhaseTimers& t = sim.timers();
  const double particle_steps = static_cast<double>(o.n) * static_cast<double>(o.steps);
  fmt::print(
      "{} steps in {:.2f} s: {:.1f} ns per particle-step (neighbor {:.1f}, force {:.1f}, "
      "integrate {:.1f}); {} neighbour-list builds\n",
      o.steps, t.total(), 1e9 * t.total() / particle_steps,
      1e9 * t.seconds(Phase::neighbor) / particle_steps,
      1e9 * t.seconds(Phase::force) / particle_steps,
      1e9 * t.seconds(Phase::integrate) / particle_steps, sim.neighbors().builds());
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* demo = app.add_subcommand(
      "demo", "Compact a random gas into a dense frictional packing and run it in a fixed cell");
  demo->add_option("-n,--particles", options->n, "number of spheres")
      ->check(CLI::Range(2, 10000000));
  demo->add_option("--seed", options->seed, "seed of the initial gas");
  demo->add_option("--mu-s", options->mu_s, "sliding friction coefficient")
      ->check(CLI::NonNegativeNumber);
  demo->add_option("--phi", options->volume_fraction, "volume fraction to compact to")
      ->check(CLI::Range(0.31, 0.75));
  demo->add_option("--steps", options->steps, "steps to run after compaction");
  demo->add_option("--write-data", options->write_data,
                   "write the compacted packing as a LAMMPS data file");
  demo->callback([options] { run_demo(*options); });
}

}  // namespace flowarrest::app
