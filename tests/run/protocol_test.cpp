// The protocol end to end at small N (physics.md "The protocol"), through the run directory:
// compaction of the dilute gas to phi > 0.55; a low applied shear stress arrests (detected, with
// the hold time, and the run stops there); a high one still flows when its step budget ends.
#include "run/protocol.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

#include "measure/packing.hpp"
#include "run/run_directory.hpp"
#include "run/timeseries.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {

void report(const std::string& line) {
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

struct Result {
  nlohmann::json summary;
  TimeSeries series;
  double seconds = 0.0;
};

Result run_protocol(const std::string& toml) {
  test::ScratchDir dir;
  const RunConfig config = test::config_from(toml);
  const auto start = std::chrono::steady_clock::now();
  Protocol protocol(config);
  RunDirectory out = RunDirectory::create(dir / "run", config, false);
  const StopReason reason = protocol.run({&out}, nullptr);
  Result r;
  r.summary = out.finish(protocol, reason).summary;
  r.series = read_timeseries(dir / "run/timeseries.csv");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

TEST(Protocol, CompactsTheGasToADensePacking) {
  const Result r = run_protocol(
      "[system]\nn = 400\nseed = 11\n[stress]\ntau_ratio = 0.3\n[run]\nt_max = 1500\n");
  const std::vector<double> phi = r.series.values("phi");
  EXPECT_EQ(phi.front(), 0.05);
  EXPECT_GT(phi.back(), 0.55);
  EXPECT_EQ(r.summary["status"], "finished");
  EXPECT_EQ(r.summary["stop_reason"], "t_max");
  EXPECT_EQ(r.series.rows.size(), 1501u);
  report(fmt::format("compaction N = 400: phi 0.05 -> {:.4f} at t = 1500, z = {:.2f}; {:.1f} s",
                     phi.back(), r.series.values("z").back(), r.seconds));
}

// The default volumetric drag was chosen so that the compaction is monotonic (physics.md): a
// drag too weak lets the heavy cell overshoot and bounce back, phi dropping by 0.04-0.2 as the
// packing becomes dense (docs/stress_control.md). The drop is looked for until 500 tau0 after phi
// first reaches 0.55: later, the sheared N = 400 packing dilates as it flows, by up to 6e-3
// (seed 22, from t = 1526 to 1953), which is not a bounce.
TEST(Protocol, CompactionWithTheDefaultDragIsMonotonic) {
  for (int seed : {21, 22, 23}) {
    const Result r = run_protocol(fmt::format(
        "[system]\nn = 400\nseed = {}\n[stress]\ntau_ratio = 0.2\n[run]\nt_max = 2000\n", seed));
    const std::vector<double> phi = r.series.values("phi");
    const std::vector<double> t = r.series.values("t");
    double peak = 0.0, drop = 0.0, t_dense = -1.0;
    for (std::size_t k = 0; k < phi.size(); ++k) {
      if (t_dense < 0.0 && phi[k] >= 0.55) t_dense = t[k];
      if (t_dense >= 0.0 && t[k] > t_dense + 500.0) break;
      peak = std::max(peak, phi[k]);
      drop = std::max(drop, peak - phi[k]);
    }
    EXPECT_GE(t_dense, 0.0) << "seed " << seed << ": phi never reached 0.55";
    EXPECT_LT(drop, 5e-3) << "seed " << seed;
    EXPECT_GT(phi.back(), 0.55) << "seed " << seed;
    report(fmt::format("compaction N = 400, seed {}: largest drop of phi {:.2e}, final phi {:.4f}",
                       seed, drop, phi.back()));
  }
}

TEST(Protocol, LowShearStressArrests) {
  // mu_s = 1 well below its transition (tau_a/p_a ~ 0.35 at N = 1e4). With a shear drag: without
  // one (the default) the arrested packing and the cell keep oscillating elastically, gamma_dot
  // falls below 1e-9 only after some 1e4-1e5 tau0 (docs/stress_control.md), too long for a test.
  const Result r = run_protocol(
      "[system]\nn = 400\nseed = 2\n[stress]\ntau_ratio = 0.1\n[run]\nt_max = 30000\n"
      "[cell]\nshear_drag = 2e-3\n[arrest]\ncriterion = \"gamma_dot\"\nhold_time = 200\n");
  EXPECT_EQ(r.summary["outcome"], "arrested");
  // The net-strain criterion saw the strain stop long before the paper's t_c: the drag-set delay
  // of docs/arrest.md. The back-dated t_stop is the start of the strain plateau that holds until
  // t_c, so it precedes t_c; it need not precede t_arrest: where the strain creeps by more than the
  // plateau tolerance after the net-strain criterion fired, the plateau starts after t_arrest (a
  // build with other FMA contractions gave t_stop 3893 > t_arrest 3589, t_c 9549).
  const double t_stop = r.summary["arrest"]["t_stop"].get<double>();
  EXPECT_LT(r.summary["arrest"]["t_arrest"].get<double>(),
            r.summary["arrest"]["t_c"].get<double>());
  EXPECT_LT(t_stop, r.summary["arrest"]["t_c"].get<double>());
  EXPECT_EQ(r.summary["stop_reason"], "arrested");
  EXPECT_FALSE(r.summary["censored"].get<bool>());
  const double t_c = r.summary["arrest"]["t_c"].get<double>();
  const auto& at = r.summary["state_at_arrest"];
  EXPECT_EQ(at["t"].get<double>(), t_c);
  EXPECT_LT(at["gamma_dot"].get<double>(), 1e-9);
  // Stopped once the hold time had passed, and below the threshold all that time.
  const double t_end = r.summary["t"].get<double>();
  EXPECT_NEAR(t_end, t_c + 200.0, 1.0 + 1e-9);
  const auto t = r.series.values("t");
  const auto g = r.series.values("gamma_dot");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= t_c) {
      EXPECT_LT(g[k], 1e-9) << "t = " << t[k];
    }
  }
  EXPECT_GT(at["phi"].get<double>(), 0.55);
  report(
      fmt::format("arrest N = 400, mu_s = 1, tau_a/p_a = 0.1: t_c = {} (interval [{}, {}]), phi "
                  "{:.4f}, z {:.3f}, mu {:.4f}; {} rejected crossings; {:.1f} s",
                  t_c, r.summary["arrest"]["crossing_interval"][0].get<double>(),
                  r.summary["arrest"]["crossing_interval"][1].get<double>(),
                  at["phi"].get<double>(), at["z"].get<double>(), at["mu"].get<double>(),
                  r.summary["arrest"]["rejected_crossings"].get<int>(), r.seconds));
}

TEST(Protocol, HighShearStressStillFlowsAtTheEnd) {
  const Result r =
      run_protocol("[system]\nn = 400\nseed = 3\n[stress]\ntau_ratio = 0.6\n[run]\nt_max = 3000\n");
  EXPECT_EQ(r.summary["outcome"], "flowing");
  EXPECT_EQ(r.summary["stop_reason"], "t_max");
  EXPECT_TRUE(r.summary["censored"].get<bool>());
  EXPECT_TRUE(r.summary["arrest"]["t_c"].is_null());
  const auto& late = r.summary["late_time_means"];
  EXPECT_GT(late["gamma_dot"].get<double>(), 1e-6);
  EXPECT_GT(late["phi"].get<double>(), 0.5);
  EXPECT_EQ(late["t_from"].get<double>(), 2400.0);
  EXPECT_EQ(late["rows"].get<int>(), 601);
  // A steady flow: the net rate (of the mean velocity gradient) is close to the mean rate.
  EXPECT_GT(late["net_gamma_dot"].get<double>(), 0.5 * late["gamma_dot"].get<double>());
  report(fmt::format(
      "flow N = 400, mu_s = 1, tau_a/p_a = 0.6: late (t > 2400) gamma_dot {:.3e} "
      "(net {:.3e}), phi {:.4f}, z {:.3f}, mu {:.4f}; {:.1f} s",
      late["gamma_dot"].get<double>(), late["net_gamma_dot"].get<double>(),
      late["phi"].get<double>(), late["z"].get<double>(), late["mu"].get<double>(), r.seconds));
}

// With the default drags (no shear drag) an arrested packing and the cell keep oscillating
// elastically: gamma_dot, a norm, stays above the paper's threshold, so its criterion never
// confirms arrest, while the net rate of the late window is an order of magnitude lower and far
// below any flow (docs/arrest.md).
TEST(Protocol, ArrestedPackingWithoutShearDragOscillatesAboutNoNetStrain) {
  const Result r = run_protocol(
      "[system]\nn = 400\nseed = 2\n[stress]\ntau_ratio = 0.1\n[run]\nt_max = 6000\n"
      "stop_at_arrest = false\n[arrest]\ncriterion = \"gamma_dot\"\n");
  EXPECT_TRUE(r.summary["arrest"]["t_c"].is_null());  // the arrest threshold 1e-9 is not reached
  EXPECT_EQ(r.summary["outcome"], "undecided");       // the paper's criterion decides here
  const auto& late = r.summary["late_time_means"];
  const double mean = late["gamma_dot"].get<double>(), net = late["net_gamma_dot"].get<double>();
  EXPECT_GT(mean, 1e-9);
  EXPECT_LT(net, 0.2 * mean);
  EXPECT_LT(net, 1e-6);
  report(
      fmt::format("N = 400, tau_a/p_a = 0.1, default drags: late (t > {}) gamma_dot {:.2e}, "
                  "net {:.2e}, phi {:.4f}",
                  late["t_from"].get<double>(), mean, net, late["phi"].get<double>()));
}

// The same packing with the default criterion: arrested by the net strain over arrest.window,
// with no shear drag, and its back-dated arrest time where the strain (rebuilt here from the time
// series' l_* columns) stopped moving.
TEST(Protocol, ArrestedPackingWithoutShearDragIsArrestedByTheNetStrain) {
  const Result r = run_protocol(
      "[system]\nn = 400\nseed = 2\n[stress]\ntau_ratio = 0.1\n[run]\nt_max = 10000\n");
  ASSERT_EQ(r.summary["outcome"], "arrested") << r.summary["outcome_reason"];
  EXPECT_EQ(r.summary["stop_reason"], "arrested");
  const auto& a = r.summary["arrest"];
  const double t_arrest = a["t_arrest"].get<double>(), t_stop = a["t_stop"].get<double>();
  const double window = a["window"].get<double>(), tolerance = a["plateau_tolerance"].get<double>();
  EXPECT_DOUBLE_EQ(r.summary["t"].get<double>(), t_arrest);
  EXPECT_LT(a["net_shear_rate"].get<double>(), a["net_threshold"].get<double>());
  EXPECT_GT(t_stop, 500.0);  // after the compaction
  // Before the criterion fired: by about one window after a sharp stop, by less when the
  // packing creeps to a stop (here: a net rate falling slowly through 1e-8).
  EXPECT_LT(t_stop, t_arrest);
  EXPECT_GE(t_arrest, window);
  // The strain (int L dt, rebuilt from the rows' interval means l_*, L upper triangular): within
  // the tolerance of its final value from t_stop on, in shear and in volume, and not just before.
  const auto t = r.series.values("t");
  const char* const names[6] = {"l_xx", "l_yy", "l_zz", "l_xy", "l_xz", "l_yz"};
  const int index[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  std::vector<Mat3> strain(t.size(), Mat3::Zero());
  for (int c = 0; c < 6; ++c) {
    const auto l = r.series.values(names[c]);
    for (std::size_t k = 1; k < t.size(); ++k) {
      strain[k](index[c][0], index[c][1]) =
          strain[k - 1](index[c][0], index[c][1]) + l[k] * (t[k] - t[k - 1]);
    }
  }
  const auto distance = [&](std::size_t k) {
    const Mat3 d = strain[k] - strain.back();
    const Mat3 sym = 0.5 * (d + d.transpose());
    const Mat3 dev = sym - sym.trace() / 3.0 * Mat3::Identity();
    return std::max(std::sqrt(0.5 * (dev.array() * dev.array()).sum()), std::abs(d.trace()));
  };
  double before = 0.0, after = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= t_stop) after = std::max(after, distance(k));
    if (t[k] < t_stop && t[k] >= t_stop - 100.0) before = std::max(before, distance(k));
  }
  EXPECT_LE(after, tolerance * (1.0 + 1e-6));
  EXPECT_GT(before, 0.5 * tolerance);
  const auto& at = r.summary["state_at_arrest"];
  EXPECT_GT(at["phi"].get<double>(), 0.55);
  report(
      fmt::format("N = 400, tau_a/p_a = 0.1, no shear drag: t_stop = {}, t_arrest = {}, net "
                  "shear rate {:.2e}; phi {:.4f}, z {:.3f}",
                  t_stop, t_arrest, a["net_shear_rate"].get<double>(), at["phi"].get<double>(),
                  at["z"].get<double>()));
}

// The other initial states: a LAMMPS data file and another run's checkpoint (a packing put
// under a new applied stress, its springs kept and its clock restarted).
TEST(Protocol, StartsFromADataFileOrACheckpoint) {
  test::ScratchDir dir;
  const RunConfig first = test::config_from(
      "[system]\nn = 300\nseed = 6\n[stress]\ntau_ratio = 0.3\n[run]\nt_max = 1200\n");
  Protocol packing(first);
  RunDirectory out = RunDirectory::create(dir / "first", first, false);
  out.finish(packing, packing.run({&out}, nullptr));
  const State& dense = packing.simulation().state();
  ASSERT_GT(volume_fraction(dense.box, dense.particles), 0.55);

  RunConfig from_data = test::config_from(
      "[stress]\ntau_ratio = 0.5\n[run]\nt_max = 10\n[initial]\nsource = \"data\"\n"
      "file = \"" +
      (dir / "first/final.data") + "\"\n");
  Protocol a(from_data);
  EXPECT_EQ(a.step(), 0u);
  EXPECT_EQ(a.simulation().state().particles.size(), 300u);
  EXPECT_EQ(a.simulation().history().nonzero(), 0u);  // a data file has no springs
  const Row a0 = a.measure_row();
  EXPECT_NEAR(a0.m.volume_fraction, volume_fraction(dense.box, dense.particles), 1e-12);
  EXPECT_EQ(a0.m.coordination.contacts, packing.measure_row().m.coordination.contacts);

  RunConfig from_checkpoint = test::config_from(
      "[stress]\ntau_ratio = 0.5\n[run]\nt_max = 10\n[initial]\nsource = \"checkpoint\"\n"
      "file = \"" +
      (dir / "first/checkpoint.bin") + "\"\n");
  Protocol b(from_checkpoint);
  EXPECT_EQ(b.step(), 0u);
  EXPECT_GT(b.simulation().history().nonzero(), 0u);  // the springs carried on
  EXPECT_EQ(b.simulation().state().particles.position, dense.particles.position);
  RunDirectory out_b = RunDirectory::create(dir / "second", from_checkpoint, false);
  const StopReason reason = b.run({&out_b}, nullptr);
  EXPECT_EQ(reason, StopReason::t_max);
  const TimeSeries ts = read_timeseries(dir / "second/timeseries.csv");
  EXPECT_EQ(ts.rows.size(), 11u);
  EXPECT_EQ(ts.rows[0][ts.column("t")], 0.0);
  // The applied shear stress is the new one: P_xy = -0.5 p_a.
  EXPECT_EQ(b.simulation().stress_control()->spec().applied_stress(0, 1), -0.5e-4);
}

}  // namespace
}  // namespace flowarrest
