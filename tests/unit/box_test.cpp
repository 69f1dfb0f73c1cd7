// The triclinic cell: coordinate maps, wrapping, minimum image, widths and validation.
#include "box/box.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/errors.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

using test::Random;

// Lattice vectors built from LAMMPS' parameters by hand, independently of Box.
struct Lattice {
  Vec3 a, b, c;
};
Lattice lattice_of(const Box& box) {
  return {Vec3(box.lx(), 0, 0), Vec3(box.xy(), box.ly(), 0), Vec3(box.xz(), box.yz(), box.lz())};
}

double scale_of(const Box& box) {
  return box.h().cwiseAbs().maxCoeff();
}

TEST(Box, ColumnsAreLatticeVectorsAndVolumeIsDeterminant) {
  const Box box = Box::from_lammps(Vec3(1, -2, 3), Vec3(4, 5, 6), 1.5, -2.0, 2.5);
  const Lattice l = lattice_of(box);
  EXPECT_EQ(box.h().col(0), Vec3(4, 0, 0));
  EXPECT_EQ(box.h().col(1), Vec3(1.5, 5, 0));
  EXPECT_EQ(box.h().col(2), Vec3(-2.0, 2.5, 6));
  EXPECT_EQ(box.origin(), Vec3(1, -2, 3));
  EXPECT_DOUBLE_EQ(box.volume(), 120.0);
  EXPECT_DOUBLE_EQ(box.volume(), l.a.dot(l.b.cross(l.c)));
  EXPECT_NEAR((box.h() * box.h_inv() - Mat3::Identity()).norm(), 0.0, 1e-15);
  const IVec3 n(2, -1, 3);
  EXPECT_NEAR((box.image_shift(n) - (2 * l.a - l.b + 3 * l.c)).norm(), 0.0, 1e-13);
  EXPECT_EQ(Box::cube(2.5).h(), Mat3::Identity() * 2.5);
  EXPECT_EQ(Box::cube(2.5).origin(), Vec3::Zero());
}

TEST(Box, FractionalCartesianRoundTrip) {
  Random random(11);
  for (int cell = 0; cell < 50; ++cell) {
    const Box box = random.tilted_box(1.0, 20.0);
    const Lattice l = lattice_of(box);
    const double tol = 1e-13 * (scale_of(box) + box.origin().norm());
    // The corners of the cell are at integer fractional coordinates.
    EXPECT_NEAR((box.fractional(box.origin() + l.a + l.b + l.c) - Vec3(1, 1, 1)).norm(), 0, 1e-13);
    EXPECT_NEAR((box.fractional(box.origin() + l.b) - Vec3(0, 1, 0)).norm(), 0, 1e-13);
    for (int k = 0; k < 100; ++k) {
      const Vec3 s = random.vector(-3.0, 3.0);
      const Vec3 r = box.cartesian(s);
      EXPECT_NEAR((r - (box.origin() + s.x() * l.a + s.y() * l.b + s.z() * l.c)).norm(), 0, tol);
      EXPECT_NEAR((box.fractional(r) - s).norm(), 0.0, 1e-13);
      const Vec3 q = random.vector(-50.0, 50.0);
      EXPECT_NEAR((box.cartesian(box.fractional(q)) - q).norm(), 0.0, 1e-13 * (100 + tol));
    }
  }
}

void expect_in_cell(const Box& box, const Vec3& r) {
  const Vec3 s = box.fractional(r);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(s[k], 0.0) << "component " << k;
    EXPECT_LT(s[k], 1.0) << "component " << k;
  }
}

TEST(Box, WrapMovesIntoCellAndKeepsUnwrappedPosition) {
  Random random(12);
  int moved = 0;
  for (int cell = 0; cell < 50; ++cell) {
    const Box box = random.tilted_box(1.0, 20.0);
    const double tol = 1e-12 * (scale_of(box) + box.origin().norm());
    for (int k = 0; k < 200; ++k) {
      const Vec3 s = random.vector(-5.0, 5.0);
      const IVec3 image0(random.integer(-4, 4), random.integer(-4, 4), random.integer(-4, 4));
      const Vec3 r0 = box.cartesian(s);
      Vec3 r = r0;
      IVec3 image = image0;
      box.wrap(r, image);
      expect_in_cell(box, r);
      EXPECT_EQ(image - image0, s.array().floor().cast<int>().matrix());
      EXPECT_NEAR((r + box.image_shift(image) - (r0 + box.image_shift(image0))).norm(), 0.0,
                  5 * tol);
      moved += (image != image0);
    }
  }
  EXPECT_GT(moved, 9000);
}

TEST(Box, WrapLeavesPointsInsideUntouchedAndHandlesFaces) {
  const Box box = Box::from_lammps(Vec3(-1.0, 0.5, 2.0), Vec3(3.0, 4.0, 5.0), 1.7, -1.1, 2.3);
  // A point inside stays bit for bit where it is (data files rely on it).
  const Vec3 inside = box.cartesian(Vec3(0.25, 0.999, 1e-12));
  Vec3 r = inside;
  IVec3 image(3, -2, 1);
  box.wrap(r, image);
  EXPECT_EQ(r, inside);
  EXPECT_EQ(image, IVec3(3, -2, 1));

  // On the upper face: the cell is half-open, so s = 1 becomes s = 0 of the next cell. (Lengths
  // and tilt are powers of two so that s comes out as exactly 1.)
  {
    const Box exact = Box::from_lammps(Vec3::Zero(), Vec3(2, 4, 8), 0.5, 0, 0);
    Vec3 on_face = exact.h().col(0) + 0.5 * exact.h().col(1);
    ASSERT_EQ(exact.fractional(on_face), Vec3(1.0, 0.5, 0.0));
    IVec3 n = IVec3::Zero();
    exact.wrap(on_face, n);
    EXPECT_EQ(n, IVec3(1, 0, 0));
    EXPECT_EQ(exact.fractional(on_face), Vec3(0.0, 0.5, 0.0));
  }

  // Just below the lower face by less than round-off of s: must not end up at s == 1.
  for (double tiny : {-1e-300, -1e-18, -std::numeric_limits<double>::denorm_min()}) {
    Vec3 s(0.5, 0.5, 0.5);
    s.y() = tiny;
    r = box.cartesian(s);
    image.setZero();
    box.wrap(r, image);
    expect_in_cell(box, r);
    EXPECT_NEAR((r + box.image_shift(image) - box.cartesian(s)).norm(), 0.0, 1e-14);
  }
}

// The shortest of dr - H n over all n in [-3, 3]^3.
Vec3 brute_force_minimum_image(const Box& box, const Vec3& dr) {
  Vec3 best = dr;
  double best_sq = std::numeric_limits<double>::infinity();
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) {
        const Vec3 candidate = dr - box.image_shift(IVec3(i, j, k));
        if (candidate.squaredNorm() < best_sq) {
          best_sq = candidate.squaredNorm();
          best = candidate;
        }
      }
  return best;
}

TEST(Box, MinimumImageMatchesBruteForceInTiltedCells) {
  Random random(13);
  int naive_wrong = 0;
  int samples = 0;
  for (int cell = 0; cell < 400; ++cell) {
    // Lengths differ by up to a factor of 6 and tilts go to +-0.6: far from a cube, so that the
    // shortest image is sometimes more than one cell away from the rounded one. (The shortest
    // image of such separations lies within [-3, 3]^3: a search over [-8, 8]^3 found none outside.)
    const Box box = random.tilted_box(1.0, 6.0);
    for (int k = 0; k < 100; ++k) {
      // Separations up to 1.5 cells away, so that the answer is not always the vector itself.
      const Vec3 dr = box.h() * random.vector(-1.5, 1.5);
      const Vec3 expected = brute_force_minimum_image(box, dr);
      const Vec3 got = box.minimum_image(dr);
      ASSERT_NEAR((got - expected).norm(), 0.0, 1e-9)
          << "cell\n"
          << box.h() << "\ndr " << dr.transpose() << "\ngot " << got.transpose() << " |"
          << got.norm() << "| expected " << expected.transpose() << " |" << expected.norm() << "|";
      // The result is an image of dr.
      const Vec3 n = box.h_inv() * (dr - got);
      EXPECT_NEAR((n - n.array().round().matrix()).norm(), 0.0, 1e-9);
      const Vec3 naive = dr - box.h() * (box.h_inv() * dr).array().round().matrix();
      naive_wrong += naive.norm() > expected.norm() + 1e-9;
      ++samples;
    }
  }
  // Rounding the fractional coordinates alone must be wrong often in such cells, or this test
  // would not tell a correct minimum image from the naive one.
  EXPECT_GT(naive_wrong, samples / 100) << naive_wrong << " of " << samples;
}

TEST(Box, MinimumImageOfShortVectorsIsTheVectorItself) {
  Random random(14);
  for (int cell = 0; cell < 50; ++cell) {
    const Box box = random.tilted_box(2.0, 6.0);
    const double half_width = 0.5 * box.perpendicular_widths().minCoeff();
    for (int k = 0; k < 100; ++k) {
      Vec3 dr = random.vector(-1.0, 1.0);
      dr *= 0.999 * half_width * random.uniform(0.0, 1.0) / dr.norm();
      EXPECT_NEAR((box.minimum_image(dr) - dr).norm(), 0.0, 1e-12);
      // Shifting by any lattice vector does not change the answer.
      const IVec3 n(random.integer(-2, 2), random.integer(-2, 2), random.integer(-2, 2));
      EXPECT_NEAR((box.minimum_image(dr + box.image_shift(n)) - dr).norm(), 0.0, 1e-11);
    }
  }
}

TEST(Box, PerpendicularWidthsMatchGeometry) {
  // Cube and orthogonal box.
  EXPECT_NEAR((Box::cube(3.0).perpendicular_widths() - Vec3(3, 3, 3)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((Box::from_lammps(Vec3::Zero(), Vec3(2, 3, 4), 0, 0, 0).perpendicular_widths() -
               Vec3(2, 3, 4))
                  .norm(),
              0.0, 1e-14);
  // Shear in xy only: the a-face (spanned by b and c) leans, so the x width shrinks to
  // lx ly / |b|; y and z are unchanged.
  {
    const Box box = Box::from_lammps(Vec3::Zero(), Vec3(2, 3, 4), 1.2, 0, 0);
    const Vec3 w = box.perpendicular_widths();
    EXPECT_NEAR(w.x(), 2.0 * 3.0 / std::hypot(3.0, 1.2), 1e-14);
    EXPECT_NEAR(w.y(), 3.0, 1e-14);
    EXPECT_NEAR(w.z(), 4.0, 1e-14);
  }
  // Shear in yz only: the y width shrinks to ly lz / |c|.
  {
    const Box box = Box::from_lammps(Vec3::Zero(), Vec3(2, 3, 4), 0, 0, -1.5);
    const Vec3 w = box.perpendicular_widths();
    EXPECT_NEAR(w.x(), 2.0, 1e-14);
    EXPECT_NEAR(w.y(), 3.0 * 4.0 / std::hypot(4.0, 1.5), 1e-14);
    EXPECT_NEAR(w.z(), 4.0, 1e-14);
  }
  // General cells: width k is the distance between the planes s_k = 0 and s_k = 1, i.e.
  // 1 / |row k of H^-1| (the reciprocal lattice vector), and the distance from the k-th lattice
  // vector's tip to the face spanned by the other two.
  Random random(15);
  for (int cell = 0; cell < 100; ++cell) {
    const Box box = random.tilted_box(1.0, 10.0);
    const Lattice l = lattice_of(box);
    const Vec3 w = box.perpendicular_widths();
    const Vec3 tips[3] = {l.a, l.b, l.c};
    const Vec3 normals[3] = {l.b.cross(l.c).normalized(), l.c.cross(l.a).normalized(),
                             l.a.cross(l.b).normalized()};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(w[k], 1.0 / box.h_inv().row(k).norm(), 1e-12 * w[k]);
      EXPECT_NEAR(w[k], std::abs(tips[k].dot(normals[k])), 1e-12 * w[k]);
      EXPECT_LE(w[k], box.h()(k, k) + 1e-12);
    }
  }
}

TEST(Box, InvalidCellThrows) {
  const Mat3 good = Box::from_lammps(Vec3::Zero(), Vec3(2, 3, 4), 0.5, 0.25, -0.5).h();
  EXPECT_NO_THROW(Box{good});
  for (const auto& [row, col] : {std::pair{1, 0}, std::pair{2, 0}, std::pair{2, 1}}) {
    Mat3 h = good;
    h(row, col) = 1e-3;
    EXPECT_THROW(Box{h}, InputError) << "lower entry " << row << "," << col;
  }
  for (int k = 0; k < 3; ++k) {
    for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
      Mat3 h = good;
      h(k, k) = bad;
      try {
        Box box(h);
        ADD_FAILURE() << "no throw for h(" << k << "," << k << ") = " << bad;
      } catch (const InputError& e) {
        EXPECT_NE(e.field().find(std::to_string(k)), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_THROW(Box::cube(0.0), InputError);
  EXPECT_THROW(Box::cube(-2.0), InputError);
  EXPECT_THROW(Box::from_lammps(Vec3::Zero(), Vec3(1, 0, 1), 0, 0, 0), InputError);
}

}  // namespace
}  // namespace flowarrest
