// Parity of the contact network and the fabric tensors with LAMMPS' compute fabric on a dense
// frictional packing (N = 1000, mu_s = 1) in a tilted triclinic cell, with the packing's own
// velocities and random angular velocities.
//
// LAMMPS' conventions (GRANULAR/compute_fabric.cpp): `compute fabric radius contact force/normal
// force/tangential` gives a global vector of 18 values, the six components xx yy zz xy xz yz of
// each tensor in the order asked, and the contact count as its global scalar (in the installed
// version, 29 Sep 2021; later versions append the count to the vector instead, and have no
// scalar: with those this script stops with an error naming c_fab). The scalar is extensive, so
// thermo output divides it by N; the print commands below do not. The contacts are the pairs of its
// half neighbour list with r < R_i + R_j; the normal runs from j to i; the forces come from
// Pair::single(), which for gran/hooke/history uses the stored shear history without updating
// it and returns fn = kn delta - m_eff gamma_n v_n and |F_t|. Its outputs are
//   contact:          (15/2) dev(R), R = (1/Nc) sum n n                              = our A^c
//   force/normal:     (15/2) dev(X) / tr(X), X = (1/Nc) sum fn n n / (1 + A^c:nn)    = our A^n
//   force/tangential: 5 dev(Y) / tr(X), Y = (1/Nc) sum |F_t| n n / (1 + A^c:nn)      = our A^t_L
// (the option FabricOptions::lammps_tangential), so like is compared with like.
//
// Compared at step 0 (`run 0`: all springs zero after read_data, tangential forces are damping
// alone) and after 10 steps of fix nve/sphere in the fixed cell, where the springs are nonzero and
// the network re-evaluates them without updating them, as Pair::single() does; there LAMMPS is
// read after a further `run 0`, which refreshes the ghost atoms' velocities (see AfterTenSteps
// for what compute fabric gives without it). At step 0 the
// contact stress of the network is also compared with LAMMPS' virial pressure tensor (both from
// the same forces; after a step LAMMPS' virial is that of the step's forces, computed with the
// half-kicked velocities, so it is not the network's).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../lammps/lammps_runner.hpp"
#include "io/lammps_data.hpp"
#include "measure/contact_network.hpp"
#include "measure/fabric.hpp"
#include "measure/stress_invariants.hpp"
#include "particles/initial_state.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

using lammps::paper_spec;
using lammps::report;

constexpr int later_steps = 10;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

// A gas at phi = 0.3 sheared into a tilted cell, compacted with compact() to phi = 0.62 and
// relaxed; then random angular velocities, so that tangential damping forces are large.
State dense_tilted_packing() {
  const SimulationSpec spec = paper_spec();
  GasSpec gas;
  gas.n = 1000;
  gas.volume_fraction = 0.3;
  gas.seed = 4711;
  const InitialState initial = random_gas(gas);
  Simulation shear(State{initial.box, initial.particles, 0}, spec);
  shear.setup();
  constexpr int shear_steps = 400;
  Mat3 increment = Mat3::Identity();
  increment(0, 1) = 0.25 / shear_steps;
  increment(0, 2) = -0.15 / shear_steps;
  increment(1, 2) = 0.1 / shear_steps;
  for (int s = 0; s < shear_steps; ++s) {
    shear.deform(increment);
    shear.step();
  }
  CompactionSpec compaction;
  compaction.target_volume_fraction = 0.62;
  compaction.strain_rate = 1e-2;
  compaction.relax_steps = 1000;
  State dense = compact(shear.state(), spec, compaction);
  dense.step = 0;
  std::mt19937_64 rng(8);
  for (Vec3& w : dense.particles.omega) {
    w = Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)) * 5e-3;
  }
  return dense;
}

std::string lammps_script() {
  std::string fabric_values, pressure_values;
  for (int k = 1; k <= 18; ++k) fabric_values += fmt::format(" $(c_fab[{}]:%.17g)", k);
  fabric_values += " $(c_fab:%.17g) $(c_nc:%.17g)";
  for (int k = 1; k <= 6; ++k) pressure_values += fmt::format(" $(c_pv[{}]:%.17g)", k);
  std::string thermo = "step";
  for (int k = 1; k <= 18; ++k) thermo += fmt::format(" c_fab[{}]", k);
  thermo += " c_fab c_nc";
  for (int k = 1; k <= 6; ++k) thermo += fmt::format(" c_pv[{}]", k);
  return fmt::format(R"lmp(# flowarrest: compute fabric parity
units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data packing.data
pair_style gran/hooke/history 1.0 1.0 0.5 0.25 1.0 1
pair_coeff * *
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep 0.02
fix 1 all nve/sphere
compute fab all fabric radius contact force/normal force/tangential
compute pv all pressure NULL virial
compute cn all contact/atom
compute nc all reduce sum c_cn
thermo_style custom {thermo}
thermo_modify format float %.17g
thermo {steps}
run 0
print "fabric0{fabric}" append values.txt screen no
print "pressure0{pressure}" append values.txt screen no
run {steps}
print "fabric_end_of_step{fabric}" append values.txt screen no
run 0
print "fabric1{fabric}" append values.txt screen no
)lmp",
                     fmt::arg("thermo", thermo), fmt::arg("steps", later_steps),
                     fmt::arg("fabric", fabric_values), fmt::arg("pressure", pressure_values));
}

std::array<double, 6> lammps_order(const Mat3& t) {
  return {t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2)};
}

std::array<double, 6> slice(const std::vector<double>& v, int tensor) {
  std::array<double, 6> out{};
  for (int k = 0; k < 6; ++k) out[k] = v.at(6 * tensor + k);
  return out;
}

struct Ours {
  std::size_t contacts = 0;
  std::size_t tensile = 0;  // contacts with f^n < 0 (damping stronger than the spring)
  Fabric fabric;
  Mat3 stress = Mat3::Zero();
};

Ours measure_ours(const Simulation& sim) {
  const State& s = sim.state();
  const ContactNetwork network = contact_network(
      HookeHistory{sim.spec().contact}, s.box, s.particles, sim.neighbors().pairs(), sim.history());
  Ours o;
  o.contacts = network.size();
  for (double fn : network.normal_force) o.tensile += fn < 0.0;
  o.stress = contact_stress(network, s.box);
  FabricOptions options;
  options.lammps_tangential = true;
  o.fabric = fabric(network, stress_invariants(o.stress), options);
  return o;
}

class FabricParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { lammps::prepare_suite(prepare, setup_error_, {&dir_}); }

  static void prepare() {
    const std::string lmp = lammps::require_lmp();
    dir_ = std::make_unique<lammps::TempDir>("flowarrest-fabric");
    const State packing = dense_tilted_packing();
    const std::string data = (*dir_ / "packing.data").string();
    write_lammps_data(data, packing.box, packing.particles, "flowarrest fabric parity packing");
    const lammps::LmpRun run = lammps::run_lmp(lmp, dir_->path(), lammps_script());
    if (run.exit_code != 0) {
      setup_error_ =
          fmt::format("{} failed with exit code {}:\n{}", lmp, run.exit_code, run.log_tail);
      return;
    }
    values_ = lammps::read_keyed_values(*dir_ / "values.txt");

    const DataFileState file = read_lammps_data(data);
    Simulation sim(State{file.box, file.particles, 0}, paper_spec());
    sim.setup();
    start_ = measure_ours(sim);
    h_ = file.box.h();
    sim.run(later_steps);
    later_ = measure_ours(sim);
  }

  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }

  static void compare(const Ours& ours, const std::vector<double>& lammps,
                      const std::string& when) {
    ASSERT_EQ(lammps.size(), 20u);  // 18 components, fabric's count, sum of contact/atom
    const auto contact =
        lammps::compare_tensor(lammps_order(ours.fabric.contact.tensor), slice(lammps, 0));
    const auto normal =
        lammps::compare_tensor(lammps_order(ours.fabric.normal.tensor), slice(lammps, 1));
    const auto tangential = lammps::compare_tensor(
        lammps_order(ours.fabric.lammps_tangential.tensor), slice(lammps, 2));
    report(fmt::format(
        "{}: contacts flowarrest {} ({} with f^n < 0), LAMMPS compute fabric {}, contact/atom {}",
        when, ours.contacts, ours.tensile, lammps[18], lammps[19] / 2.0));
    report(describe(when + " contact anisotropy A^c", contact));
    report(describe(when + " normal-force anisotropy A^n", normal));
    report(describe(when + " tangential (LAMMPS form) A^t_L", tangential));
    report(fmt::format("{}: a_c {:.6f}, a_n {:.6f}, a_t {:.3e} (vector form), A^t_L norm {:.3e}",
                       when, ours.fabric.contact.magnitude, ours.fabric.normal.magnitude,
                       ours.fabric.tangential.magnitude,
                       half_norm(ours.fabric.lammps_tangential.tensor)));
    EXPECT_EQ(static_cast<double>(ours.contacts), lammps[18]);
    EXPECT_EQ(static_cast<double>(ours.contacts), lammps[19] / 2.0);
    EXPECT_GT(ours.contacts, 2500u);
    EXPECT_GT(contact.max_abs_value, 1e-3);
    EXPECT_GT(normal.max_abs_value, 1e-3);
    EXPECT_GT(tangential.max_abs_value, 1e-4);
    EXPECT_LT(contact.max_abs_diff, 1e-10);
    EXPECT_LT(normal.max_abs_diff, 1e-10);
    EXPECT_LT(tangential.max_abs_diff, 1e-10);
  }

  static inline std::string setup_error_;
  static inline std::unique_ptr<lammps::TempDir> dir_;
  static inline std::map<std::string, std::vector<double>> values_;
  static inline Ours start_, later_;
  static inline Mat3 h_ = Mat3::Identity();
};

TEST_F(FabricParity, StepZero) {
  compare(start_, values_.at("fabric0"), "step 0");
  // The tilted cell exercises the periodic images of a triclinic cell.
  EXPECT_GT(std::abs(h_(0, 1)), 0.1);
  EXPECT_GT(std::abs(h_(0, 2)), 0.1);
  EXPECT_GT(std::abs(h_(1, 2)), 0.1);
  const auto& p = values_.at("pressure0");
  ASSERT_EQ(p.size(), 6u);
  const auto pressure =
      lammps::compare_tensor(lammps_order(start_.stress), {p[0], p[1], p[2], p[3], p[4], p[5]});
  report(describe("step 0 contact stress vs LAMMPS virial pressure", pressure));
  EXPECT_LT(pressure.relative(), 1e-12);
}

TEST_F(FabricParity, AfterTenSteps) {
  compare(later_, values_.at("fabric1"), fmt::format("after {} steps", later_steps));
  // compute fabric invoked by thermo at the end of a step sees the ghost atoms' velocities of
  // that step's force computation, before the second half kick (comm_modify vel yes
  // communicates them before the forces only): the damping forces of contacts across the
  // periodic boundary then use a velocity dt/2 F/m out of date. The `run 0` above refreshes the
  // ghosts first. Reported, not checked: it is a property of LAMMPS, not of flowarrest.
  const auto& stale = values_.at("fabric_end_of_step");
  ASSERT_EQ(stale.size(), 20u);
  const auto normal =
      lammps::compare_tensor(lammps_order(later_.fabric.normal.tensor), slice(stale, 1));
  const auto tangential =
      lammps::compare_tensor(lammps_order(later_.fabric.lammps_tangential.tensor), slice(stale, 2));
  report(describe("LAMMPS at the end of the step itself (stale ghost velocities): A^n", normal));
  report(
      describe("LAMMPS at the end of the step itself (stale ghost velocities): A^t_L", tangential));
}

}  // namespace
}  // namespace flowarrest
