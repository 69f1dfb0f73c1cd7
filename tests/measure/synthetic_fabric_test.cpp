// Statistical validation of the fabric tensors and of the stress-force-fabric relation on
// synthetic contacts drawn from the paper's Eqs. 3-4 (synthetic_contacts.hpp).
//
// Standard errors come from the sample by batch means: the 10^6 contacts are drawn as 100
// independent batches of 10^4; the standard error of the full-sample estimate of a quantity is
// the standard deviation of its 100 batch estimates over sqrt(100). (The batch estimates are
// ratios and norms of sums, so they carry a bias of order 1/10^4 of their own; their spread
// still measures the full estimate's error to within a few per cent, and the full estimate's
// own bias, of order 1/10^6, is far below it.)
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "measure/fabric.hpp"
#include "measure/stress_invariants.hpp"
#include "synthetic_contacts.hpp"

namespace flowarrest {
namespace {

using test::ContactSampler;
using test::DistributionSpec;
using test::shear_deviator;

constexpr int batches = 100;
constexpr int per_batch = 10000;

void report(const std::string& line) {
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

std::array<double, 6> components(const Mat3& m) {
  return {m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)};
}
constexpr const char* component_names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};

// Everything a test compares, from one network.
struct Quantities {
  Mat3 ac, an, at;
  double f0;
  double mu;
  double predicted_magnitude;   // (2/5)(a_c + a_n + 3/2 a_t), a = sign sqrt(A:A/2)
  double predicted_projection;  // the same from (A:s)/(2 tau)
  Mat3 an_unweighted;           // A^n without the 1/(1 + A^c:nn) weights (for the power check)

  std::vector<double> flat() const {
    std::vector<double> v;
    for (const Mat3* m : {&ac, &an, &at, &an_unweighted}) {
      for (double x : components(*m)) v.push_back(x);
    }
    for (double x : {f0, mu, predicted_magnitude, predicted_projection, mu - predicted_magnitude,
                     mu - predicted_projection}) {
      v.push_back(x);
    }
    return v;
  }
};

// Offsets into Quantities::flat() (26 and 27, the predictions, are read through the differences).
constexpr int k_ac = 0, k_an = 6, k_at = 12, k_an_unweighted = 18, k_f0 = 24, k_mu = 25,
              k_diff_mag = 28, k_diff_proj = 29;

Quantities quantities(const ContactNetwork& network) {
  const Box box = Box::cube(100.0);  // the volume cancels in every quantity here
  const StressInvariants stress = stress_invariants(contact_stress(network, box));
  const Fabric f = fabric(network, stress);
  const StressForceFabric sff = stress_force_fabric(f, stress);
  Mat3 hn = Mat3::Zero();
  for (std::size_t c = 0; c < network.size(); ++c) {
    hn += network.normal_force[c] * network.normal[c] * network.normal[c].transpose();
  }
  return Quantities{f.contact.tensor,
                    f.normal.tensor,
                    f.tangential.tensor,
                    f.mean_normal_force,
                    stress.ratio,
                    sff.magnitude.predicted_ratio,
                    sff.projection.predicted_ratio,
                    7.5 * deviatoric_part(hn) / hn.trace()};
}

struct Sampled {
  std::vector<double> value;           // full-sample estimates
  std::vector<double> standard_error;  // by batch means
};

Sampled sample(const DistributionSpec& spec, std::uint64_t seed) {
  ContactSampler sampler(spec, seed);
  ContactNetwork all, batch;
  all.reserve(static_cast<std::size_t>(batches) * per_batch);
  batch.reserve(per_batch);
  std::vector<std::vector<double>> estimates;
  for (int b = 0; b < batches; ++b) {
    batch.clear();
    for (int c = 0; c < per_batch; ++c) sampler.add_contact(batch);
    estimates.push_back(quantities(batch).flat());
    for (std::size_t c = 0; c < batch.size(); ++c) {
      all.add(batch.i[c], batch.j[c], batch.branch[c], batch.force(c));
    }
  }
  Sampled s;
  s.value = quantities(all).flat();
  const std::size_t q = s.value.size();
  s.standard_error.assign(q, 0.0);
  for (std::size_t k = 0; k < q; ++k) {
    double mean = 0.0;
    for (const auto& e : estimates) mean += e[k];
    mean /= batches;
    double var = 0.0;
    for (const auto& e : estimates) var += (e[k] - mean) * (e[k] - mean);
    var /= (batches - 1);
    s.standard_error[k] = std::sqrt(var / batches);
  }
  return s;
}

// Each component of the estimate within 3 standard errors of the truth; returns the largest
// |error| / SE seen.
double expect_tensor_near(const Sampled& s, int offset, const Mat3& truth,
                          const std::string& name) {
  const auto t = components(truth);
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double value = s.value[offset + k];
    const double se = s.standard_error[offset + k];
    const double z = std::abs(value - t[k]) / se;
    worst = std::max(worst, z);
    EXPECT_LT(std::abs(value - t[k]), 3.0 * se)
        << name << "_" << component_names[k] << ": estimate " << value << ", truth " << t[k]
        << ", standard error " << se;
    // The test must be able to see an error of a few hundredths.
    EXPECT_LT(se, 5e-3) << name << "_" << component_names[k];
  }
  return worst;
}

Mat3 rotated(const Vec3& eigenvalues, double angle, const Vec3& axis) {
  const Mat3 r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return r * eigenvalues.asDiagonal() * r.transpose();
}

TEST(SyntheticFabric, RecoversKnownAnisotropies) {
  DistributionSpec spec;
  // Three deviatoric tensors with different principal axes and shapes.
  spec.ac = rotated(Vec3(0.3, -0.1, -0.2), 0.7, Vec3(1, 2, 3));
  spec.an = rotated(Vec3(0.25, 0.05, -0.3), -0.4, Vec3(-2, 1, 1));
  spec.at = rotated(Vec3(0.2, -0.15, -0.05), 1.1, Vec3(0, 1, -1));
  spec.f0 = 2.5;
  const Sampled s = sample(spec, 20240601);

  const double zc = expect_tensor_near(s, k_ac, spec.ac, "A^c");
  const double zn = expect_tensor_near(s, k_an, spec.an, "A^n");
  const double zt = expect_tensor_near(s, k_at, spec.at, "A^t");
  const double zf = std::abs(s.value[k_f0] - spec.f0) / s.standard_error[k_f0];
  EXPECT_LT(std::abs(s.value[k_f0] - spec.f0), 3.0 * s.standard_error[k_f0])
      << "f0 " << s.value[k_f0] << " +- " << s.standard_error[k_f0];
  report(fmt::format(
      "anisotropic sample (1e6 contacts): largest |error|/SE: A^c {:.2f}, A^n {:.2f}, A^t {:.2f}, "
      "f0 {:.2f} (f0 = {:.5f} +- {:.5f}, truth {}); SE of A^c_xy {:.2e}, A^n_xy {:.2e}, A^t_xy "
      "{:.2e}",
      zc, zn, zt, zf, s.value[k_f0], s.standard_error[k_f0], spec.f0, s.standard_error[k_ac + 3],
      s.standard_error[k_an + 3], s.standard_error[k_at + 3]));

  // Power: without the 1/(1 + A^c:nn) weights A^n comes out near A^n + A^c, many standard
  // errors away; the test above would catch a missing weight.
  double worst_unweighted = 0.0;
  const auto truth = components(spec.an);
  for (int k = 0; k < 6; ++k) {
    worst_unweighted =
        std::max(worst_unweighted, std::abs(s.value[k_an_unweighted + k] - truth[k]) /
                                       s.standard_error[k_an_unweighted + k]);
  }
  report(fmt::format("unweighted A^n: largest |error|/SE {:.1f}", worst_unweighted));
  EXPECT_GT(worst_unweighted, 20.0);
}

TEST(SyntheticFabric, IsotropicSampleHasNoAnisotropy) {
  DistributionSpec spec;  // A^c = A^n = A^t = 0, f0 = 1, with the same noise
  const Sampled s = sample(spec, 777);
  const double zc = expect_tensor_near(s, k_ac, Mat3::Zero(), "A^c");
  const double zn = expect_tensor_near(s, k_an, Mat3::Zero(), "A^n");
  const double zt = expect_tensor_near(s, k_at, Mat3::Zero(), "A^t");
  EXPECT_LT(std::abs(s.value[k_f0] - 1.0), 3.0 * s.standard_error[k_f0]);
  report(
      fmt::format("isotropic sample (1e6 contacts): largest |component|/SE: A^c {:.2f}, A^n "
                  "{:.2f}, A^t {:.2f}; "
                  "SE of A^c_xx {:.2e}",
                  zc, zn, zt, s.standard_error[k_ac]));
}

// ---------------------------------------------------------------------------------------------
// Stress-force-fabric relation (Eq. 6), and the bound on its second-order error.
//
// With the distributions of Eqs. 3-4 (no noise: it has mean zero given n and drops out of the
// averages), P = (Nc <l> f0 / V) <n (x) F>_P, and the moments of n over the sphere,
//   <n_i n_j> = d_ij/3, <n_i n_j n_k n_l> = (3 terms d d)/15, <n^6> = (15 terms d d d)/105,
// give for symmetric deviatoric A^c, A^n, A^t (K = Nc <l> f0 / V):
//   <F_i n_j>/f0 = d_ij/3 + (2/15)(A^c + A^n)_ij + (1/5) A^t_ij
//                + [2 d_ij A^n:A^c + 4 (A^n A^c + A^c A^n)_ij] / 105
//                + [10 (A^t A^c)_ij - 4 (A^c A^t)_ij - 2 d_ij A^t:A^c] / 105.
// (exact: the test SecondOrderMomentsMatchQuadrature checks it against quadrature). So
//   p = (K/3)(1 + eps),  eps = (2/15) A^n:A^c,
//   s = K (D + Q),       D = (2/15)(A^c + A^n) + (1/5) A^t,
//                        Q = [4 dev(A^n A^c + A^c A^n) + 3 dev(A^t A^c + A^c A^t)] / 105,
// and mu = tau/p = 3 ||D + Q|| / (1 + eps) with ||X|| = sqrt(X:X/2).
//
// Norm form: if A^c, A^n, A^t are co-axial and proportional (A^x = a_x E, ||E|| = 1, a_x >= 0),
// 3 ||D|| = (2/5)(a_c + a_n + 3/2 a_t) = mu_1, and by the triangle inequality
//   |mu - mu_1| <= 3 ||Q|| / (1 + eps) + mu_1 |eps| / (1 + eps)       (*)
// which is of second order in the anisotropies.
// Projection form: with a'_x = (A^x:s)/(2 tau), tau = s:s/(2 tau) = K (D:s + Q:s)/(2 tau), so
//   mu = [mu_1' + 3 (Q:s)/(2 tau)] / (1 + eps), mu_1' = (2/5)(a'_c + a'_n + 3/2 a'_t),
// exactly, and since |Q:s|/(2 tau) <= ||Q||, (*) holds with mu_1' for any orientations, co-axial
// or not. The test checks the sample's mu - mu_1 against (*) (plus 3 standard errors), and also
// against its exact value, mu_exact - mu_1 of the distributions (from quadrature), within 3
// standard errors.

struct Exact {
  double mu = 0.0;
  double mu1_magnitude = 0.0;
  double mu1_projection = 0.0;
  double bound_magnitude = 0.0;   // (*) with mu_1
  double bound_projection = 0.0;  // (*) with mu_1'
};

Exact exact_relation(const DistributionSpec& d) {
  const Mat3 moment = test::exact_force_moment(d);  // <F (x) n>/f0
  const StressInvariants stress = stress_invariants(moment.transpose());
  const double eps = 2.0 / 15.0 * double_dot(d.an, d.ac);
  const Mat3 q = (4.0 * deviatoric_part(d.an * d.ac + d.ac * d.an) +
                  3.0 * deviatoric_part(d.at * d.ac + d.ac * d.at)) /
                 105.0;
  auto projection = [&](const Mat3& a) {
    return double_dot(a, stress.deviator) / (2.0 * stress.shear);
  };
  Exact e;
  e.mu = stress.ratio;
  e.mu1_magnitude = 0.4 * (half_norm(d.ac) + half_norm(d.an) + 1.5 * half_norm(d.at));
  e.mu1_projection = 0.4 * (projection(d.ac) + projection(d.an) + 1.5 * projection(d.at));
  e.bound_magnitude = (3.0 * half_norm(q) + e.mu1_magnitude * std::abs(eps)) / (1.0 + eps);
  e.bound_projection = (3.0 * half_norm(q) + e.mu1_projection * std::abs(eps)) / (1.0 + eps);
  return e;
}

TEST(StressForceFabric, SecondOrderMomentsMatchQuadrature) {
  DistributionSpec d;
  d.ac = rotated(Vec3(0.3, -0.1, -0.2), 0.7, Vec3(1, 2, 3));
  d.an = rotated(Vec3(0.25, 0.05, -0.3), -0.4, Vec3(-2, 1, 1));
  d.at = rotated(Vec3(0.2, -0.15, -0.05), 1.1, Vec3(0, 1, -1));
  const Mat3 i = Mat3::Identity();
  const Mat3 formula =
      i / 3.0 + 2.0 / 15.0 * (d.ac + d.an) + d.at / 5.0 +
      (2.0 * i * double_dot(d.an, d.ac) + 4.0 * (d.an * d.ac + d.ac * d.an)) / 105.0 +
      (10.0 * d.at * d.ac - 4.0 * d.ac * d.at - 2.0 * i * double_dot(d.at, d.ac)) / 105.0;
  const double diff = (test::exact_force_moment(d) - formula).cwiseAbs().maxCoeff();
  report(fmt::format("second-order moment formula vs quadrature: max |diff| {:.2e}", diff));
  EXPECT_LT(diff, 1e-14);
  // Dropping a second-order term would show: the smallest of them is far above round-off.
  EXPECT_GT((4.0 * (d.ac * d.at) / 105.0).cwiseAbs().maxCoeff(), 1e-4);
}

void check_relation(const Sampled& s, const Exact& e, bool coaxial, const std::string& name) {
  const double mu = s.value[k_mu];
  const double mu_se = s.standard_error[k_mu];
  const double diff_mag = s.value[k_diff_mag], se_mag = s.standard_error[k_diff_mag];
  const double diff_proj = s.value[k_diff_proj], se_proj = s.standard_error[k_diff_proj];
  report(fmt::format(
      "{}: mu {:.5f} +- {:.5f} (exact {:.5f}); mu - (2/5)(a_c + a_n + 3/2 a_t): norm form "
      "{:+.5f} +- {:.5f} (exact {:+.5f}, bound {:.5f}), projection form {:+.5f} +- {:.5f} (exact "
      "{:+.5f}, bound {:.5f})",
      name, mu, mu_se, e.mu, diff_mag, se_mag, e.mu - e.mu1_magnitude, e.bound_magnitude, diff_proj,
      se_proj, e.mu - e.mu1_projection, e.bound_projection));
  // The measured mu is that of the distributions.
  EXPECT_LT(std::abs(mu - e.mu), 3.0 * mu_se);
  // The projection form holds within the second-order bound in every case ...
  EXPECT_LT(std::abs(diff_proj), e.bound_projection + 3.0 * se_proj);
  EXPECT_LT(std::abs(diff_proj - (e.mu - e.mu1_projection)), 3.0 * se_proj);
  // ... the norm form only for co-axial tensors.
  EXPECT_LT(std::abs(diff_mag - (e.mu - e.mu1_magnitude)), 3.0 * se_mag);
  if (coaxial) {
    EXPECT_LT(std::abs(diff_mag), e.bound_magnitude + 3.0 * se_mag);
  } else {
    EXPECT_GT(std::abs(diff_mag), e.bound_magnitude + 3.0 * se_mag);
  }
  // The bound is of second order: small against mu and against the terms it tests (an error of
  // one half in the weight of a_t, for instance, moves the prediction by (1/5) a_t).
  EXPECT_LT(e.bound_magnitude, 0.06 * e.mu);
}

TEST(StressForceFabric, CoaxialTensorsSatisfyEq6WithinSecondOrderBound) {
  DistributionSpec d;
  d.ac = shear_deviator(0.25);
  d.an = shear_deviator(0.2);
  d.at = shear_deviator(0.1);
  const Exact e = exact_relation(d);
  ASSERT_GT(0.2 * 0.1, e.bound_magnitude + 0.002);  // a wrong a_t weight would be detected
  check_relation(sample(d, 31337), e, /*coaxial=*/true, "co-axial");
}

TEST(StressForceFabric, NonCoaxialTensorsNeedTheProjectionForm) {
  DistributionSpec d;
  d.ac = shear_deviator(0.3);
  d.an = shear_deviator(0.25, 0.5);
  d.at = shear_deviator(0.1, -0.6, Vec3(1, 0, 0));
  check_relation(sample(d, 4242), exact_relation(d), /*coaxial=*/false, "not co-axial");
}

}  // namespace
}  // namespace flowarrest
