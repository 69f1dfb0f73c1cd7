// Parity of the contact models and the integrator with LAMMPS (pair gran/hooke/history and
// gran/hertz/history, fix nve/sphere) on one data file: a dense frictional packing (mu_s = 1) of
// 1000 spheres in a tilted triclinic cell, with the packing's own velocities and random angular
// velocities. Every test runs for each model (typed tests), at the same tolerances.
//
// (a) step 0 (`run 0`, no history update at setup): forces, torques, the virial pressure tensor
//     and the contact count;
// (a') the same at the positions LAMMPS dumps at step 0 (its read_data moves them by ulps), to
//     show that the step-0 force differences are round-off of the positions only;
// (b) after 2000 steps of nve/sphere in the fixed cell: unwrapped positions, velocities, angular
//     velocities, forces, the virial pressure tensor and the contact count.
//
// The measured differences are printed, so that `ctest -L lammps -V` (or --output-on-failure)
// shows them.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "contact/contact_models.hpp"
#include "io/lammps_data.hpp"
#include "lammps_runner.hpp"
#include "particles/initial_state.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

using lammps::paper_spec;
using lammps::report;

constexpr std::uint64_t steps = 2000;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

// A gas at phi = 0.3 is sheared slowly into a tilted cell (xy, xz, yz all nonzero, within
// LAMMPS' limit of half a box length), compacted to phi = 0.6 (above frictional jamming) and
// relaxed; then random angular velocities are set.
State tilted_dense_packing() {
  const SimulationSpec spec = paper_spec();
  GasSpec gas;
  gas.n = 1000;
  gas.volume_fraction = 0.3;
  gas.seed = 2024;
  const InitialState initial = random_gas(gas);

  Simulation shear(State{initial.box, initial.particles, 0}, spec);
  shear.setup();
  constexpr int shear_steps = 500;
  Mat3 increment = Mat3::Identity();
  increment(0, 1) = 0.20 / shear_steps;
  increment(0, 2) = 0.10 / shear_steps;
  increment(1, 2) = 0.15 / shear_steps;
  for (int s = 0; s < shear_steps; ++s) {
    shear.deform(increment);
    shear.step();
  }

  CompactionSpec compaction;
  compaction.target_volume_fraction = 0.6;
  compaction.strain_rate = 1e-2;
  compaction.relax_steps = 2000;
  State dense = compact(shear.state(), spec, compaction);
  dense.step = 0;

  std::mt19937_64 rng(99);
  for (Vec3& w : dense.particles.omega) {
    w = Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)) * 2e-3;
  }
  return dense;
}

constexpr const char* lammps_script =
    R"lmp(# flowarrest parity run: pair {pair_style} + fix nve/sphere
units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data packing.data
pair_style {pair_style} 1.0 1.0 0.5 0.25 1.0 1
pair_coeff * *
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep 0.02
fix 1 all nve/sphere
compute pv all pressure NULL virial
compute cn all contact/atom
compute nc all reduce sum c_cn
thermo_style custom step c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6] c_nc
thermo_modify format float %.17g
thermo {steps}
dump d all custom {steps} atoms.dump id mass radius x y z ix iy iz xu yu zu vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz c_cn
dump_modify d format float %.17g sort id
run 0
print "pressure0 $(c_pv[1]:%.17g) $(c_pv[2]:%.17g) $(c_pv[3]:%.17g) $(c_pv[4]:%.17g) $(c_pv[5]:%.17g) $(c_pv[6]:%.17g)" append values.txt screen no
print "contacts0 $(c_nc:%.17g)" append values.txt screen no
run {steps}
print "pressure1 $(c_pv[1]:%.17g) $(c_pv[2]:%.17g) $(c_pv[3]:%.17g) $(c_pv[4]:%.17g) $(c_pv[5]:%.17g) $(c_pv[6]:%.17g)" append values.txt screen no
print "contacts1 $(c_nc:%.17g)" append values.txt screen no
)lmp";

std::array<double, 6> lammps_order(const Mat3& t) {
  return {t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2)};
}

std::array<double, 6> pressure_from(const std::map<std::string, std::vector<double>>& values,
                                    const std::string& key) {
  const auto& v = values.at(key);
  if (v.size() != 6) throw std::runtime_error(key + " has not 6 components");
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

// Engine quantities reordered as the LAMMPS dump (sorted by id).
std::vector<Vec3> by_dump_order(const Particles& p, const std::vector<Vec3>& values,
                                const lammps::DumpFrame& frame) {
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < p.size(); ++i) index[p.id[i]] = i;
  std::vector<Vec3> out;
  for (double id : frame.values("id"))
    out.push_back(values.at(index.at(static_cast<std::int64_t>(id))));
  return out;
}

// Touching pairs whose trial tangential force (spring at its stored value, plus damping) exceeds
// the Coulomb limit in the current state: a diagnostic of how much of the sliding branch (and, at
// step 0 where every spring is zero, of the branch that drops the tangential force) a comparison
// exercises. After a step it is approximate: the forces of the step used the half-kicked
// velocities. (Hooke's forces: Hertz's are both multiplied by the same factor, so the comparison
// is the same.)
std::size_t contacts_at_coulomb_limit(const Simulation& sim) {
  const State& s = sim.state();
  const Particles& p = s.particles;
  const HookeHistory model{sim.spec().contact};
  const PairList& list = sim.neighbors().pairs();
  const auto shifts = image_shifts(s.box);
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      const Vec3 r_ij = p.position[i] - p.position[j] - shifts[list.image[k]];
      if (!spheres_overlap(squared_length(r_ij), p.radius[i], p.radius[j])) continue;
      const Vec3 n = r_ij.normalized();
      const Vec3 v_ij = p.velocity[i] - p.velocity[j];
      const Vec3 w =
          v_ij - v_ij.dot(n) * n - (p.radius[i] * p.omega[i] + p.radius[j] * p.omega[j]).cross(n);
      const double m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      const double overlap = p.radius[i] + p.radius[j] - r_ij.norm();
      const double normal = model.kn * overlap - m_eff * model.gamma_n * v_ij.dot(n);
      const Vec3 trial = -model.kt * sim.history().slots()[k] - m_eff * model.gamma_t * w;
      if (trial.norm() > model.mu_s * std::abs(normal)) ++count;
    }
  }
  return count;
}

// remapped_torque: the tolerance of the torques at LAMMPS' own positions. Hertz's tangential force
// is proportional to s = sqrt(delta R_eff), whose relative round-off is that of the overlap
// delta = R_i + R_j - r, ulps of r over delta (some 1e-14 at delta ~ 1e-2); Hooke's tangential
// force does not depend on delta.
struct Hooke {
  static constexpr ContactLaw law = ContactLaw::hooke_history;
  static constexpr const char* pair_style = "gran/hooke/history";
  static constexpr double remapped_torque = 1e-14;
};
struct Hertz {
  static constexpr ContactLaw law = ContactLaw::hertz_history;
  static constexpr const char* pair_style = "gran/hertz/history";
  static constexpr double remapped_torque = 1e-13;
};

SimulationSpec spec_of(ContactLaw law) {
  SimulationSpec spec = paper_spec();
  spec.contact_law = law;
  return spec;
}

void replace_all(std::string& text, const std::string& key, const std::string& value) {
  for (std::size_t at; (at = text.find(key)) != std::string::npos;)
    text.replace(at, key.size(), value);
}

// The packing, the LAMMPS run on it, and flowarrest's runs on the same file, done once for each
// model.
template <class Model>
class ContactParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { lammps::prepare_suite(prepare, setup_error_, {&dir_}); }

  static void prepare() {
    const std::string lmp = lammps::require_lmp();
    dir_ = std::make_unique<lammps::TempDir>();
    const State packing = tilted_dense_packing();
    const std::string data = (*dir_ / "packing.data").string();
    write_lammps_data(data, packing.box, packing.particles, "flowarrest tilted dense packing");

    std::string script = lammps_script;
    replace_all(script, "{steps}", std::to_string(steps));
    replace_all(script, "{pair_style}", Model::pair_style);
    const lammps::LmpRun run = lammps::run_lmp(lmp, dir_->path(), script);
    if (run.exit_code != 0) {
      setup_error_ =
          fmt::format("{} failed with exit code {}:\n{}", lmp, run.exit_code, run.log_tail);
      return;
    }
    const auto frames = lammps::read_dump(*dir_ / "atoms.dump");
    start_ = lammps::frame_at(frames, 0);
    end_ = lammps::frame_at(frames, steps);
    values_ = lammps::read_keyed_values(*dir_ / "values.txt");

    const DataFileState file = read_lammps_data(data);
    sim_ = std::make_unique<Simulation>(State{file.box, file.particles, 0}, spec_of(Model::law));
    sim_->setup();
    const State& s = sim_->state();
    // In the dump's order now: the run below may sort the spheres in space (at a neighbour-list
    // build), after which the particles' order is no longer that of these forces.
    start_force_ = by_dump_order(s.particles, s.particles.force, start_);
    start_torque_ = by_dump_order(s.particles, s.particles.torque, start_);
    start_pressure_ = lammps_order(sim_->contact_sums().virial / s.box.volume());
    start_contacts_ = sim_->contact_sums().contacts;
    start_sliding_ = contacts_at_coulomb_limit(*sim_);
    sim_->run(steps);

    // The same evaluation on the positions LAMMPS actually used: read_data maps every position of
    // a triclinic cell to fractional coordinates and back (Domain::remap), which moves it by a
    // few ulps; that accounts for most of the force differences at step 0.
    State remapped{file.box, file.particles, 0};
    std::map<std::int64_t, std::size_t> index;
    for (std::size_t i = 0; i < remapped.particles.size(); ++i) index[remapped.particles.id[i]] = i;
    const auto ids = start_.values("id");
    const auto x = start_.vectors("x", "y", "z");
    const auto image = start_.vectors("ix", "iy", "iz");
    for (std::size_t a = 0; a < ids.size(); ++a) {
      const std::size_t i = index.at(static_cast<std::int64_t>(ids[a]));
      remapped.particles.position[i] = x[a];
      remapped.particles.image[i] = image[a].cast<int>();
    }
    Simulation at_lammps_positions(std::move(remapped), spec_of(Model::law));
    at_lammps_positions.setup();
    const Particles& q = at_lammps_positions.state().particles;
    remapped_force_ = by_dump_order(q, q.force, start_);
    remapped_torque_ = by_dump_order(q, q.torque, start_);
    remapped_pressure_ = lammps_order(at_lammps_positions.contact_sums().virial /
                                      at_lammps_positions.state().box.volume());
  }

  static void TearDownTestSuite() {
    sim_.reset();
    dir_.reset();
  }

  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }

  static inline std::string setup_error_;
  static inline std::unique_ptr<lammps::TempDir> dir_;
  static inline lammps::DumpFrame start_, end_;
  static inline std::map<std::string, std::vector<double>> values_;
  static inline std::unique_ptr<Simulation> sim_;
  static inline std::vector<Vec3> start_force_, start_torque_;
  static inline std::array<double, 6> start_pressure_{};
  static inline std::size_t start_contacts_ = 0;
  static inline std::size_t start_sliding_ = 0;
  static inline std::vector<Vec3> remapped_force_, remapped_torque_;
  static inline std::array<double, 6> remapped_pressure_{};
};

class ModelNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return std::string(std::is_same_v<T, Hooke> ? "HookeHistory" : "HertzHistory");
  }
};
using Models = ::testing::Types<Hooke, Hertz>;
TYPED_TEST_SUITE(ContactParity, Models, ModelNames);

TYPED_TEST(ContactParity, StepZeroForcesTorquesAndPressure) {
  const Particles& p = TestFixture::sim_->state().particles;
  ASSERT_EQ(TestFixture::start_.rows.size(), p.size());
  const lammps::Difference force =
      lammps::compare(TestFixture::start_force_, TestFixture::start_.vectors("fx", "fy", "fz"));
  const lammps::Difference torque = lammps::compare(
      TestFixture::start_torque_, TestFixture::start_.vectors("tqx", "tqy", "tqz"));
  const lammps::TensorDifference pressure = lammps::compare_tensor(
      TestFixture::start_pressure_, pressure_from(TestFixture::values_, "pressure0"));
  const double lammps_contacts = TestFixture::values_.at("contacts0").at(0) / 2.0;
  // Masses (LAMMPS: 4 pi / 3 r^3 density from the data file's diameter and density).
  double mass_diff = 0.0;
  {
    std::vector<Vec3> per_particle(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) per_particle[i] = Vec3(p.mass[i], p.radius[i], 0);
    const auto ours = by_dump_order(p, per_particle, TestFixture::start_);
    const auto m = TestFixture::start_.values("mass");
    const auto r = TestFixture::start_.values("radius");
    for (std::size_t a = 0; a < ours.size(); ++a) {
      mass_diff = std::max(
          {mass_diff, std::abs(ours[a].x() - m[a]) / m[a], std::abs(ours[a].y() - r[a]) / r[a]});
    }
  }
  report(fmt::format("mass and radius: max relative difference {:.3e}", mass_diff));
  report(describe("step 0 force", force));
  report(describe("step 0 torque", torque));
  report(describe("step 0 virial pressure", pressure));
  report(fmt::format("step 0 contacts: flowarrest {}, LAMMPS {}; {} at the Coulomb limit",
                     TestFixture::start_contacts_, lammps_contacts, TestFixture::start_sliding_));

  EXPECT_EQ(mass_diff, 0.0);
  EXPECT_GT(force.max_abs_value, 0.0);
  EXPECT_GT(torque.max_abs_value, 0.0);
  EXPECT_LT(force.relative(), 1e-12);
  EXPECT_LT(torque.relative(), 1e-12);
  EXPECT_LT(pressure.relative(), 1e-12);
  EXPECT_GT(pressure.max_abs_value, 0.0);
  EXPECT_EQ(static_cast<double>(TestFixture::start_contacts_), lammps_contacts);
}

// The remaining force differences come from the ghost images: LAMMPS builds an image's position
// as x_j + H n (from fractional coordinates at a neighbour-list build), flowarrest subtracts H n
// from x_i - x_j, so a separation can differ by an ulp or two of the largest coordinate, which
// kn turns into a force. Bound: 8 ulps of the cell's diagonal, times kn.
TYPED_TEST(ContactParity, StepZeroAtLammpsRemappedPositions) {
  const lammps::Difference force =
      lammps::compare(TestFixture::remapped_force_, TestFixture::start_.vectors("fx", "fy", "fz"));
  const lammps::Difference torque = lammps::compare(
      TestFixture::remapped_torque_, TestFixture::start_.vectors("tqx", "tqy", "tqz"));
  const lammps::TensorDifference pressure = lammps::compare_tensor(
      TestFixture::remapped_pressure_, pressure_from(TestFixture::values_, "pressure0"));
  const Box& box = TestFixture::sim_->state().box;
  const double rounding_bound = 8.0 * std::numeric_limits<double>::epsilon() *
                                spec_of(TypeParam::law).contact.kn *
                                (box.h() * Vec3::Ones()).norm();
  report(describe("step 0 force at LAMMPS' positions", force));
  report(describe("step 0 torque at LAMMPS' positions", torque));
  report(describe("step 0 virial pressure at LAMMPS' positions", pressure));
  report(fmt::format("step 0 force rounding bound (8 ulps of the cell diagonal times kn): {:.3e}",
                     rounding_bound));
  EXPECT_LT(force.max_abs_diff, rounding_bound);
  EXPECT_LT(torque.relative(), TypeParam::remapped_torque);
  EXPECT_LT(pressure.relative(), 1e-14);
}

TYPED_TEST(ContactParity, After2000StepsPositionsVelocitiesAndPressure) {
  const State& s = TestFixture::sim_->state();
  const Particles& p = s.particles;
  ASSERT_EQ(TestFixture::end_.rows.size(), p.size());
  std::vector<Vec3> unwrapped(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    unwrapped[i] = p.position[i] + s.box.image_shift(p.image[i]);
  }
  const lammps::Difference position = lammps::compare(
      by_dump_order(p, unwrapped, TestFixture::end_), TestFixture::end_.vectors("xu", "yu", "zu"));
  const lammps::Difference velocity = lammps::compare(
      by_dump_order(p, p.velocity, TestFixture::end_), TestFixture::end_.vectors("vx", "vy", "vz"));
  const lammps::Difference omega =
      lammps::compare(by_dump_order(p, p.omega, TestFixture::end_),
                      TestFixture::end_.vectors("omegax", "omegay", "omegaz"));
  const lammps::Difference force = lammps::compare(by_dump_order(p, p.force, TestFixture::end_),
                                                   TestFixture::end_.vectors("fx", "fy", "fz"));
  const lammps::TensorDifference pressure = lammps::compare_tensor(
      lammps_order(TestFixture::sim_->contact_sums().virial / s.box.volume()),
      pressure_from(TestFixture::values_, "pressure1"));
  report(
      fmt::format("after {} steps unwrapped position: max |diff| {:.3e} (x {:.3e}, y {:.3e}, "
                  "z {:.3e})",
                  steps, position.max_abs_diff, position.component_diff[0],
                  position.component_diff[1], position.component_diff[2]));
  report(describe(fmt::format("after {} steps velocity", steps), velocity));
  report(describe(fmt::format("after {} steps angular velocity", steps), omega));
  report(describe(fmt::format("after {} steps force", steps), force));
  report(describe(fmt::format("after {} steps virial pressure", steps), pressure));
  report(
      fmt::format("after {} steps contacts: flowarrest {}, LAMMPS {}; about {} at the Coulomb "
                  "limit",
                  steps, TestFixture::sim_->contact_sums().contacts,
                  TestFixture::values_.at("contacts1").at(0) / 2.0,
                  contacts_at_coulomb_limit(*TestFixture::sim_)));

  EXPECT_LT(position.max_abs_diff, 1e-8);
  EXPECT_LT(velocity.relative(), 1e-8);
  EXPECT_LT(omega.relative(), 1e-8);
  EXPECT_LT(force.relative(), 1e-8);
  EXPECT_LT(pressure.relative(), 1e-10);
  EXPECT_EQ(static_cast<double>(TestFixture::sim_->contact_sums().contacts),
            TestFixture::values_.at("contacts1").at(0) / 2.0);
}

}  // namespace
}  // namespace flowarrest
