// flowarrest_make_dense: the dense state of the benchmark. A random gas at phi = 0.3 is
// compressed affinely to the target volume fraction with friction on, relaxed in the fixed cell,
// and written as a LAMMPS data file (atom_style sphere) that flowarrest_bench and LAMMPS both read.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"
#include "particles/initial_state.hpp"
#include "run/compaction.hpp"

namespace {

struct Options {
  std::size_t n = 1000;
  std::uint64_t seed = 1;
  double gas_volume_fraction = 0.3;
  double volume_fraction = 0.6;
  double mu_s = 1.0;
  double strain_rate = 1e-3;
  std::uint64_t relax_steps = 2000;
  std::string output;
};

void make_dense(const Options& o) {
  using namespace flowarrest;
  SimulationSpec spec;  // paper parameters: kn = kt = 1, gamma_n = 0.5, gamma_t = 0.25, dt 0.02
  spec.contact.mu_s = o.mu_s;

  GasSpec gas;
  gas.n = o.n;
  gas.seed = o.seed;
  gas.volume_fraction = o.gas_volume_fraction;

  CompactionSpec compaction;
  compaction.target_volume_fraction = o.volume_fraction;
  compaction.strain_rate = o.strain_rate;
  compaction.relax_steps = o.relax_steps;

  const auto start = std::chrono::steady_clock::now();
  const InitialState initial = random_gas(gas);
  const State dense = compact(State{initial.box, initial.particles, 0}, spec, compaction);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string title = fmt::format(
      "flowarrest dense packing: N = {}, seed = {}, phi = {:.4f}, mu_s = {}, compacted from {} "
      "at strain rate {}, {} relaxation steps",
      o.n, o.seed, volume_fraction(dense.box, dense.particles), o.mu_s, o.gas_volume_fraction,
      o.strain_rate, o.relax_steps);
  write_lammps_data(o.output, dense.box, dense.particles, title);
  fmt::print(
      "flowarrest_make_dense n={} seed={} phi={:.6f} mu_s={} steps={} seconds={:.3f} "
      "output={}\n",
      o.n, o.seed, volume_fraction(dense.box, dense.particles), o.mu_s, dense.step, seconds,
      o.output);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "flowarrest_make_dense: compact a random gas into the benchmark's dense packing "
      "and write it as a LAMMPS data file"};
  Options o;
  app.add_option("-n,--particles", o.n, "number of spheres")->check(CLI::Range(2, 100000000));
  app.add_option("--seed", o.seed, "seed of the initial gas");
  app.add_option("--gas-phi", o.gas_volume_fraction, "volume fraction of the initial gas")
      ->check(CLI::Range(0.01, 0.35));
  app.add_option("--phi", o.volume_fraction, "volume fraction to compact to")
      ->check(CLI::Range(0.31, 0.75));
  app.add_option("--mu-s", o.mu_s, "sliding friction coefficient during compaction")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--strain-rate", o.strain_rate, "isotropic compression rate, 1/tau0")
      ->check(CLI::PositiveNumber);
  app.add_option("--relax-steps", o.relax_steps, "steps in the fixed cell after compression");
  app.add_option("-o,--output", o.output, "data file to write")->required();
  try {
    app.parse(argc, argv);
    make_dense(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const flowarrest::InputError& e) {
    fmt::print(stderr, "flowarrest_make_dense: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flowarrest_make_dense: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
