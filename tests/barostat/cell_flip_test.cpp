// Cell reduction (Box::flipped): the flipped cell describes the same lattice, its tilts are
// within the limit, and image counters are remapped so that unwrapped positions do not move.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "box/box.hpp"
#include "core/errors.hpp"

namespace flowarrest {
namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

TEST(CellFlip, NoFlipWithinTheLimit) {
  const Box box = Box::from_lammps(Vec3(1, 2, 3), Vec3(10, 8, 9), 5.9, -5.99, 4.7);
  EXPECT_FALSE(box.flipped(0.6).has_value());
  EXPECT_FALSE(Box::cube(3.0).flipped(0.6).has_value());
  EXPECT_FALSE(box.flipped(std::numeric_limits<double>::infinity()).has_value());
}

TEST(CellFlip, RejectsLimitsBelowHalf) {
  EXPECT_THROW(Box::cube(1.0).flipped(0.49), InputError);
  EXPECT_THROW(Box::cube(1.0).flipped(std::nan("")), InputError);
}

// LAMMPS' order: yz first (taking xz along by -xy), then xz, then xy.
TEST(CellFlip, FollowsLammpsOrder) {
  const double lx = 10, ly = 8, lz = 9;
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(lx, ly, lz), 6.5, 2.0, 0.7 * ly);
  const auto flip = box.flipped(0.6);
  ASSERT_TRUE(flip.has_value());
  // yz 0.7 ly -> -0.3 ly with xz 2.0 -> 2.0 - 6.5 = -4.5 (within 0.6 lx); xy 6.5 -> -3.5.
  EXPECT_DOUBLE_EQ(flip->box.yz(), 0.7 * ly - ly);
  EXPECT_DOUBLE_EQ(flip->box.xz(), 2.0 - 6.5);
  EXPECT_DOUBLE_EQ(flip->box.xy(), 6.5 - lx);
  EXPECT_EQ(flip->box.h().diagonal(), box.h().diagonal());
  EXPECT_EQ(flip->box.origin(), box.origin());
  // Exactly at +limit flips, exactly at -limit does not (LAMMPS: t >= max or t < -max).
  EXPECT_TRUE(Box::from_lammps(Vec3::Zero(), Vec3(10, 10, 10), 6.0, 0, 0).flipped(0.6).has_value());
  EXPECT_FALSE(
      Box::from_lammps(Vec3::Zero(), Vec3(10, 10, 10), -6.0, 0, 0).flipped(0.6).has_value());
}

TEST(CellFlip, SameLatticeReducedTiltsAndUnchangedUnwrappedPositions) {
  std::mt19937_64 rng(5);
  int flipped = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 lengths(uniform(rng, 2, 20), uniform(rng, 2, 20), uniform(rng, 2, 20));
    const double xy = uniform(rng, -2.5, 2.5) * lengths.x();
    const double xz = uniform(rng, -2.5, 2.5) * lengths.x();
    const double yz = uniform(rng, -2.5, 2.5) * lengths.y();
    const Box box = Box::from_lammps(Vec3(uniform(rng, -5, 5), 0, 1), lengths, xy, xz, yz);
    const double limit = uniform(rng, 0.5, 0.8);
    const auto flip = box.flipped(limit);
    if (!flip) {
      EXPECT_LT(std::abs(box.yz()), limit * box.ly() + 1e-12);
      continue;
    }
    ++flipped;
    const Box& b = flip->box;
    const double scale = box.h().cwiseAbs().maxCoeff();
    EXPECT_EQ(flip->basis.determinant(), 1);
    EXPECT_EQ(flip->image_map * flip->basis, IMat3::Identity());
    EXPECT_LT((box.h() * flip->basis.cast<double>() - b.h()).cwiseAbs().maxCoeff(), 1e-13 * scale);
    EXPECT_LT(b.yz(), limit * b.ly());
    EXPECT_GE(b.yz(), -limit * b.ly());
    EXPECT_LT(b.xz(), limit * b.lx());
    EXPECT_GE(b.xz(), -limit * b.lx());
    EXPECT_LT(b.xy(), limit * b.lx());
    EXPECT_GE(b.xy(), -limit * b.lx());
    EXPECT_NEAR(b.volume(), box.volume(), 1e-12 * box.volume());
    for (int k = 0; k < 20; ++k) {
      const Vec3 r =
          box.cartesian(Vec3(uniform(rng, 0, 1), uniform(rng, 0, 1), uniform(rng, 0, 1)));
      const IVec3 n(static_cast<int>(uniform(rng, -5, 5)), static_cast<int>(uniform(rng, -5, 5)),
                    static_cast<int>(uniform(rng, -5, 5)));
      const Vec3 unwrapped = r + box.image_shift(n);
      const IVec3 n_new = flip->image_map * n;
      EXPECT_LT((r + b.image_shift(n_new) - unwrapped).norm(), 1e-12 * (scale + unwrapped.norm()));
      // Wrapping into the new cell keeps the unwrapped position too.
      Vec3 w = r;
      IVec3 image = n_new;
      b.wrap(w, image);
      EXPECT_LT((w + b.image_shift(image) - unwrapped).norm(), 1e-12 * (scale + unwrapped.norm()));
    }
  }
  EXPECT_GT(flipped, 300);
}

}  // namespace
}  // namespace flowarrest
