// The neighbour list against brute force over periodic images, at a build and while the spheres
// move and the cell deforms between builds.
#include "neighbor/neighbor_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "contact/avx512_lanes.hpp"
#include "core/errors.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

using test::Random;
using IdPair = std::pair<std::int64_t, std::int64_t>;
using PairSet = std::map<IdPair, std::vector<Vec3>>;  // separations r_a - r_b - shift, id_a < id_b

// Spheres with shuffled, non-contiguous ids at random positions, overlaps allowed. Positions
// are drawn in fractional coordinates [-0.5, 1.5), i.e. partly outside the cell, so that build()
// has to wrap them.
Particles random_spheres(Random& random, const Box& box, std::size_t n) {
  std::vector<std::int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), 1);
  for (auto& id : ids) id = 5 * id + 3;
  std::shuffle(ids.begin(), ids.end(), random.engine());
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    p.add(ids[i], random.uniform(0.95, 1.05), 1.0, box.cartesian(random.vector(-0.5, 1.5)));
  }
  return p;
}

void insert(PairSet& set, const Particles& p, std::size_t i, std::size_t j, const Vec3& sep) {
  if (p.id[i] < p.id[j]) {
    set[{p.id[i], p.id[j]}].push_back(sep);
  } else {
    set[{p.id[j], p.id[i]}].push_back(-sep);
  }
}

PairSet listed_pairs(const NeighborList& list, const Box& box, const Particles& p) {
  const PairList& pairs = list.pairs();
  EXPECT_EQ(pairs.rows(), p.size());
  EXPECT_EQ(pairs.image.size(), pairs.partner.size());
  const auto shifts = image_shifts(box);
  PairSet set;
  for (std::size_t i = 0; i < pairs.rows(); ++i) {
    for (std::uint32_t s = pairs.row_start[i]; s < pairs.row_start[i + 1]; ++s) {
      const std::uint32_t j = pairs.partner[s];
      EXPECT_GT(j, i) << "half list: partners follow their row";
      EXPECT_LT(pairs.image[s], image_codes);
      insert(set, p, i, j, p.position[i] - p.position[j] - shifts[pairs.image[s]]);
    }
  }
  return set;
}

// All pairs and images n in [-range, range]^3 with |r_i - r_j - H n| < R_i + R_j + margin.
PairSet brute_force_pairs(const Box& box, const Particles& p, double margin, int range) {
  std::vector<Vec3> shifts;
  for (int a = -range; a <= range; ++a)
    for (int b = -range; b <= range; ++b)
      for (int c = -range; c <= range; ++c) shifts.push_back(box.image_shift(IVec3(a, b, c)));
  PairSet set;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j] + margin;
      const Vec3 dr = p.position[i] - p.position[j];
      for (const Vec3& shift : shifts) {
        const Vec3 sep = dr - shift;
        if (sep.squaredNorm() < reach * reach) insert(set, p, i, j, sep);
      }
    }
  }
  return set;
}

void expect_same_pairs(const PairSet& listed, const PairSet& expected) {
  EXPECT_EQ(listed.size(), expected.size());
  std::size_t missing = 0, extra = 0;
  for (const auto& [ids, seps] : expected) {
    const auto found = listed.find(ids);
    if (found == listed.end()) {
      if (++missing <= 5) ADD_FAILURE() << "pair " << ids.first << "-" << ids.second << " missing";
      continue;
    }
    ASSERT_EQ(found->second.size(), seps.size()) << "pair " << ids.first << "-" << ids.second;
    for (std::size_t k = 0; k < seps.size(); ++k) {
      EXPECT_NEAR((found->second[k] - seps[k]).norm(), 0.0, 1e-12)
          << "pair " << ids.first << "-" << ids.second << " listed with the wrong image";
    }
  }
  for (const auto& [ids, seps] : listed) {
    if (!expected.count(ids) && ++extra <= 5) {
      ADD_FAILURE() << "pair " << ids.first << "-" << ids.second << " listed but out of reach";
    }
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(extra, 0u);
}

std::vector<Vec3> unwrapped(const Box& box, const Particles& p) {
  std::vector<Vec3> r(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r[i] = p.position[i] + box.image_shift(p.image[i]);
  return r;
}

// Bins per direction as build() chooses them: the binned search runs when all are >= 3.
int fewest_bins(const Box& box, const Particles& p, double skin) {
  return static_cast<int>(box.perpendicular_widths().minCoeff() / (p.max_diameter() + skin));
}

void check_build_against_brute_force(Random& random, double length_min, double length_max,
                                     std::size_t n_min, std::size_t n_max, bool binned) {
  const double skin = random.uniform(0.05, 0.5);
  // Draw cells until the search path is the one wanted whatever the largest diameter in
  // [0.95, 1.05] (and the cell is thick enough at all).
  Box box = Box::cube(1.0);
  for (;;) {
    box = random.tilted_box(length_min, length_max);
    const double thinnest = box.perpendicular_widths().minCoeff();
    const bool thick = thinnest >= 2.0 * (1.05 + skin);
    if (thick && (binned ? thinnest >= 3.0 * (1.05 + skin) : thinnest < 3.0 * (0.95 + skin))) {
      break;
    }
  }
  const auto n =
      static_cast<std::size_t>(random.integer(static_cast<int>(n_min), static_cast<int>(n_max)));
  Particles p = random_spheres(random, box, n);
  const std::vector<Vec3> before = unwrapped(box, p);

  NeighborList list(skin);
  list.build(box, p);
  ASSERT_EQ(fewest_bins(box, p, skin) >= 3, binned);

  // The positions are wrapped into the cell, the unwrapped ones are unchanged.
  const std::vector<Vec3> after = unwrapped(box, p);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 s = box.fractional(p.position[i]);
    ASSERT_TRUE((s.array() >= -1e-15).all() && (s.array() < 1.0).all()) << s.transpose();
    ASSERT_NEAR((after[i] - before[i]).norm(), 0.0, 1e-12);
  }
  const PairSet expected = brute_force_pairs(box, p, skin, 2);
  // Dense enough to list many pairs, some of them across the cell's faces.
  ASSERT_GT(expected.size(), n / 2);
  const auto& images = list.pairs().image;
  EXPECT_GT(std::count_if(images.begin(), images.end(),
                          [](std::uint8_t code) { return code != self_image_code; }),
            0);
  expect_same_pairs(listed_pairs(list, box, p), expected);
}

TEST(NeighborList, BinnedBuildMatchesBruteForceInTiltedCells) {
  Random random(21);
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    check_build_against_brute_force(random, 7.0, 12.0, 300, 800, /*binned=*/true);
  }
}

TEST(NeighborList, SmallCellFallsBackToAllPairsAndMatchesBruteForce) {
  Random random(22);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    check_build_against_brute_force(random, 2.8, 5.0, 30, 80, /*binned=*/false);
  }
}

TEST(NeighborList, RebuildListsTheSamePairsAndKeepsThePreviousList) {
  Random random(23);
  const Box box = random.tilted_box(8.0, 10.0);
  Particles p = random_spheres(random, box, 400);
  NeighborList list(0.3);
  EXPECT_EQ(list.builds(), 0u);
  list.build(box, p);
  const PairList first = list.pairs();
  const PairSet first_set = listed_pairs(list, box, p);
  list.build(box, p);  // positions already wrapped: nothing moves
  EXPECT_EQ(list.builds(), 2u);
  EXPECT_EQ(list.previous_pairs().partner, first.partner);
  EXPECT_EQ(list.previous_pairs().image, first.image);
  EXPECT_EQ(list.previous_pairs().row_start, first.row_start);
  expect_same_pairs(listed_pairs(list, box, p), first_set);
}

TEST(NeighborList, CellThinnerThanTwiceTheCutoffThrows) {
  Particles p;
  p.add(1, 1.0, 1.0, Vec3(0.5, 0.5, 0.5));
  p.add(2, 1.0, 1.0, Vec3(1.5, 1.5, 1.5));
  NeighborList list(0.3);
  // cutoff 1.3: a cell 2.5 thick in z (but 10 in x and y) is too thin.
  EXPECT_THROW(list.build(Box::from_lammps(Vec3::Zero(), Vec3(10, 10, 2.5), 0, 0, 0), p),
               SimulationError);
  // Tilt makes a cell thinner than its lengths: ly = lz = 3 > 2.6, but yz = 1.8 leans the
  // y faces to a width of 9 / sqrt(9 + 1.8^2) = 2.57.
  EXPECT_THROW(list.build(Box::from_lammps(Vec3::Zero(), Vec3(10, 3, 3), 0, 0, 1.8), p),
               SimulationError);
  EXPECT_NO_THROW(list.build(Box::cube(2.7), p));
  EXPECT_THROW(NeighborList(-0.1), InputError);
  EXPECT_THROW(NeighborList(0.3, -0.01), InputError);
  EXPECT_THROW(NeighborList(0.3, 0.0), InputError);
  EXPECT_EQ(NeighborList(0.3, 0.5).candidate_gap(), 0.3) << "a gap beyond the skin is the skin";
}

TEST(NeighborList, NeedsRebuildAfterHalfSkinDisplacementOrDeformation) {
  Random random(24);
  Box box = random.tilted_box(8.0, 10.0);
  Particles p = random_spheres(random, box, 300);
  const double skin = 0.4;
  NeighborList list(skin);
  EXPECT_TRUE(list.needs_rebuild(box, p)) << "never built";
  list.build(box, p);
  EXPECT_FALSE(list.needs_rebuild(box, p)) << "nothing moved";

  const Vec3 home = p.position[17];
  const Vec3 direction = Vec3(0.3, -0.5, 0.8).normalized();
  p.position[17] = home + 0.51 * skin * direction;
  EXPECT_TRUE(list.needs_rebuild(box, p)) << "moved by more than skin/2";
  p.position[17] = home + 0.45 * skin * direction;
  EXPECT_FALSE(list.needs_rebuild(box, p)) << "moved by less than skin/2";

  // The candidates go stale at half their own gap, the list does not.
  const double gap = list.candidate_gap();
  ASSERT_LT(gap, 0.4 * skin);
  p.position[17] = home + 0.51 * gap * direction;
  EXPECT_TRUE(list.staleness(box, p).candidates) << "moved by more than gap/2";
  EXPECT_FALSE(list.staleness(box, p).list);
  list.choose_candidates(box, p);
  EXPECT_FALSE(list.staleness(box, p).candidates) << "chosen again where it is";
  p.position[17] = home - 0.45 * gap * direction;
  EXPECT_TRUE(list.staleness(box, p).candidates) << "0.96 gap from the choice";
  list.choose_candidates(box, p);
  p.position[17] = home;
  EXPECT_FALSE(list.staleness(box, p).candidates) << "0.45 gap from the choice";
  p.position[17] = home;

  // Moving every sphere by the same lattice-preserving affine map is a deformation.
  const Vec3 o = box.origin();
  auto deformed = [&](const Mat3& f) {
    Particles q = p;
    for (Vec3& r : q.position) r = o + f * (r - o);
    return std::pair{Box(f * box.h(), o), q};
  };
  Mat3 shear = Mat3::Identity();
  shear(0, 1) = 0.3;
  {
    const auto [b, q] = deformed(shear);
    EXPECT_TRUE(list.needs_rebuild(b, q)) << "sheared by 0.3";
  }
  shear(0, 1) = 1e-4;
  {
    const auto [b, q] = deformed(shear);
    EXPECT_FALSE(list.needs_rebuild(b, q)) << "sheared by 1e-4";
  }
  const Mat3 compress = Vec3(1.0, 1.0, 0.7).asDiagonal();
  {
    const auto [b, q] = deformed(compress);
    EXPECT_TRUE(list.needs_rebuild(b, q)) << "compressed by 30%";
  }
}

// Small random upper-triangular deformations with the spheres carried along, and random
// non-affine steps, for many steps; the list is rebuilt, or the candidates chosen again, when
// the list says so, as the engine does. At every step each pair in contact (by brute force over
// images) must be listed, and be a candidate, with the image of the contact.
TEST(NeighborList, ListAndCandidatesHoldEveryContactWhileSpheresMoveAndCellDeforms) {
  Random random(25);
  const double skin = 0.3, gap = 0.05;
  const Box start = Box::from_lammps(Vec3(0.5, -1.0, 2.0), Vec3(6.0, 6.5, 6.2), 1.0, -0.8, 0.6);
  Box box = start;
  Particles p = random_spheres(random, box, 130);
  NeighborList list(skin, gap);
  list.build(box, p);

  // Lookups of the current list and candidates: (i, j) -> their separations' image codes.
  using PairImages = std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint8_t>>;
  PairImages listed, candidates;
  auto index_list = [&] {
    listed.clear();
    const PairList& l = list.pairs();
    for (std::uint32_t i = 0; i < l.rows(); ++i)
      for (std::uint32_t s = l.row_start[i]; s < l.row_start[i + 1]; ++s)
        listed[{i, l.partner[s]}].push_back(l.image[s]);
  };
  auto index_candidates = [&] {
    candidates.clear();
    const CandidatePairs& c = list.candidates();
    for (std::size_t k = 0; k < c.size(); ++k) {
      // A candidate is the listed pair of its slot.
      ASSERT_EQ(c.owner[k], list.pairs().owner[c.slot[k]]);
      ASSERT_EQ(c.partner[k], list.pairs().partner[c.slot[k]]);
      ASSERT_EQ(c.image[k], list.pairs().image[c.slot[k]]);
      ASSERT_TRUE(k == 0 || c.slot[k] > c.slot[k - 1]) << "candidates in slot order";
      candidates[{c.owner[k], c.partner[k]}].push_back(static_cast<std::uint8_t>(c.image[k]));
    }
  };
  index_list();
  index_candidates();
  // Contacts at the last build, to count contacts that formed since (which the skin must cover).
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> touching_at_build;
  auto contacts_now = [&] {
    std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, Vec3>> contacts;
    std::vector<Vec3> shifts;
    for (int code = 0; code < image_codes; ++code)
      shifts.push_back(box.image_shift(image_of_code(code)));
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j) {
        const double contact = p.radius[i] + p.radius[j];
        const Vec3 dr = p.position[i] - p.position[j];
        for (const Vec3& shift : shifts) {
          const Vec3 sep = dr - shift;
          if (sep.squaredNorm() < contact * contact) contacts.push_back({{i, j}, sep});
        }
      }
    return contacts;
  };
  auto remember_contacts = [&] {
    touching_at_build.clear();
    for (const auto& c : contacts_now()) touching_at_build[c.first] = true;
  };
  remember_contacts();

  Vec3 strain_rate(5e-3, -4e-3, 3e-3);  // xx, yy, zz per step
  Vec3 shear_rate(6e-3, -5e-3, 4e-3);   // xy, xz, yz per step
  std::vector<Vec3> drift(p.size(), Vec3::Zero());
  std::size_t builds_by_deformation = 0, new_contacts = 0, checked = 0;
  std::size_t choices_between_builds = 0;
  constexpr int phase_steps = 250;
  for (int step = 0; step < 3 * phase_steps; ++step) {
    const int phase = step / phase_steps;  // 0: deformation only, 1: motion only, 2: both
    if (phase != 1) {
      // Reverse a rate before a length leaves +-15% of its start or a tilt passes 0.55.
      for (int k = 0; k < 3; ++k) {
        const double ratio = box.h()(k, k) / start.h()(k, k);
        if ((ratio > 1.15 && strain_rate[k] > 0) || (ratio < 0.85 && strain_rate[k] < 0)) {
          strain_rate[k] = -strain_rate[k];
        }
      }
      const double tilts[3] = {box.xy() / box.lx(), box.xz() / box.lx(), box.yz() / box.ly()};
      for (int k = 0; k < 3; ++k) {
        if ((tilts[k] > 0.55 && shear_rate[k] > 0) || (tilts[k] < -0.55 && shear_rate[k] < 0)) {
          shear_rate[k] = -shear_rate[k];
        }
      }
      Mat3 f = Mat3::Identity();
      f.diagonal() += strain_rate;
      f(0, 1) = shear_rate[0];
      f(0, 2) = shear_rate[1];
      f(1, 2) = shear_rate[2];
      const Vec3 o = box.origin();
      for (Vec3& r : p.position) r = o + f * (r - o);
      box = Box(f * box.h(), o);
    }
    if (phase != 0) {
      // Ballistic runs of random speed and direction, so that neighbours approach head-on.
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (random.uniform(0.0, 1.0) < 0.05) {
          drift[i] = random.uniform(0.0, 0.012) * random.vector(-1.0, 1.0).normalized();
        }
        p.position[i] += drift[i];
      }
    }
    const double tilt_limit = 0.6 + 1e-9;
    ASSERT_LE(std::abs(box.xy()), tilt_limit * box.lx());
    ASSERT_LE(std::abs(box.xz()), tilt_limit * box.lx());
    ASSERT_LE(std::abs(box.yz()), tilt_limit * box.ly());

    const NeighborList::Staleness stale = list.staleness(box, p);
    if (stale.list) {
      list.build(box, p);
      index_list();
      index_candidates();
      remember_contacts();
      builds_by_deformation += (phase == 0);
    } else if (stale.candidates) {
      list.choose_candidates(box, p);
      index_candidates();
      ++choices_between_builds;
    }
    // Between builds the spheres stay near the cell, so the images in [-1, 1]^3 of the brute
    // force include every contact.
    for (const Vec3& r : p.position) {
      const Vec3 s = box.fractional(r);
      ASSERT_TRUE((s.array() > -0.25).all() && (s.array() < 1.25).all());
    }
    const auto shifts = image_shifts(box);
    auto has_image = [&](const PairImages& pairs, const std::pair<std::uint32_t, std::uint32_t>& ij,
                         const Vec3& sep) {
      const auto found = pairs.find(ij);
      if (found == pairs.end()) return false;
      for (std::uint8_t code : found->second) {
        const Vec3 listed_sep = p.position[ij.first] - p.position[ij.second] - shifts[code];
        if ((listed_sep - sep).norm() < 1e-12) return true;
      }
      return false;
    };
    for (const auto& [ij, sep] : contacts_now()) {
      ++checked;
      new_contacts += !touching_at_build.count(ij);
      ASSERT_TRUE(has_image(listed, ij, sep)) << "step " << step << ": contact " << ij.first << "-"
                                              << ij.second << " not listed with its image";
      ASSERT_TRUE(has_image(candidates, ij, sep))
          << "step " << step << ": contact " << ij.first << "-" << ij.second
          << " not a candidate with its image";
    }
  }
  // The check saw many contacts, many of them formed after the build that listed them, and the
  // deformation alone triggered rebuilds.
  EXPECT_GT(checked, 50000u);
  EXPECT_GT(new_contacts, 2000u);
  EXPECT_GE(builds_by_deformation, 4u);
  EXPECT_GT(list.builds(), 20u);
  // The candidates were chosen again between builds, by their own (smaller) gap.
  EXPECT_GT(choices_between_builds, list.builds());
  EXPECT_LT(list.candidates().size(), list.pairs().pairs());
}

// The vectorised choice of the candidates chooses the scalar one's pairs with the same fields, bit
// for bit, also from a range that starts and ends within a group of eight and with gaps that
// take from none to all of the listed pairs.
TEST(NeighborList, TheVectorisedChoiceOfCandidatesEqualsTheScalarOne) {
#ifndef FLOWARREST_AVX512_LANES
  GTEST_SKIP() << "built without AVX-512";
#else
  Random random(27);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  Particles p = random_spheres(random, box, 1300);
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] = random.uniform(0.5, 2.0);
  NeighborList list(0.3);
  list.build(box, p);
  const PairList& pairs = list.pairs();
  ASSERT_GT(pairs.pairs(), 5000u);
  for (const double gap : {1e-12, 0.005, 0.05, 0.3}) {
    for (const auto& [begin, end] : {std::pair<std::size_t, std::size_t>{0, pairs.pairs()},
                                     std::pair<std::size_t, std::size_t>{3, pairs.pairs() - 5}}) {
      SCOPED_TRACE(testing::Message() << "gap " << gap << " pairs " << begin << "-" << end);
      const detail::NearPairTest test(box, p, pairs, gap);
      CandidatePairs scalar, vectorised;
      scalar.resize(end - begin + 2), vectorised.resize(end - begin + 2);
      const std::size_t kept = detail::choose_near_scalar(test, begin, end, 2, scalar);
      ASSERT_EQ(detail::choose_near_avx512(test, begin, end, 2, vectorised), kept);
      ASSERT_GT(kept, 2u);
      scalar.resize(kept), vectorised.resize(kept);
      EXPECT_EQ(vectorised.owner, scalar.owner);
      EXPECT_EQ(vectorised.partner, scalar.partner);
      EXPECT_EQ(vectorised.slot, scalar.slot);
      EXPECT_EQ(vectorised.image, scalar.image);
      EXPECT_EQ(vectorised.reduced_mass, scalar.reduced_mass);
      if (gap == 0.3) {
        EXPECT_EQ(kept - 2, end - begin) << "the skin: every listed pair";
      }
    }
  }
#endif
}

// Chosen on several threads (each among the rows of its chunks of spheres, then packed together),
// the candidates are those of one thread, field for field.
TEST(NeighborList, CandidatesChosenOnSeveralThreadsAreThoseOfOne) {
  Random random(28);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(14.0, 15.0, 16.0), 3.5, -2.0, 4.0);
  Particles p = random_spheres(random, box, 4200);  // five chunks of spheres
  for (std::size_t i = 0; i < p.size(); ++i) p.mass[i] = random.uniform(0.5, 2.0);
  NeighborList list(0.3);
  list.build(box, p);
  for (const double gap : {0.005, 0.1}) {
    CandidatePairs one;
    choose_candidates(box, p, list.pairs(), gap, one, 1);
    ASSERT_GT(one.size(), 1000u);
    for (const int threads : {2, 3, 8}) {
      SCOPED_TRACE(testing::Message() << "gap " << gap << ", " << threads << " threads");
      CandidatePairs several;
      choose_candidates(box, p, list.pairs(), gap, several, threads);
      EXPECT_EQ(several.owner, one.owner);
      EXPECT_EQ(several.partner, one.partner);
      EXPECT_EQ(several.slot, one.slot);
      EXPECT_EQ(several.image, one.image);
      EXPECT_EQ(several.reduced_mass, one.reduced_mass);
    }
  }
}

}  // namespace
}  // namespace flowarrest
