// Parity of the stress-controlled cell with LAMMPS `fix nph/sphere` (physics.md "Box dynamics"):
//   fix 1 all nph/sphere x PA PA 10 y PA PA 10 z PA PA 10 xy T T 10 xz 0 0 10 yz 0 0 10
//         ptemp 1.0 drag 0.01 nreset 1 pchain 0 flip yes
// with PA = p_a = 1e-4, T = -tau_a = -0.3 p_a, N = 1000, mu_s = 1 and the paper's contacts.
//  (b) from the same dilute state (phi = 0.05, at rest) to t = 1000: phi(t) and the cell matrix
//      agree within 1% while phi < 0.5 (collisions make the runs diverge later); both curves are
//      written to a CSV ($FLOWARREST_PARITY_CSV, default stress_control_parity.csv in the working
//      directory) for docs/figures/ (python/plot_stress_control_parity.py draws them).
//  (a) from the same dense, moving state (flowarrest's state at the end of (b): phi ~ 0.58,
//      p ~ p_a, with its velocities and angular velocities; the cell starts at rest), 2000 steps:
//      the cell matrix and the pressure tensor (contact + kinetic) agree to 1e-6 relative.
//  (c) flips: a sheared dilute gas (N = 200, thermal velocities, tau = 0.03) that flips 3 times in
//      2400 steps. The runs agree to round-off until the first flip; after it LAMMPS differs,
//      because it keeps the reference cell of the step's start for the deviatoric force of the
//      half-step after the flip (H' Sigma(H0) H'^T with H' = H M; flowarrest moves H0 to H0 M,
//      which keeps the dynamics invariant). For an xy flip that is an extra compaction kick of dt
//      (lx/ly) tau V / W on omega_dot_xx; the test reports the differences.
// The measured differences are printed (ctest -L lammps -V).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "barostat_helpers.hpp"
#include "io/lammps_data.hpp"
#include "lammps_runner.hpp"
#include "particles/initial_state.hpp"

namespace flowarrest {
namespace {

using lammps::report;

using test::CellSample;

constexpr double p_a = 1e-4;
constexpr double stress_ratio = 0.3;
constexpr double drag = 0.01;  // LAMMPS drag: gamma_box = 2 drag / Pdamp = 2e-3
constexpr std::uint64_t dilute_steps = 50000, dilute_every = 250;
constexpr std::uint64_t dense_steps = 2000, dense_every = 100;

constexpr const char* lammps_script =
    R"lmp(# flowarrest parity run: fix nph/sphere, the paper's cell
units lj
atom_style sphere
boundary p p p
comm_modify vel yes
read_data state.data
pair_style gran/hooke/history 1.0 1.0 0.5 0.25 1.0 1
pair_coeff * *
neighbor 0.3 bin
neigh_modify delay 0 every 1 check yes
timestep 0.02
fix 1 all nph/sphere x {pa} {pa} 10 y {pa} {pa} 10 z {pa} {pa} 10 xy {pxy} {pxy} 10 xz 0 0 10 yz 0 0 10 ptemp 1.0 drag {drag} nreset 1 pchain 0 flip yes
compute pv all pressure NULL virial
compute kt all temp/sphere
compute cn all contact/atom
compute nc all reduce sum c_cn
thermo 5000
fix out all print {every} "$(step) $(lx:%.17g) $(ly:%.17g) $(lz:%.17g) $(xy:%.17g) $(xz:%.17g) $(yz:%.17g) $(c_pv[1]:%.17g) $(c_pv[2]:%.17g) $(c_pv[3]:%.17g) $(c_pv[4]:%.17g) $(c_pv[5]:%.17g) $(c_pv[6]:%.17g) $(c_kt[1]:%.17g) $(c_kt[2]:%.17g) $(c_kt[3]:%.17g) $(c_kt[4]:%.17g) $(c_kt[5]:%.17g) $(c_kt[6]:%.17g) $(c_nc:%.17g)" file series.txt screen no
run {steps}
)lmp";

std::string script_for(std::uint64_t steps, std::uint64_t every, double pressure = p_a,
                       double shear = stress_ratio * p_a) {
  std::string s = lammps_script;
  const std::map<std::string, std::string> values = {{"{pa}", fmt::format("{:.17g}", pressure)},
                                                     {"{pxy}", fmt::format("{:.17g}", -shear)},
                                                     {"{drag}", fmt::format("{:.17g}", drag)},
                                                     {"{every}", std::to_string(every)},
                                                     {"{steps}", std::to_string(steps)}};
  for (const auto& [key, value] : values) {
    for (std::size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
  }
  return s;
}

Mat3 symmetric_of(const double* v) {  // LAMMPS order xx yy zz xy xz yz
  Mat3 m;
  m << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  return m;
}

// The lines of fix print: step, the cell, the virial pressure, the kinetic tensor, 2 x contacts.
std::map<std::int64_t, CellSample> read_lammps_series(const std::filesystem::path& path,
                                                      double solid_volume) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::map<std::int64_t, CellSample> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::vector<double> v;
    for (double x; words >> x;) v.push_back(x);
    if (v.size() != 20) throw std::runtime_error("bad line in " + path.string() + ": " + line);
    CellSample c;
    c.step = static_cast<std::int64_t>(v[0]);
    c.h << v[1], v[4], v[5], 0.0, v[2], v[6], 0.0, 0.0, v[3];
    const double volume = v[1] * v[2] * v[3];
    c.contact_pressure = symmetric_of(&v[7]);
    c.pressure = c.contact_pressure + symmetric_of(&v[13]) / volume;
    c.volume_fraction = solid_volume / volume;
    c.contacts = v[19] / 2.0;
    out[c.step] = c;
  }
  return out;
}

double relative(const Mat3& a, const Mat3& b) {
  const double scale = b.cwiseAbs().maxCoeff();
  return scale > 0.0 ? (a - b).cwiseAbs().maxCoeff() / scale : (a - b).cwiseAbs().maxCoeff();
}

SimulationSpec parity_spec(std::size_t n, double pressure = p_a,
                           double shear = stress_ratio * p_a) {
  SimulationSpec spec = test::paper_contacts(1.0);
  spec.stress_control = StressControlSpec::lammps_nph_sphere(
      StressControlSpec::paper_stress(pressure, shear), n, 10.0, 1.0, drag);
  return spec;
}

class NphSphereParity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    lammps::prepare_suite(prepare, setup_error_, {&dilute_dir_, &dense_dir_});
  }

  static bool run_lammps(const std::string& lmp, const lammps::TempDir& dir, std::uint64_t steps,
                         std::uint64_t every) {
    const lammps::LmpRun run = lammps::run_lmp(lmp, dir.path(), script_for(steps, every));
    if (run.exit_code != 0) {
      setup_error_ =
          fmt::format("{} failed with exit code {}:\n{}", lmp, run.exit_code, run.log_tail);
      return false;
    }
    return true;
  }

  static void prepare() {
    const std::string lmp = lammps::require_lmp();
    // (b) the dilute gas.
    GasSpec gas;
    gas.n = 1000;
    gas.volume_fraction = 0.05;
    gas.seed = 7;
    const InitialState initial = random_gas(gas);
    for (double d : initial.particles.diameter)
      solid_volume_ += 3.14159265358979323846 / 6.0 * d * d * d;
    dilute_dir_ = std::make_unique<lammps::TempDir>();
    write_lammps_data((*dilute_dir_ / "state.data").string(), initial.box, initial.particles,
                      "flowarrest dilute gas");
    if (!run_lammps(lmp, *dilute_dir_, dilute_steps, dilute_every)) return;
    lammps_dilute_ = read_lammps_series(*dilute_dir_ / "series.txt", solid_volume_);
    {
      const DataFileState file = read_lammps_data((*dilute_dir_ / "state.data").string());
      Simulation sim(State{file.box, file.particles, 0}, parity_spec(file.particles.size()));
      ours_dilute_ = test::run_sampled(sim, dilute_steps, dilute_every);
      dilute_flips_ = sim.flips();
      // (a) the dense state: where flowarrest's run ended.
      dense_dir_ = std::make_unique<lammps::TempDir>();
      write_lammps_data((*dense_dir_ / "state.data").string(), sim.state().box,
                        sim.state().particles, "flowarrest dense moving packing");
    }
    if (!run_lammps(lmp, *dense_dir_, dense_steps, dense_every)) return;
    lammps_dense_ = read_lammps_series(*dense_dir_ / "series.txt", solid_volume_);
    const DataFileState file = read_lammps_data((*dense_dir_ / "state.data").string());
    Simulation sim(State{file.box, file.particles, 0}, parity_spec(file.particles.size()));
    ours_dense_ = test::run_sampled(sim, dense_steps, dense_every);
    dense_flips_ = sim.flips();
  }

  static void TearDownTestSuite() {
    dilute_dir_.reset();
    dense_dir_.reset();
  }

  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }

  static inline std::string setup_error_;
  static inline std::unique_ptr<lammps::TempDir> dilute_dir_, dense_dir_;
  static inline double solid_volume_ = 0.0;
  static inline std::map<std::int64_t, CellSample> lammps_dilute_, lammps_dense_;
  static inline std::vector<CellSample> ours_dilute_, ours_dense_;
  static inline std::uint64_t dilute_flips_ = 0, dense_flips_ = 0;
};

TEST_F(NphSphereParity, DenseMovingStateCellAndPressureOver2000Steps) {
  ASSERT_EQ(ours_dense_.size(), dense_steps / dense_every + 1);
  double cell_max = 0.0, pressure_max = 0.0, contact_max = 0.0;
  std::size_t compared = 0;
  for (const CellSample& ours : ours_dense_) {
    const auto it = lammps_dense_.find(ours.step);
    if (it == lammps_dense_.end()) continue;
    const CellSample& theirs = it->second;
    const double cell = relative(ours.h, theirs.h);
    const double pressure = relative(ours.pressure, theirs.pressure);
    const double contact = relative(ours.contact_pressure, theirs.contact_pressure);
    cell_max = std::max(cell_max, cell);
    pressure_max = std::max(pressure_max, pressure);
    contact_max = std::max(contact_max, contact);
    ++compared;
    if (ours.step % 500 == 0) {
      report(
          fmt::format("dense step {:5d}: phi {:.5f}, p {:.4e}, contacts {} / LAMMPS {}; relative "
                      "difference: cell {:.2e}, pressure tensor {:.2e}, contact part {:.2e}",
                      ours.step, ours.volume_fraction, ours.pressure.trace() / 3, ours.contacts,
                      theirs.contacts, cell, pressure, contact));
    }
  }
  const CellSample& last = ours_dense_.back();
  report(fmt::format(
      "dense, {} samples over {} steps (flips: {}): max relative difference cell {:.2e}, "
      "pressure tensor {:.2e} (contact part {:.2e}); start phi {:.4f}, end xy/lx {:.3f}",
      compared, dense_steps, dense_flips_, cell_max, pressure_max, contact_max,
      ours_dense_.front().volume_fraction, last.h(0, 1) / last.h(0, 0)));
  EXPECT_GE(compared, ours_dense_.size() - 1);
  EXPECT_GT(ours_dense_.front().volume_fraction, 0.55);
  EXPECT_LT(cell_max, 1e-6);
  EXPECT_LT(pressure_max, 1e-6);
  EXPECT_EQ(last.contacts, lammps_dense_.at(last.step).contacts);
}

TEST_F(NphSphereParity, DiluteCompactionWithinOnePercentWhilePhiBelowHalf) {
  const char* env = std::getenv("FLOWARREST_PARITY_CSV");
  const std::string csv_path = env != nullptr && *env != '\0' ? env : "stress_control_parity.csv";
  std::ofstream csv(csv_path);
  csv << "# fix nph/sphere parity from phi = 0.05 (N = 1000, mu_s = 1, p_a = 1e-4, tau_a/p_a = 0.3,"
         " Pdamp 10, ptemp 1, drag 0.01); f = flowarrest, l = LAMMPS; rel_* = relative "
         "differences\n";
  csv << "t,phi_f,phi_l,lx_f,lx_l,ly_f,ly_l,lz_f,lz_l,xy_f,xy_l,xz_f,xz_l,yz_f,yz_l,"
         "p_contact_f,p_contact_l,rel_phi,rel_cell\n";
  double phi_max = 0.0, cell_max = 0.0, last_phi = 0.0;
  std::size_t compared = 0;
  double diverged_phi = 0.0;  // phi where the cells first differ by 1e-6
  for (const CellSample& ours : ours_dilute_) {
    const auto it = lammps_dilute_.find(ours.step);
    if (it == lammps_dilute_.end()) continue;
    const CellSample& theirs = it->second;
    const double phi =
        std::abs(ours.volume_fraction - theirs.volume_fraction) / theirs.volume_fraction;
    const double cell = relative(ours.h, theirs.h);
    csv << fmt::format("{:.6g}", ours.step * 0.02);
    csv << fmt::format(",{:.10g},{:.10g}", ours.volume_fraction, theirs.volume_fraction);
    const int entries[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (const auto& e : entries)
      csv << fmt::format(",{:.12g},{:.12g}", ours.h(e[0], e[1]), theirs.h(e[0], e[1]));
    csv << fmt::format(",{:.6e},{:.6e},{:.3e},{:.3e}\n", ours.contact_pressure.trace() / 3,
                       theirs.contact_pressure.trace() / 3, phi, cell);
    if (diverged_phi == 0.0 && cell > 1e-6) diverged_phi = theirs.volume_fraction;
    if (ours.step % 2500 == 0) {
      report(fmt::format(
          "dilute t {:6.0f}: phi {:.4f} / LAMMPS {:.4f}, xy/lx {:.3f}; relative difference "
          "phi {:.1e}, cell {:.1e}",
          ours.step * 0.02, ours.volume_fraction, theirs.volume_fraction,
          ours.h(0, 1) / ours.h(0, 0), phi, cell));
    }
    if (theirs.volume_fraction >= 0.5 || ours.volume_fraction >= 0.5) continue;
    phi_max = std::max(phi_max, phi);
    cell_max = std::max(cell_max, cell);
    last_phi = theirs.volume_fraction;
    ++compared;
  }
  report(fmt::format(
      "dilute, {} samples with phi < 0.5 (up to {:.3f}; flips {}): max relative "
      "difference phi {:.2e}, cell {:.2e}; the cells first differ by 1e-6 at phi {:.3f}; "
      "curves in {}",
      compared, last_phi, dilute_flips_, phi_max, cell_max, diverged_phi, csv_path));
  EXPECT_GT(compared, 100u);
  EXPECT_GT(last_phi, 0.45);
  EXPECT_LT(phi_max, 0.01);
  EXPECT_LT(cell_max, 0.01);
  EXPECT_GT(ours_dilute_.back().volume_fraction, 0.5);
}

// Flips of the xy tilt seen in a series: jumps of the tilt by about one length.
int flips_in(const std::vector<CellSample>& series) {
  int flips = 0;
  for (std::size_t k = 1; k < series.size(); ++k) {
    if (std::abs(series[k].h(0, 1) - series[k - 1].h(0, 1)) > 0.5 * series[k].h(0, 0)) ++flips;
  }
  return flips;
}

// Its own LAMMPS run, apart from the fixture's (so that it does not wait for the long runs).
TEST(NphSphereFlips, AgreeUntilTheFirstFlip) {
  const std::string lmp = lammps::find_lmp();
  ASSERT_FALSE(lmp.empty()) << "LAMMPS not found: put `lmp` on PATH (or set FLOWARREST_LMP)";
  GasSpec gas;
  gas.n = 200;
  gas.volume_fraction = 0.05;
  gas.seed = 11;
  InitialState initial = random_gas(gas);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 0.1);
  for (Vec3& v : initial.particles.velocity) v = Vec3(normal(rng), normal(rng), normal(rng));
  double solid = 0.0;
  for (double d : initial.particles.diameter) solid += 3.14159265358979323846 / 6.0 * d * d * d;
  const double pressure = 200 * 0.01 / initial.box.volume(), shear = 0.03;
  const std::uint64_t steps = 2400, every = 10;
  lammps::TempDir dir;
  write_lammps_data((dir / "state.data").string(), initial.box, initial.particles, "sheared gas");
  const lammps::LmpRun lmp_run =
      lammps::run_lmp(lmp, dir.path(), script_for(steps, every, pressure, shear));
  if (lmp_run.exit_code != 0) {
    dir.keep();
    FAIL() << "lmp failed: " << lmp_run.log_tail;
  }
  const auto theirs = read_lammps_series(dir / "series.txt", solid);
  std::vector<CellSample> theirs_list;
  for (const auto& [step, c] : theirs) theirs_list.push_back(c);
  const DataFileState file = read_lammps_data((dir / "state.data").string());
  Simulation sim(State{file.box, file.particles, 0},
                 parity_spec(file.particles.size(), pressure, shear));
  const std::vector<CellSample> ours = test::run_sampled(sim, steps, every);
  // Compare the lattices, not the bases: flips may happen at different steps (each program flips
  // at its own neighbour-list rebuilds), so compare the lengths and the tilts modulo the lengths.
  auto reduced = [](const Mat3& h) {
    Mat3 r = h;
    r(1, 2) -= std::round(r(1, 2) / r(1, 1)) * r(1, 1);
    r(0, 2) -= std::round(r(0, 2) / r(0, 0)) * r(0, 0);
    r(0, 1) -= std::round(r(0, 1) / r(0, 0)) * r(0, 0);
    return r;
  };
  double before = 0.0, after_max = 0.0;
  std::int64_t first_flip = -1;
  for (std::size_t k = 0; k < ours.size(); ++k) {
    const auto it = theirs.find(ours[k].step);
    if (it == theirs.end()) continue;
    const bool flipped =
        k > 0 && (std::abs(ours[k].h(0, 1) - ours[k - 1].h(0, 1)) > 0.5 * ours[k].h(0, 0) ||
                  std::abs(it->second.h(0, 1) - theirs.at(ours[k - 1].step).h(0, 1)) >
                      0.5 * ours[k].h(0, 0));
    if (flipped && first_flip < 0) first_flip = ours[k].step;
    const double diff = relative(reduced(ours[k].h), reduced(it->second.h));
    if (first_flip < 0) {
      before = std::max(before, diff);
    } else {
      after_max = std::max(after_max, diff);
    }
  }
  const double volume = initial.box.volume();
  const double kick = 0.02 * shear * volume / sim.stress_control()->spec().cell_mass;
  const CellSample& a = ours.back();
  const CellSample& b = theirs.at(a.step);
  report(fmt::format(
      "flips: flowarrest {} (counted {}), LAMMPS {}; first flip by step {}; cell (lengths, "
      "tilts modulo lengths) agrees to {:.1e} before it, differs by up to {:.1e} after "
      "(end: lx {:.6f} / {:.6f}, V {:.4f} / {:.4f}); LAMMPS' extra kick per xy flip "
      "dt tau V / W ~ {:.1e} on omega_dot_xx",
      sim.flips(), flips_in(ours), flips_in(theirs_list), first_flip, before, after_max, a.h(0, 0),
      b.h(0, 0), a.h.determinant(), b.h.determinant(), kick));
  EXPECT_EQ(sim.flips(), 3u);
  EXPECT_EQ(flips_in(ours), 3);
  EXPECT_EQ(flips_in(theirs_list), 3);
  EXPECT_GT(first_flip, 0);
  EXPECT_LT(before, 1e-10);
}

}  // namespace
}  // namespace flowarrest
