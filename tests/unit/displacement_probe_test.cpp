// The stress-controlled drift measures, through a probe (neighbor/displacement_probe.hpp), the
// displacements that decide whether the neighbour list and the candidates are out of date. They
// must be those of the list's own pass over the spheres after the drift, bit for bit, or the
// simulation would rebuild at other steps than before (and than LAMMPS), and the probe must not
// change the drift. Here in a cell that deforms under an applied stress far from the internal
// one, and in a fixed cell, on one and two threads, with the references renewed whenever they
// are out of date.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "integrate/stress_controlled.hpp"
#include "integrate/velocity_verlet.hpp"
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

TEST(DisplacementProbe, TheDriftMeasuresWhatTheListsOwnPassMeasures) {
  for (const int threads : {1, 2}) {
    Moving s = moving_spheres();
    NeighborList list(0.3, 0.005);
    list.build(s.box, s.particles);
    // Internal stress near zero (no contacts counted), applied 1e-3 with shear: the cell moves.
    const Mat3 virial = Mat3::Zero();
    StressControlledIntegrator cell(
        StressControlSpec::lammps_nph_sphere(StressControlSpec::paper_stress(1e-3, 4e-4),
                                             s.particles.size(), 10.0, 1.0, 0.0),
        0.02);
    cell.set_threads(threads);
    cell.setup(s.box, s.particles, virial);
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

}  // namespace
}  // namespace flowarrest
