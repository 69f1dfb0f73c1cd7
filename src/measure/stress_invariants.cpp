#include "measure/stress_invariants.hpp"

#include <cmath>
#include <limits>

namespace flowarrest {

Mat3 contact_stress(const ContactNetwork& network, const Box& box) {
  // Scalar accumulators: Eigen's 3x3 += outer product is slower in a loop like this one.
  double w[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t c = 0; c < network.size(); ++c) {
    const Vec3& r = network.branch[c];
    const Vec3 f = network.force(c);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) w[a][b] += r[a] * f[b];
  }
  Mat3 p;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) p(a, b) = w[a][b] / box.volume();
  return p;
}

StressInvariants stress_invariants(const Mat3& stress) {
  StressInvariants s;
  s.pressure = stress.trace() / 3.0;
  s.deviator = symmetric_part(stress) - s.pressure * Mat3::Identity();
  s.shear = half_norm(s.deviator);
  s.ratio = s.pressure != 0.0 ? s.shear / s.pressure : std::numeric_limits<double>::quiet_NaN();
  s.antisymmetric = half_norm(0.5 * (stress - stress.transpose()));
  return s;
}

}  // namespace flowarrest
