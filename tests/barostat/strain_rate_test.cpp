// The strain-rate measures of physics.md: simple shear at rate g gives gamma_dot = g/2, pure
// dilation none; interval means come from integrals of L dt.
#include "measure/strain_rate.hpp"

#include <gtest/gtest.h>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

TEST(StrainRate, SimpleShearGivesHalfTheRate) {
  Mat3 l = Mat3::Zero();
  l(0, 1) = 3e-4;
  const StrainRate r = strain_rate(l);
  EXPECT_DOUBLE_EQ(r.shear_rate, 1.5e-4);
  EXPECT_DOUBLE_EQ(r.volumetric_rate, 0.0);
  EXPECT_DOUBLE_EQ(r.strain_rate(0, 1), 1.5e-4);
  EXPECT_DOUBLE_EQ(r.strain_rate(1, 0), 1.5e-4);
  EXPECT_EQ(r.velocity_gradient, l);
  // Any direction of simple shear, and its sign, give the same rate.
  Mat3 m = Mat3::Zero();
  m(1, 2) = -3e-4;
  EXPECT_DOUBLE_EQ(shear_rate(m), 1.5e-4);
}

TEST(StrainRate, DilationHasNoShearRate) {
  const StrainRate r = strain_rate(-2e-3 * Mat3::Identity());
  EXPECT_NEAR(r.shear_rate, 0.0, 1e-18);
  EXPECT_DOUBLE_EQ(r.volumetric_rate, -6e-3);
  // Uniaxial compression: deviatoric part diag(-2, 1, 1)/3 c, gamma_dot = c / sqrt(3).
  Mat3 u = Mat3::Zero();
  u(2, 2) = -1e-3;
  EXPECT_NEAR(shear_rate(u), 1e-3 / std::sqrt(3.0), 1e-18);
}

TEST(StrainRate, MeanOverAnInterval) {
  Mat3 a = Mat3::Zero(), b = Mat3::Zero();
  a(0, 1) = 0.1;
  b(0, 1) = 0.3;
  b(0, 0) = -0.05;
  const StrainRate r = mean_strain_rate(a, b, 10.0);
  EXPECT_DOUBLE_EQ(r.velocity_gradient(0, 1), 0.02);
  EXPECT_DOUBLE_EQ(r.velocity_gradient(0, 0), -0.005);
  EXPECT_THROW(mean_strain_rate(a, b, 0.0), InputError);
}

}  // namespace
}  // namespace flowarrest
