// The memory order of the spheres: sorted by their bin of a grid over the cell, bins in row order.
// (A Hilbert order of the bins was measured slower, docs/performance.md.)
#include "particles/spatial_sort.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>

namespace flowarrest {
namespace {

TEST(SpatialOrder, GoesThroughTheBinsInRowOrderAndKeepsTheOrderWithinABin) {
  // Two spheres in each bin of an 8 x 8 x 8 grid, in a random order: after the sort the two of a
  // bin are next to each other, in their old order, and the bins follow each other with z the
  // fastest coordinate and x the slowest.
  const double bin = 1.0;
  const Box box = Box::cube(8 * bin);
  std::vector<Vec3> centres;
  for (int z = 0; z < 8; ++z) {
    for (int y = 0; y < 8; ++y) {
      for (int x = 0; x < 8; ++x) {
        centres.push_back(Vec3(x + 0.3, y + 0.5, z + 0.5));
        centres.push_back(Vec3(x + 0.7, y + 0.5, z + 0.5));
      }
    }
  }
  std::vector<std::size_t> shuffled(centres.size());
  std::iota(shuffled.begin(), shuffled.end(), 0);
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  Particles p;
  for (std::size_t k : shuffled) p.add(static_cast<std::int64_t>(k), 0.5, 1.0, centres[k]);

  const auto order = spatial_order(box, p, bin);
  ASSERT_EQ(order.size(), p.size());
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k) << "a permutation";

  auto bin_of = [&](std::uint32_t i) {
    const Vec3& r = p.position[i];
    return std::array<int, 3>{static_cast<int>(r[0]), static_cast<int>(r[1]),
                              static_cast<int>(r[2])};
  };
  for (std::size_t k = 0; k + 1 < order.size(); k += 2) {
    EXPECT_EQ(bin_of(order[k]), bin_of(order[k + 1])) << "the two spheres of a bin together";
    EXPECT_LT(order[k], order[k + 1]) << "stable within a bin";
    const auto b = bin_of(order[k]);
    EXPECT_EQ((b[0] * 8 + b[1]) * 8 + b[2], static_cast<int>(k / 2)) << "at position " << k;
  }
}

TEST(SpatialOrder, IsAPermutationForAnyGridShape) {
  // A sheared, flattened cell with bin counts that are not powers of two: still a permutation.
  const Box box = Box::from_lammps(Vec3(-1, 2, 0), Vec3(13.3, 7.1, 3.2), 4.0, -1.5, 0.7);
  std::mt19937 engine(3);
  std::uniform_real_distribution<double> unit(-0.5, 1.5);
  Particles p;
  for (int i = 0; i < 500; ++i) {
    p.add(i, 1.0, 1.0, box.cartesian(Vec3(unit(engine), unit(engine), unit(engine))));
  }
  auto order = spatial_order(box, p, 0.65);
  std::sort(order.begin(), order.end());
  for (std::uint32_t k = 0; k < order.size(); ++k) ASSERT_EQ(order[k], k);
}

}  // namespace
}  // namespace flowarrest
