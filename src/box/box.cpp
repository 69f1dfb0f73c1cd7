#include "box/box.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

Box::Box(const Mat3& h, const Vec3& origin) : h_(h), origin_(origin) {
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0) {
    throw InputError("box.h", "lower triangle non-zero", "the cell matrix must be upper triangular");
  }
  for (int k = 0; k < 3; ++k) {
    if (!(h(k, k) > 0.0) || !std::isfinite(h(k, k))) {
      throw InputError("box.h(" + std::to_string(k) + "," + std::to_string(k) + ")",
                       std::to_string(h(k, k)), "cell lengths must be positive and finite");
    }
  }
  volume_ = h(0, 0) * h(1, 1) * h(2, 2);
  h_inv_ = h.inverse();
}

Box Box::cube(double length) { return Box(Mat3::Identity() * length); }

Box Box::from_lammps(const Vec3& lo, const Vec3& lengths, double xy, double xz, double yz) {
  Mat3 h;
  h << lengths.x(), xy, xz, 0.0, lengths.y(), yz, 0.0, 0.0, lengths.z();
  return Box(h, lo);
}

void Box::wrap(Vec3& r, IVec3& image) const {
  Vec3 s = fractional(r);
  bool moved = false;
  for (int k = 0; k < 3; ++k) {
    const double shift = std::floor(s[k]);
    if (shift != 0.0) {
      s[k] -= shift;
      image[k] += static_cast<int>(shift);
      moved = true;
    }
    // Round-off can leave s == 1 after the subtraction; the cell is half-open.
    if (s[k] >= 1.0) {
      s[k] -= 1.0;
      image[k] += 1;
      moved = true;
    }
  }
  if (moved) r = cartesian(s);
}

Vec3 Box::minimum_image(const Vec3& dr) const {
  const Vec3 s = h_inv_ * dr;
  const Vec3 nearest = dr - h_ * s.array().round().matrix();
  Vec3 best = nearest;
  double best_sq = nearest.squaredNorm();
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      for (int k = -1; k <= 1; ++k) {
        const Vec3 candidate = nearest - image_shift(IVec3(i, j, k));
        const double sq = candidate.squaredNorm();
        if (sq < best_sq) {
          best_sq = sq;
          best = candidate;
        }
      }
    }
  }
  return best;
}

Vec3 Box::perpendicular_widths() const {
  const Vec3 a = h_.col(0), b = h_.col(1), c = h_.col(2);
  return Vec3(volume_ / b.cross(c).norm(), volume_ / c.cross(a).norm(),
              volume_ / a.cross(b).norm());
}

}  // namespace flowarrest
