// The stress-controlled drift measures, through a probe (neighbor/displacement_probe.hpp), the
// displacements that decide whether the neighbour list and the candidates are out of date. They
// must be those of the list's own pass over the spheres after the drift, bit for bit, or the
// simulation would rebuild at other steps than before (and than LAMMPS), and the probe must not
// change the drift. Here in a cell that deforms under an applied stress far from the internal
// one, and in a fixed cell, on one and two threads, with the references renewed whenever they
// are out of date.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/chunks.hpp"
#include "integrate/stress_controlled.hpp"
#include "integrate/velocity_verlet.hpp"
#include "neighbor/displacement_bounds.hpp"
#include "neighbor/neighbor_list.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

struct Moving {
  Box box;
  Particles particles;
};

// 2500 spheres (three chunks) with random velocities and forces in a tilted cell.
Moving moving_spheres() {
  test::Random random(57);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(14.0, 15.0, 16.0), 2.5, -1.5, 3.0);
  Particles p;
  for (std::size_t k = 0; k < 2500; ++k) {
    const Vec3 fractional(random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1));
    const std::size_t i = p.add(static_cast<std::int64_t>(k + 1), random.uniform(0.45, 0.55), 1.0,
                                box.cartesian(fractional));
    p.velocity[i] = random.vector(-0.05, 0.05);
    p.omega[i] = random.vector(-0.05, 0.05);
    p.force[i] = random.vector(-1e-3, 1e-3);
    p.torque[i] = random.vector(-1e-3, 1e-3);
  }
  return Moving{box, std::move(p)};
}

// Renews what is out of date, as a simulation would, counting the renewals.
struct Renewals {
  int builds = 0, choices = 0;
  void renew(NeighborList& list, const NeighborList::Staleness& stale, Moving& s) {
    if (stale.list) {
      list.build(s.box, s.particles);
      ++builds;
    } else if (stale.candidates) {
      list.choose_candidates(s.box, s.particles);
      ++choices;
    }
  }
};

// The stress-controlled integrator for s, set up on `threads` threads: the internal stress near
// zero (no contacts counted, `virial` zero), applied 1e-3 with shear, so the cell moves.
StressControlledIntegrator deforming_cell(const Moving& s, const Mat3& virial, int threads) {
  StressControlledIntegrator cell(
      StressControlSpec::lammps_nph_sphere(StressControlSpec::paper_stress(1e-3, 4e-4),
                                           s.particles.size(), 10.0, 1.0, 0.0),
      0.02);
  cell.set_threads(threads);
  cell.setup(s.box, s.particles, virial);
  return cell;
}

TEST(DisplacementProbe, TheDriftMeasuresWhatTheListsOwnPassMeasures) {
  for (const int threads : {1, 2}) {
    Moving s = moving_spheres();
    NeighborList list(0.3, 0.005);
    list.build(s.box, s.particles);
    const Mat3 virial = Mat3::Zero();
    StressControlledIntegrator cell = deforming_cell(s, virial, threads);
    std::vector<std::array<double, 2>> probed, passed;
    Renewals renewals;
    for (int step = 0; step < 400; ++step) {
      StressControlledIntegrator unprobed = cell;
      Moving copy = s;
      const DisplacementProbe probe = list.probe(probed);
      cell.first_half(s.box, s.particles, virial, &probe);
      unprobed.first_half(copy.box, copy.particles, virial);
      ASSERT_EQ(s.box.h(), copy.box.h()) << "step " << step;
      ASSERT_EQ(s.particles.position, copy.particles.position) << "step " << step;
      ASSERT_EQ(s.particles.velocity, copy.particles.velocity) << "step " << step;
      list.displacement_maxima(copy.box, copy.particles, threads, passed);
      ASSERT_EQ(probed, passed) << "step " << step << ", " << threads << " thread(s)";
      const NeighborList::Staleness stale = list.staleness_from(s.box, probed);
      const NeighborList::Staleness direct = list.staleness(copy.box, copy.particles, threads);
      ASSERT_EQ(stale.list, direct.list);
      ASSERT_EQ(stale.candidates, direct.candidates);
      renewals.renew(list, stale, s);
      cell.second_half(s.box, s.particles, virial);
    }
    // Both references were renewed on the way, so both were measured from fresh and old ones.
    EXPECT_GT(renewals.builds, 0) << threads << " thread(s)";
    EXPECT_GT(renewals.choices, 2) << threads << " thread(s)";
    // And the cell moved: the affine part of the displacements was not zero.
    EXPECT_GT((s.box.h() - moving_spheres().box.h()).norm(), 1e-3);
  }
}

TEST(DisplacementProbe, TheFixedCellDriftMeasuresWhatTheListsOwnPassMeasures) {
  for (const int threads : {1, 2}) {
    Moving s = moving_spheres();
    NeighborList list(0.3, 0.005);
    list.build(s.box, s.particles);
    VelocityVerlet verlet(0.02);
    verlet.set_threads(threads);
    std::vector<std::array<double, 2>> probed, passed;
    Renewals renewals;
    for (int step = 0; step < 400; ++step) {
      Particles copy = s.particles;
      const DisplacementProbe probe = list.probe(probed);
      verlet.first_half(s.box, s.particles, &probe);
      verlet.first_half(s.box, copy);
      ASSERT_EQ(s.particles.position, copy.position) << "step " << step;
      list.displacement_maxima(s.box, copy, threads, passed);
      ASSERT_EQ(probed, passed) << "step " << step << ", " << threads << " thread(s)";
      renewals.renew(list, list.staleness_from(s.box, probed), s);
      verlet.second_half(s.particles);
    }
    EXPECT_GT(renewals.builds, 0) << threads << " thread(s)";
    EXPECT_GT(renewals.choices, 2) << threads << " thread(s)";
  }
}

// The bounds carried through drifts that measure only their speeds
// (neighbor/displacement_bounds.hpp) are never below the displacements the list's own pass
// measures, and where they say the list and the candidates are fresh the measured decision says
// so too; they say it for most steps (else they would save nothing); a speeds-only drift moves
// the spheres as a drift without probe does. In the deforming stress-controlled cell and in a
// fixed cell, on one and two threads.
struct BoundsCheck {
  int steps_fresh_by_bounds = 0;
  Renewals renewals;
  // After a drift of s from `before`, whose speeds the probe measured.
  void check(NeighborList& list, DisplacementBounds& bounds, const Box& before, Moving& s,
             double stretch, double dt, const std::vector<double>& chunk_speed, int threads,
             int step) {
    const double max_speed = std::sqrt(*std::max_element(chunk_speed.begin(), chunk_speed.end()));
    bounds.drifted(before, s.box, stretch, dt, max_speed);
    std::vector<std::array<double, 2>> passed;
    list.displacement_maxima(s.box, s.particles, threads, passed);
    double list_sq = 0.0, candidate_sq = 0.0;
    for (const auto& m : passed)
      list_sq = std::max(list_sq, m[0]), candidate_sq = std::max(candidate_sq, m[1]);
    ASSERT_GE(bounds.list(), std::sqrt(list_sq)) << "step " << step;
    ASSERT_GE(bounds.candidates(), std::sqrt(candidate_sq)) << "step " << step;
    const NeighborList::Staleness stale = list.staleness_from(s.box, passed);
    if (list.surely_fresh(s.box, bounds.list(), bounds.candidates())) {
      ASSERT_FALSE(stale.list || stale.candidates) << "step " << step;
      ++steps_fresh_by_bounds;
    }
    const int builds = renewals.builds, choices = renewals.choices;
    renewals.renew(list, stale, s);
    if (renewals.builds > builds) bounds.built();
    if (renewals.choices > choices) bounds.chosen();
  }
};

TEST(DisplacementBounds, HoldInTheDeformingCell) {
  for (const int threads : {1, 2}) {
    Moving s = moving_spheres();
    NeighborList list(0.3, 0.005);
    list.build(s.box, s.particles);
    const Mat3 virial = Mat3::Zero();
    StressControlledIntegrator cell = deforming_cell(s, virial, threads);
    DisplacementBounds bounds;
    bounds.built();
    BoundsCheck check;
    std::vector<std::array<double, 2>> unused;
    std::vector<double> speeds(chunk_count(s.particles.size()));
    for (int step = 0; step < 400; ++step) {
      StressControlledIntegrator unprobed = cell;
      Moving copy = s;
      DisplacementProbe probe = list.probe(unused);
      probe.built = probe.chosen = nullptr;
      probe.chunk_speed = &speeds;
      const Box before = s.box;
      cell.first_half(s.box, s.particles, virial, &probe);
      unprobed.first_half(copy.box, copy.particles, virial);
      ASSERT_EQ(s.particles.position, copy.particles.position) << "step " << step;
      ASSERT_EQ(s.particles.velocity, copy.particles.velocity) << "step " << step;
      check.check(list, bounds, before, s, cell.drift_stretch(), 0.02, speeds, threads, step);
      if (HasFatalFailure()) return;
      cell.second_half(s.box, s.particles, virial);
    }
    EXPECT_GT(check.renewals.builds, 0) << threads << " thread(s)";
    EXPECT_GT(check.renewals.choices, 2) << threads << " thread(s)";
    // These spheres move fast for their candidate gap (chosen again every few steps): the bounds
    // decide some 50 of the 400 steps.
    EXPECT_GT(check.steps_fresh_by_bounds, 25) << threads << " thread(s)";
  }
}

TEST(DisplacementBounds, HoldInTheFixedCell) {
  for (const int threads : {1, 2}) {
    Moving s = moving_spheres();
    NeighborList list(0.3, 0.005);
    list.build(s.box, s.particles);
    VelocityVerlet verlet(0.02);
    verlet.set_threads(threads);
    DisplacementBounds bounds;
    bounds.built();
    BoundsCheck check;
    std::vector<std::array<double, 2>> unused;
    std::vector<double> speeds(chunk_count(s.particles.size()));
    for (int step = 0; step < 400; ++step) {
      Particles copy = s.particles;
      DisplacementProbe probe = list.probe(unused);
      probe.built = probe.chosen = nullptr;
      probe.chunk_speed = &speeds;
      const Box before = s.box;
      verlet.first_half(s.box, s.particles, &probe);
      verlet.first_half(s.box, copy);
      ASSERT_EQ(s.particles.position, copy.position) << "step " << step;
      check.check(list, bounds, before, s, 1.0, 0.02, speeds, threads, step);
      if (HasFatalFailure()) return;
      verlet.second_half(s.particles);
    }
    EXPECT_GT(check.renewals.builds, 0) << threads << " thread(s)";
    EXPECT_GT(check.renewals.choices, 2) << threads << " thread(s)";
    // These spheres move fast for their candidate gap (chosen again every few steps): the bounds
    // decide some 50 of the 400 steps.
    EXPECT_GT(check.steps_fresh_by_bounds, 25) << threads << " thread(s)";
  }
}

// Bounds that are not numbers (a blow-up's velocities) prove nothing; zero bounds prove the
// fresh list fresh.
TEST(DisplacementBounds, NotANumberProvesNothing) {
  Moving s = moving_spheres();
  NeighborList list(0.3, 0.005);
  list.build(s.box, s.particles);
  EXPECT_TRUE(list.surely_fresh(s.box, 0.0, 0.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(list.surely_fresh(s.box, nan, 0.0));
  EXPECT_FALSE(list.surely_fresh(s.box, 0.0, nan));
  EXPECT_FALSE(list.surely_fresh(s.box, std::numeric_limits<double>::infinity(), 0.0));
}

TEST(DisplacementBounds, SpectralNormBoundIsAnUpperBound) {
  test::Random random(5);
  for (int k = 0; k < 1000; ++k) {
    Mat3 m;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m(a, b) = random.uniform(-1.0, 1.0);
    }
    const bool near_identity = k % 2 == 0;  // a cell's step-to-step map
    if (near_identity) m = Mat3::Identity() + 1e-3 * m;
    const double norm = Eigen::JacobiSVD<Mat3>(m).singularValues()(0);
    ASSERT_GE(spectral_norm_bound(m), norm) << m;
    if (near_identity) {
      EXPECT_LT(spectral_norm_bound(m), norm * (1.0 + 1e-2)) << m;
    }
  }
}

}  // namespace
}  // namespace flowarrest
