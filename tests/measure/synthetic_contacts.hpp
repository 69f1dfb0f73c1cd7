// Synthetic contact networks drawn from the distributions of the paper's Eqs. 3-4, and the exact
// averages of those distributions over the sphere, shared by the fabric validation tests.
//
//   P(n) = (1 + A^c:nn) / (4 pi)                              (contact normals)
//   f^n(n) = f0 (1 + A^n:nn) * xi                              (xi: mean-one noise)
//   f^t_i(n) = f0 (A^t_ik n_k - (A^t:nn) n_i) + eta            (eta: zero-mean noise in the tangent
//   plane) branch r = l n, l uniform in [branch_min, branch_max]
//
// The random numbers come from std::mt19937_64 (whose sequence the standard fixes) turned into
// doubles by hand, so every platform draws the same contacts.
#pragma once

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "core/types.hpp"
#include "measure/contact_network.hpp"

namespace flowarrest::test {

constexpr double pi = 3.14159265358979323846;

struct DistributionSpec {
  Mat3 ac = Mat3::Zero();  // A^c, symmetric deviatoric, 1 + A^c:nn > 0 for all n
  Mat3 an = Mat3::Zero();  // A^n
  Mat3 at = Mat3::Zero();  // A^t
  double f0 = 1.0;
  double normal_noise = 0.5;      // xi uniform in [1 - normal_noise, 1 + normal_noise]
  double tangential_noise = 0.1;  // eta: each component of a vector in [-1, 1]^3 times this f0,
                                  // projected on the tangent plane
  double branch_min = 0.95;
  double branch_max = 1.05;
};

class ContactSampler {
 public:
  ContactSampler(const DistributionSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(spec.ac);
    acceptance_bound_ = 1.0 + eig.eigenvalues().maxCoeff();
  }

  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform on the sphere (Archimedes: z uniform in [-1, 1], azimuth uniform).
  Vec3 isotropic_normal() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * pi);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return Vec3(s * std::cos(phi), s * std::sin(phi), z);
  }

  // From P(n) by rejection: accept a uniform n with probability (1 + A^c:nn) / (1 + max eig).
  Vec3 normal() {
    for (;;) {
      const Vec3 n = isotropic_normal();
      if (uniform() * acceptance_bound_ < 1.0 + n.dot(spec_.ac * n)) return n;
    }
  }

  // Appends one contact to the network.
  void add_contact(ContactNetwork& network) {
    const Vec3 n = normal();
    const double fn = spec_.f0 * (1.0 + n.dot(spec_.an * n)) *
                      uniform(1.0 - spec_.normal_noise, 1.0 + spec_.normal_noise);
    Vec3 ft = spec_.f0 * (spec_.at * n - n.dot(spec_.at * n) * n);
    Vec3 eta(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
    eta -= eta.dot(n) * n;
    ft += spec_.tangential_noise * spec_.f0 * eta;
    const double l = uniform(spec_.branch_min, spec_.branch_max);
    network.add(0, 1, l * n, fn * n + ft);
  }

 private:
  DistributionSpec spec_;
  std::mt19937_64 rng_;
  double acceptance_bound_ = 1.0;
};

// A symmetric deviatoric tensor: a * (the simple-shear deviator e1 e2 + e2 e1 rotated by
// angle about the axis), so that sqrt(A:A/2) = |a|.
inline Mat3 shear_deviator(double a, double angle = 0.0, const Vec3& axis = Vec3::UnitZ()) {
  Mat3 e = Mat3::Zero();
  e(0, 1) = e(1, 0) = 1.0;
  const Mat3 r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return a * r * e * r.transpose();
}

// Averages over the sphere, (1/4 pi) int g(n) dn, by Gauss-Legendre in cos(theta) (8 nodes:
// exact to degree 15) and the trapezoid rule in the azimuth (32 nodes: exact to degree 31):
// exact for the polynomials of degree <= 7 in n that appear here.
template <class F>
Mat3 sphere_average(F&& g) {
  static constexpr std::array<double, 8> x = {
      -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
      0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static constexpr std::array<double, 8> w = {
      0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
      0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  constexpr int azimuths = 32;
  Mat3 sum = Mat3::Zero();
  for (std::size_t a = 0; a < x.size(); ++a) {
    const double s = std::sqrt(1.0 - x[a] * x[a]);
    for (int b = 0; b < azimuths; ++b) {
      const double phi = 2.0 * pi * b / azimuths;
      const Vec3 n(s * std::cos(phi), s * std::sin(phi), x[a]);
      sum += (w[a] / (2.0 * azimuths)) * g(n);
    }
  }
  return sum;
}

// The exact <F (x) n>_P of the distributions without noise (noise has mean zero given n), in
// units of f0: sum_c F_c (x) n_c / Nc tends to f0 times this.
inline Mat3 exact_force_moment(const DistributionSpec& d) {
  return sphere_average([&](const Vec3& n) -> Mat3 {
    const double density = 1.0 + n.dot(d.ac * n);
    const Vec3 f = (1.0 + n.dot(d.an * n)) * n + (d.at * n - n.dot(d.at * n) * n);
    return density * f * n.transpose();
  });
}

}  // namespace flowarrest::test
