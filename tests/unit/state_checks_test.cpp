// Checks of starting states (particles/state_checks.hpp): non-finite numbers, spheres far outside
// the cell and coincident or deeply overlapping spheres are refused naming the atoms; the binned
// overlap search finds exactly the pairs that a search over all pairs finds, in tilted and thin
// cells and across the periodic boundaries.
#include "particles/state_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "particles/initial_state.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

using test::Random;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// The InputError of checking the state, or a failure if there is none.
InputError error_of(const Box& box, const Particles& p, double fraction = 0.1) {
  try {
    check_starting_state(box, p, "state.data", fraction);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Spheres of diameter 1 on a simple cubic lattice of spacing 1.5 in a cube of 6 x 6 x 6 sites.
Particles lattice(Box& box) {
  box = Box::cube(9.0);
  Particles p;
  for (int i = 0; i < 216; ++i) {
    p.add(i + 1, 1.0, 1.0, Vec3(1.5 * (i % 6) + 0.2, 1.5 * ((i / 6) % 6) + 0.2, 1.5 * (i / 36)));
  }
  return p;
}

TEST(StateChecks, AcceptsGoodStates) {
  GasSpec gas;
  gas.n = 2000;
  const InitialState s = random_gas(gas);
  EXPECT_NO_THROW(check_starting_state(s.box, s.particles, "random gas"));
  Box box = Box::cube(1.0);
  Particles p = lattice(box);
  // Overlaps of a compressed packing (5% of a diameter) are fine, as are positions a little
  // outside the cell (LAMMPS writes them so before it wraps).
  p.position[1] = p.position[0] + Vec3(0.95, 0, 0);
  p.position[7] += Vec3(-9.0 * 0.99, 0, 0);
  p.position[8] += Vec3(0, 0, 9.0);  // fractional z = 1: an image of its site
  EXPECT_NO_THROW(check_starting_state(box, p, "state.data"));
  Particles one;
  one.add(1, 1.0, 1.0, Vec3(0.5, 0.5, 0.5));
  EXPECT_NO_THROW(check_starting_state(Box::cube(1.5), one, "one"));
}

TEST(StateChecks, NonFiniteNumbersNameTheAtoms) {
  Box box = Box::cube(1.0);
  Particles p = lattice(box);
  Particles q = p;
  q.position[16].y() = nan;
  InputError e = error_of(box, q);
  EXPECT_EQ(e.field(), "state.data: atom id");
  EXPECT_EQ(e.value(), "17");
  EXPECT_TRUE(contains(e.what(), "position")) << e.what();
  EXPECT_TRUE(contains(e.what(), "not finite")) << e.what();
  q = p;
  q.velocity[2].x() = inf;
  e = error_of(box, q);
  EXPECT_EQ(e.value(), "3");
  EXPECT_TRUE(contains(e.what(), "velocity")) << e.what();
  q = p;
  q.omega[4].z() = -inf;
  EXPECT_TRUE(contains(error_of(box, q).what(), "angular velocity"));
  q = p;
  q.diameter[5] = nan;
  e = error_of(box, q);
  EXPECT_EQ(e.value(), "6");
  EXPECT_TRUE(contains(e.what(), "diameter")) << e.what();
  q = p;
  q.diameter[5] = 0.0;
  EXPECT_EQ(error_of(box, q).value(), "6");
  // Many at once: the first five are named, the rest counted.
  q = p;
  for (int i = 10; i < 18; ++i) q.position[i].x() = nan;
  EXPECT_EQ(error_of(box, q).value(), "11, 12, 13, 14, 15 and 3 more");
}

TEST(StateChecks, SpheresFarOutsideTheCellAreRefused) {
  Random random(5);
  const Box box = random.tilted_box(8.0, 12.0);
  Particles p;
  p.add(1, 1.0, 1.0, box.cartesian(Vec3(0.5, 0.5, 0.5)));
  p.add(2, 1.0, 1.0, box.cartesian(Vec3(-0.99, 0.2, 0.5)));
  p.add(3, 1.0, 1.0, box.cartesian(Vec3(0.2, 1.99, 0.8)));
  EXPECT_NO_THROW(check_starting_state(box, p, "state.data"));
  p.position[1] = box.cartesian(Vec3(0.5, 0.5, 2.5));
  InputError e = error_of(box, p);
  EXPECT_EQ(e.field(), "state.data: atom id");
  EXPECT_EQ(e.value(), "2");
  EXPECT_TRUE(contains(e.what(), "outside the cell")) << e.what();
  p.position[1] = box.cartesian(Vec3(-1.01, 0.5, 0.5));
  EXPECT_EQ(error_of(box, p).value(), "2");
}

TEST(StateChecks, CoincidentAndDeeplyOverlappingSpheresAreRefused) {
  Box box = Box::cube(1.0);
  Particles p = lattice(box);
  Particles q = p;
  q.position[8] = q.position[6];  // ids 7 and 9 in one place
  InputError e = error_of(box, q);
  EXPECT_EQ(e.field(), "state.data: atom ids");
  EXPECT_EQ(e.value(), "7 and 9");
  EXPECT_TRUE(contains(e.what(), "overlap")) << e.what();
  // 0.15 d deep: refused at the default 10%, accepted with 20%.
  q = p;
  q.position[1] = q.position[0] + 0.85 * Vec3(1, 1, 0).normalized();  // clear of the others
  EXPECT_EQ(error_of(box, q).value(), "1 and 2");
  EXPECT_NO_THROW(check_starting_state(box, q, "state.data", 0.2));
  // The smaller diameter sets the limit: d = 0.5 and 1, 0.08 deep, 16% of the smaller.
  q = p;
  q.diameter[1] = 0.5;
  q.radius[1] = 0.25;
  q.position[1] = q.position[0] + Vec3(0, 0, 0.75 - 0.08);
  EXPECT_EQ(error_of(box, q).value(), "1 and 2");
  // Across the periodic boundary, through a tilted cell's faces.
  const Box tilted = Box::from_lammps(Vec3(-1, 2, 0.5), Vec3(9, 9, 9), 3.0, -2.5, 4.0);
  Particles r;
  r.add(5, 1.0, 1.0, tilted.cartesian(Vec3(0.02, 0.5, 0.99)));
  r.add(8, 1.0, 1.0, tilted.cartesian(Vec3(0.99, 0.5, 0.02)));
  r.add(9, 1.0, 1.0, tilted.cartesian(Vec3(0.5, 0.5, 0.5)));
  // Place 8 0.3 d from 5's image across the x and z faces.
  r.position[1] = r.position[0] + tilted.image_shift(IVec3(1, 0, -1)) + Vec3(0.3, 0, 0);
  EXPECT_EQ(error_of(tilted, r).value(), "5 and 8");
}

// All pairs at their nearest images: the reference for the binned search.
std::set<std::pair<std::int64_t, std::int64_t>> deep_pairs(const Box& box, const Particles& p,
                                                           double fraction) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = box.minimum_image(p.position[i] - p.position[j]).norm();
      const double overlap = p.radius[i] + p.radius[j] - d;
      if (overlap > fraction * std::min(p.diameter[i], p.diameter[j])) {
        out.insert(std::minmax(p.id[i], p.id[j]));
      }
    }
  }
  return out;
}

// "a and b, c and d and 3 more" as the named pairs and the count of the rest.
std::pair<std::set<std::pair<std::int64_t, std::int64_t>>, std::size_t> parse_pairs(
    const std::string& value) {
  std::set<std::pair<std::int64_t, std::int64_t>> named;
  std::size_t more = 0;
  std::size_t from = 0;
  while (from < value.size()) {
    std::size_t end = value.find(", ", from);
    if (end == std::string::npos) end = value.size();
    std::string entry = value.substr(from, end - from);
    const auto more_at = entry.find(" more");
    if (more_at != std::string::npos) {
      const auto and_at = entry.rfind(" and ", more_at - 1);
      more = std::stoul(entry.substr(and_at + 5, more_at - and_at - 5));
      entry = entry.substr(0, and_at);
    }
    const auto and_at = entry.find(" and ");
    named.insert(
        std::minmax(std::stoll(entry.substr(0, and_at)), std::stoll(entry.substr(and_at + 5))));
    from = end + 2;
  }
  return {named, more};
}

TEST(StateChecks, BinnedSearchFindsWhatAllPairsFind) {
  Random random(11);
  int refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    // Cells from thinner than two diameters (no bins along that axis) to ten.
    const Box box = random.tilted_box(trial % 3 == 0 ? 1.6 : 3.0, 10.0);
    Particles p;
    const int n = random.integer(2, 120);
    for (int i = 0; i < n; ++i) {
      p.add(1000 + 3 * i, random.uniform(0.7, 1.3), 1.0, box.cartesian(random.vector(-0.9, 1.9)));
    }
    // A few pairs put close on purpose, some through the faces.
    for (int k = 0; k < 3 && n > 1; ++k) {
      const int i = random.integer(0, n - 1), j = random.integer(0, n - 1);
      if (i == j) continue;
      const Vec3 r = p.position[i] + random.vector(-0.6, 0.6) +
                     box.image_shift(IVec3(random.integer(-1, 1), 0, random.integer(-1, 1)));
      const Vec3 s = box.fractional(r);
      if ((s.array() >= -1.0).all() && (s.array() < 2.0).all()) p.position[j] = r;
    }
    const double fraction = random.uniform(0.0, 0.3);
    const auto expected = deep_pairs(box, p, fraction);
    try {
      check_starting_state(box, p, "random", fraction);
      EXPECT_TRUE(expected.empty()) << expected.size() << " pairs missed";
    } catch (const InputError& e) {
      ++refused;
      ASSERT_EQ(e.field(), "random: atom ids") << e.what();
      const auto [named, more] = parse_pairs(e.value());
      EXPECT_EQ(named.size() + more, expected.size()) << e.value();
      for (const auto& pair : named) {
        EXPECT_TRUE(expected.count(pair)) << pair.first << " and " << pair.second;
      }
    }
  }
  EXPECT_GT(refused, 100);
  EXPECT_LT(refused, 300);
}

}  // namespace
}  // namespace flowarrest
