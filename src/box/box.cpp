#include "box/box.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

Box::Box(const Mat3& h, const Vec3& origin) : h_(h), origin_(origin) {
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0) {
    throw InputError("box.h", "lower triangle non-zero",
                     "the cell matrix must be upper triangular");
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

Box Box::cube(double length) {
  return Box(Mat3::Identity() * length);
}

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
  // The shortest image v = nearest - H m has |(H^-1 v)_k| <= |v| / w_k <= |nearest| / w_k (w_k the
  // perpendicular widths, 1 / |row k of H^-1|), and |(H^-1 nearest)_k| <= 1/2, so
  // |m_k| <= 1/2 + |nearest| / w_k. Usually that is 1 or less; in a strongly tilted cell with
  // unequal lengths it is more, and the 27 neighbours of the rounded image would miss it.
  const double length = nearest.norm();
  int reach[3];
  for (int k = 0; k < 3; ++k) {
    reach[k] = std::max(1, static_cast<int>(0.5 + length * h_inv_.row(k).norm() + 1e-9));
  }
  Vec3 best = nearest;
  double best_sq = nearest.squaredNorm();
  for (int i = -reach[0]; i <= reach[0]; ++i) {
    for (int j = -reach[1]; j <= reach[1]; ++j) {
      for (int k = -reach[2]; k <= reach[2]; ++k) {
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

std::optional<CellFlip> Box::flipped(double tilt_limit) const {
  if (!(tilt_limit >= 0.5)) {
    throw InputError("flip tilt limit", std::to_string(tilt_limit),
                     "must be at least 1/2 of the length (a flip must reduce the tilt)");
  }
  double xy = h_(0, 1), xz = h_(0, 2), yz = h_(1, 2);
  const double lx = h_(0, 0), ly = h_(1, 1);
  // Counts of lattice vectors subtracted: c -= k_yz b, c -= k_xz a, b -= k_xy a.
  int k_yz = 0, k_xz = 0, k_xy = 0;
  if (std::isfinite(tilt_limit)) {
    const double y_max = tilt_limit * ly, x_max = tilt_limit * lx;
    // The same arithmetic as LAMMPS' FixNH::pre_exchange, one length at a time.
    while (yz >= y_max) {
      yz -= ly;
      xz -= xy;
      ++k_yz;
    }
    while (yz < -y_max) {
      yz += ly;
      xz += xy;
      --k_yz;
    }
    while (xz >= x_max) {
      xz -= lx;
      ++k_xz;
    }
    while (xz < -x_max) {
      xz += lx;
      --k_xz;
    }
    while (xy >= x_max) {
      xy -= lx;
      ++k_xy;
    }
    while (xy < -x_max) {
      xy += lx;
      --k_xy;
    }
  }
  if (k_yz == 0 && k_xz == 0 && k_xy == 0) return std::nullopt;
  IMat3 basis = IMat3::Identity();
  basis(1, 2) = -k_yz;
  basis(0, 2) = -k_xz;
  basis(0, 1) = -k_xy;
  // Inverse of the unit upper-triangular basis.
  IMat3 image_map = IMat3::Identity();
  image_map(0, 1) = k_xy;
  image_map(1, 2) = k_yz;
  image_map(0, 2) = k_xz + k_xy * k_yz;
  Mat3 h = h_;
  h(0, 1) = xy;
  h(0, 2) = xz;
  h(1, 2) = yz;
  return CellFlip{Box(h, origin_), basis, image_map};
}

}  // namespace flowarrest
