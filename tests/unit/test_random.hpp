// Random tilted cells and points shared by the unit tests; seeded, so every run draws the same.
#pragma once

#include <random>

#include "box/box.hpp"
#include "core/types.hpp"

namespace flowarrest::test {

class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  Vec3 vector(double lo, double hi) {
    return Vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi));
  }
  std::mt19937_64& engine() { return rng_; }

  // Lengths uniform in [length_min, length_max]; each tilt uniform within +-max_tilt of the
  // length it is measured against (xy and xz against lx, yz against ly), as LAMMPS bounds them.
  Box tilted_box(double length_min, double length_max, double max_tilt = 0.6) {
    const Vec3 lengths(uniform(length_min, length_max), uniform(length_min, length_max),
                       uniform(length_min, length_max));
    const double xy = uniform(-max_tilt, max_tilt) * lengths.x();
    const double xz = uniform(-max_tilt, max_tilt) * lengths.x();
    const double yz = uniform(-max_tilt, max_tilt) * lengths.y();
    return Box::from_lammps(vector(-3.0, 3.0), lengths, xy, xz, yz);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace flowarrest::test
