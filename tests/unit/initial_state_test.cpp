// The random gas starting state: reproducible, overlap-free, at the requested volume fraction.
#include "particles/initial_state.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

constexpr double pi = 3.14159265358979323846;

GasSpec spec_with(std::size_t n, double phi, std::uint64_t seed) {
  GasSpec spec;
  spec.n = n;
  spec.volume_fraction = phi;
  spec.seed = seed;
  return spec;
}

void expect_identical(const InitialState& a, const InitialState& b) {
  EXPECT_TRUE(a.box.h() == b.box.h());
  EXPECT_TRUE(a.box.origin() == b.box.origin());
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_EQ(a.particles.diameter, b.particles.diameter);
  EXPECT_EQ(a.particles.density, b.particles.density);
  EXPECT_EQ(a.particles.mass, b.particles.mass);
  EXPECT_TRUE(a.particles.position == b.particles.position);
}

TEST(RandomGas, SameSeedGivesTheSameStateAndAnotherSeedAnother) {
  const InitialState a = random_gas(spec_with(500, 0.1, 7));
  const InitialState b = random_gas(spec_with(500, 0.1, 7));
  expect_identical(a, b);

  const InitialState c = random_gas(spec_with(500, 0.1, 8));
  ASSERT_EQ(c.particles.size(), a.particles.size());
  std::size_t same_positions = 0, same_diameters = 0;
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    same_positions += a.particles.position[i] == c.particles.position[i];
    same_diameters += a.particles.diameter[i] == c.particles.diameter[i];
  }
  EXPECT_EQ(same_positions, 0u);
  EXPECT_EQ(same_diameters, 0u);
  EXPECT_NE(a.box.lx(), c.box.lx());  // the diameters differ, so the cell for the same phi does
}

void expect_valid_gas(const GasSpec& spec) {
  SCOPED_TRACE("n = " + std::to_string(spec.n) + ", phi = " + std::to_string(spec.volume_fraction));
  const InitialState s = random_gas(spec);
  const Particles& p = s.particles;
  ASSERT_EQ(p.size(), spec.n);
  const double length = s.box.lx();
  EXPECT_TRUE(s.box.h() == Mat3::Identity() * length) << "a cube";
  EXPECT_EQ(s.box.origin(), Vec3::Zero());

  double solid = 0.0;
  std::set<std::int64_t> ids;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ids.insert(p.id[i]);
    EXPECT_GE(p.diameter[i], spec.diameter_min);
    EXPECT_LE(p.diameter[i], spec.diameter_max);
    EXPECT_EQ(p.radius[i], 0.5 * p.diameter[i]);
    EXPECT_EQ(p.density[i], spec.density);
    EXPECT_NEAR(p.mass[i], pi / 6.0 * std::pow(p.diameter[i], 3) * spec.density, 1e-14);
    EXPECT_EQ(p.velocity[i], Vec3::Zero());
    EXPECT_EQ(p.omega[i], Vec3::Zero());
    EXPECT_EQ(p.image[i], IVec3::Zero());
    EXPECT_TRUE((p.position[i].array() >= 0.0).all() && (p.position[i].array() < length).all())
        << p.position[i].transpose();
    solid += pi / 6.0 * std::pow(p.diameter[i], 3);
  }
  EXPECT_EQ(ids.size(), spec.n) << "ids are unique";
  EXPECT_NEAR(solid / s.box.volume(), spec.volume_fraction, 1e-12 * spec.volume_fraction);

  // No two spheres overlap, through any face of the cell (brute force over the 27 images: the
  // cell is wider than a contact distance, so no overlapping image lies further out), and no
  // sphere overlaps its own images.
  ASSERT_GE(length, spec.diameter_max);
  double closest = std::numeric_limits<double>::infinity();  // smallest gap / contact distance
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double contact = p.radius[i] + p.radius[j];
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const double r = (p.position[i] - p.position[j] - length * Vec3(a, b, c)).norm();
            ASSERT_GE(r, contact) << "ids " << p.id[i] << " and " << p.id[j] << " overlap";
            closest = std::min(closest, r / contact);
          }
    }
  }
  // Dense enough that some spheres nearly touch: the overlap check is really exercised.
  if (spec.volume_fraction >= 0.2) {
    EXPECT_LT(closest, 1.01);
  }
}

TEST(RandomGas, NoOverlapsAtTheRequestedVolumeFraction) {
  expect_valid_gas(spec_with(1000, 0.05, 1));  // the protocol's starting point
  expect_valid_gas(spec_with(800, 0.3, 2));    // dense: many insertions rejected
  expect_valid_gas(spec_with(6, 0.01, 3));     // few spheres (small insertion grid)
  expect_valid_gas(spec_with(1, 0.1, 4));
  GasSpec wide = spec_with(500, 0.25, 5);
  wide.diameter_min = 0.5;
  wide.diameter_max = 2.0;
  wide.density = 3.0;
  expect_valid_gas(wide);
  GasSpec mono = spec_with(300, 0.2, 6);
  mono.diameter_min = mono.diameter_max = 1.0;
  expect_valid_gas(mono);
}

TEST(RandomGas, DiametersSpreadOverTheRange) {
  const InitialState s = random_gas(spec_with(2000, 0.05, 9));
  const auto [lo, hi] =
      std::minmax_element(s.particles.diameter.begin(), s.particles.diameter.end());
  EXPECT_LT(*lo, 0.951);
  EXPECT_GT(*hi, 1.049);
  double mean = 0.0;
  for (double d : s.particles.diameter) mean += d / 2000.0;
  EXPECT_NEAR(mean, 1.0, 0.003);  // uniform in [0.95, 1.05]: sd of the mean 0.029 / sqrt(2000)
}

TEST(RandomGas, BadSpecThrowsNamingTheField) {
  auto expect_field = [](const GasSpec& spec, const std::string& field) {
    try {
      random_gas(spec);
      ADD_FAILURE() << "no InputError for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GasSpec spec;
  spec.n = 0;
  expect_field(spec, "n");
  for (double phi : {0.0, -0.1, 0.5, 1.0, nan}) {
    spec = GasSpec{};
    spec.volume_fraction = phi;
    expect_field(spec, "volume_fraction");
  }
  for (auto [dmin, dmax] : {std::pair{0.0, 1.0}, std::pair{-1.0, 1.0}, std::pair{1.1, 1.0},
                            std::pair{nan, 1.0}, std::pair{1.0, nan}}) {
    spec = GasSpec{};
    spec.diameter_min = dmin;
    spec.diameter_max = dmax;
    expect_field(spec, "diameter");
  }
  spec = GasSpec{};
  spec.density = 0.0;
  EXPECT_THROW(random_gas(spec), InputError);
}

}  // namespace
}  // namespace flowarrest
