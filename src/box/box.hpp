// The triclinic periodic cell as a value: H (columns are the lattice vectors a, b, c), its
// inverse, the origin, and the maps between Cartesian and fractional coordinates.
//
// H is upper triangular as in LAMMPS: a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz).
#pragma once

#include <array>
#include <optional>

#include "core/types.hpp"

namespace flowarrest {

using IMat3 = Eigen::Matrix3i;

struct CellFlip;

class Box {
 public:
  // Throws InputError unless H is upper triangular with a positive diagonal.
  Box(const Mat3& h, const Vec3& origin = Vec3::Zero());
  static Box cube(double length);
  // LAMMPS' parametrisation: lo corner, lengths, and tilt factors xy, xz, yz.
  static Box from_lammps(const Vec3& lo, const Vec3& lengths, double xy, double xz, double yz);

  const Mat3& h() const { return h_; }
  const Mat3& h_inv() const { return h_inv_; }
  const Vec3& origin() const { return origin_; }
  double volume() const { return volume_; }
  double lx() const { return h_(0, 0); }
  double ly() const { return h_(1, 1); }
  double lz() const { return h_(2, 2); }
  double xy() const { return h_(0, 1); }
  double xz() const { return h_(0, 2); }
  double yz() const { return h_(1, 2); }

  Vec3 fractional(const Vec3& r) const { return h_inv_ * (r - origin_); }
  Vec3 cartesian(const Vec3& s) const { return origin_ + h_ * s; }
  // Cartesian translation of the periodic image shifted by n cells.
  Vec3 image_shift(const IVec3& n) const { return h_ * n.cast<double>(); }

  // Moves r into the cell (fractional coordinates in [0, 1)) and adds the cells crossed to image.
  void wrap(Vec3& r, IVec3& image) const;

  // The shortest of the periodic images of the separation dr. Rounding the fractional
  // coordinates gives a nearby image only; for a tilted cell the shortest one can be a
  // neighbour of it (or, with unequal lengths, further away), so all candidates around the
  // rounded image that could be shorter are compared: 27 in a cell of moderate shape.
  Vec3 minimum_image(const Vec3& dr) const;

  // Distances between opposite faces: the largest sphere that fits has this diameter.
  Vec3 perpendicular_widths() const;

  // Cell reduction (LAMMPS fix nh "flip"): the same lattice described by a less tilted cell, or
  // nothing if no tilt passes tilt_limit times the length it is measured against. As LAMMPS does
  // (and in its order): yz against ly first, replacing c by c -+ b (so xz changes by -+ xy), then
  // xz against lx (c -+ a), then xy against lx (b -+ a); a tilt t flips while t >= limit L or
  // t < -limit L. With a limit above 1/2 (LAMMPS: 0.6) the cell does not flip back and forth
  // around the half-length. The origin and the lengths stay as they are.
  // Throws InputError unless tilt_limit >= 0.5.
  std::optional<CellFlip> flipped(double tilt_limit) const;

 private:
  Mat3 h_;
  Mat3 h_inv_;
  Vec3 origin_;
  double volume_;
};

// The result of Box::flipped: H' = H basis, with basis an integer matrix of determinant 1, so
// that both cells describe the same periodic lattice. A position keeps its Cartesian value; its
// image counter n becomes image_map n (image_map = basis^-1), so that the unwrapped position
// r + H n = r + H' n' does not change.
struct CellFlip {
  Box box;
  IMat3 basis;
  IMat3 image_map;
};

}  // namespace flowarrest
