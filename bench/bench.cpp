// flowarrest_bench: runs a stored state (LAMMPS data file) for a fixed number of steps with the
// paper's contact parameters in its fixed cell and reports the cost per particle-step.
//
// What is timed is the step loop only, Simulation::run(steps), as LAMMPS' "Loop time" times its
// run loop: reading the file and setup() (first neighbour build and force evaluation) are not.
// The per-phase figures come from the simulation's own phase timers; "other" is the part of the
// loop outside them (loop and timer overhead). After the loop, the measurement that a run makes
// at each output (the contact network and everything measure() derives from it) is timed on the
// final state, as the cost of one output in steps ("measure_steps"): it must stay a few steps,
// since a run measures every 250 steps at the paper's output interval. The final translational
// kinetic energy per particle is printed so that the run can be checked against LAMMPS' thermo
// "ke" (normalised per atom in lj units) for the same state and steps.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"
#include "measure/contact_network.hpp"
#include "measure/energy.hpp"
#include "measure/measurements.hpp"
#include "measure/stress.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace {

struct Options {
  std::string data;
  std::uint64_t steps = 1000;
  double mu_s = 1.0;
  double dt = 0.02;
  double skin = 0.3;
  double candidate_gap = flowarrest::NeighborList::default_candidate_gap;
  // Run the cell under stress control (fix nph/sphere semantics) instead of fixed: the applied
  // pressure is the state's own contact pressure, with a shear stress of 0.3 times it, so the
  // packing stays dense and the timing compares like with like.
  bool stress_control = false;
  // With stress control: an applied pressure and shear-stress ratio instead of the state's own
  // (the paper's workload: p_a = 1e-4, tau_a/p_a = 0.351), and LAMMPS' drag D with Pdamp = 10.
  double pressure = 0.0;  // 0: the state's contact pressure
  double tau_ratio = 0.3;
  double drag = 0.01;
  int threads = 1;
};

// Seconds per measurement (contact network and measure()) on the simulation's current state: the
// best of three rounds, each of `count` measurements (the machines are noisy).
double seconds_per_measurement(const flowarrest::Simulation& sim, int count) {
  using namespace flowarrest;
  ContactNetwork network;
  const State& s = sim.state();
  double best = 1e300, checksum = 0.0;
  for (int round = 0; round < 3; ++round) {
    const auto start = std::chrono::steady_clock::now();
    for (int m = 0; m < count; ++m) {
      build_contact_network(network, HookeHistory{sim.spec().contact}, s.box, s.particles,
                            sim.neighbors().pairs(), sim.history());
      // The pressure, not the stress ratio: a gas without contacts has none (0 / 0).
      checksum += measure(network, s.box, s.particles).stress.pressure;
    }
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    best = std::min(best, elapsed.count() / count);
  }
  // The sum is used, so that the measurements cannot be optimised away.
  if (!(checksum == checksum)) throw SimulationError("measure(): not a number");
  return best;
}

void bench(const Options& o) {
  using namespace flowarrest;
  DataFileState file = read_lammps_data(o.data);
  const std::size_t n = file.particles.size();
  const double phi = volume_fraction(file.box, file.particles);

  SimulationSpec spec;  // kn = kt = 1, gamma_n = 0.5, gamma_t = 0.25
  spec.contact.mu_s = o.mu_s;
  spec.dt = o.dt;
  spec.skin = o.skin;
  spec.candidate_gap = o.candidate_gap;
  spec.threads = o.threads;
  if (o.stress_control) {
    double p = o.pressure;
    if (p == 0.0) {
      Simulation probe(State{file.box, file.particles, 0}, spec);
      probe.setup();
      p = contact_stress(probe.contact_sums().virial, file.box).trace() / 3.0;
    }
    spec.stress_control =
        StressControlSpec::lammps_nph_sphere(StressControlSpec::paper_stress(p, o.tau_ratio * p), n,
                                             /*Pdamp=*/10.0, /*ptemp=*/1.0, o.drag);
  }
  Simulation sim(State{file.box, std::move(file.particles), 0}, spec);
  sim.setup();
  const std::uint64_t builds_at_setup = sim.neighbors().builds();
  const std::uint64_t choices_at_setup = sim.neighbors().candidate_choices();
  const std::uint64_t measurements_at_setup = sim.displacement_measurements();

  const auto start = std::chrono::steady_clock::now();
  sim.run(o.steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const double measurement = seconds_per_measurement(sim, 10);
  const PhaseTimers& t = sim.timers();
  const double to_ns = 1e9 / (static_cast<double>(n) * static_cast<double>(o.steps));
  const double other = seconds - t.total();
  // One line, key=value, parsed by run_benchmark.sh.
  fmt::print(
      "flowarrest_bench cell={} threads={} n={} steps={} phi={:.6f} contacts={} listed_pairs={} "
      "candidate_pairs={} candidate_choices={} seconds={:.6f} "
      "ns_per_particle_step={:.3f} neighbor_ns={:.3f} force_ns={:.3f} integrate_ns={:.3f} "
      "other_ns={:.3f} neighbor_builds={} displacement_measurements={} measure_ns={:.3f} "
      "measure_steps={:.3f} "
      "ke_per_particle={:.6e}\n",
      o.stress_control ? "stress-controlled" : "fixed", o.threads, n, o.steps, phi,
      sim.contact_sums().contacts, sim.neighbors().pairs().pairs(),
      sim.neighbors().candidates().size(), sim.neighbors().candidate_choices() - choices_at_setup,
      seconds, seconds * to_ns, t.seconds(Phase::neighbor) * to_ns, t.seconds(Phase::force) * to_ns,
      t.seconds(Phase::integrate) * to_ns, other * to_ns,
      sim.neighbors().builds() - builds_at_setup,
      sim.displacement_measurements() - measurements_at_setup,
      measurement * 1e9 / static_cast<double>(n),
      measurement * static_cast<double>(o.steps) / seconds,
      translational_kinetic_energy(sim.state().particles) / static_cast<double>(n));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flowarrest_bench: time the step loop on a stored state (LAMMPS data file)"};
  Options o;
  app.add_option("data", o.data, "LAMMPS data file (atom_style sphere)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-s,--steps", o.steps, "steps to run")->check(CLI::PositiveNumber);
  app.add_option("--mu-s", o.mu_s, "sliding friction coefficient")->check(CLI::NonNegativeNumber);
  app.add_option("--dt", o.dt, "time step, tau0")->check(CLI::PositiveNumber);
  app.add_option("--skin", o.skin, "neighbour-list skin, d")->check(CLI::PositiveNumber);
  app.add_option("--candidate-gap", o.candidate_gap,
                 "gap within which listed pairs are tested for contact at every step, d")
      ->check(CLI::PositiveNumber);
  app.add_flag("--stress-control", o.stress_control,
               "stress-controlled cell (applied pressure the state's or --pressure, "
               "tau/p --tau-ratio, LAMMPS drag --drag with Pdamp = 10)");
  app.add_option("--pressure", o.pressure,
                 "applied pressure with --stress-control (default: the state's contact pressure)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--tau-ratio", o.tau_ratio, "applied tau/p with --stress-control (default 0.3)");
  app.add_option("--drag", o.drag, "LAMMPS fix nph/sphere drag D with --stress-control (0.01)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", o.threads, "threads of the run (default 1)")
      ->check(CLI::Range(1, 1024));
  try {
    app.parse(argc, argv);
    bench(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const flowarrest::InputError& e) {
    fmt::print(stderr, "flowarrest_bench: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flowarrest_bench: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
