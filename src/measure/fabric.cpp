#include "measure/fabric.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace flowarrest {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// An anisotropy with sqrt(A:A/2) below this, or a stress with tau below this times p, counts as
// isotropic for the co-axiality angle.
constexpr double isotropy_tolerance = 1e-12;

// Symmetric 3x3 sums kept as six scalars (xx yy zz xy xz yz) in the contact loops.
struct Sym6 {
  double v[6] = {0, 0, 0, 0, 0, 0};
  void add(const Vec3& n, double w) {
    v[0] += w * n.x() * n.x();
    v[1] += w * n.y() * n.y();
    v[2] += w * n.z() * n.z();
    v[3] += w * n.x() * n.y();
    v[4] += w * n.x() * n.z();
    v[5] += w * n.y() * n.z();
  }
  Mat3 matrix(double scale) const {
    Mat3 m;
    m << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    return scale * m;
  }
};

}  // namespace

double coaxiality_angle(const Mat3& a, const Mat3& b) {
  auto major = [](const Mat3& m, Vec3& direction) {
    if (!m.allFinite()) return false;
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(symmetric_part(m));
    const Vec3& lambda = eig.eigenvalues();  // ascending
    const double scale = lambda.cwiseAbs().maxCoeff();
    if (!(scale > 0.0) || lambda[2] - lambda[1] <= 1e-12 * scale) return false;
    direction = eig.eigenvectors().col(2);
    return true;
  };
  Vec3 u, v;
  if (!major(a, u) || !major(b, v)) return nan;
  return std::acos(std::min(1.0, std::abs(u.dot(v))));
}

Anisotropy anisotropy(const Mat3& tensor, const StressInvariants& stress) {
  Anisotropy a;
  a.tensor = tensor;
  const double along = double_dot(tensor, stress.deviator);
  a.magnitude = (along < 0.0 ? -1.0 : 1.0) * half_norm(tensor);
  a.projection = stress.shear > 0.0 ? along / (2.0 * stress.shear) : nan;
  // Round-off of an isotropic tensor has eigenvectors but no meaningful major direction.
  const bool isotropic = !(half_norm(tensor) > isotropy_tolerance) ||
                         !(stress.shear > isotropy_tolerance * std::abs(stress.pressure));
  a.coaxiality = isotropic ? nan : coaxiality_angle(tensor, stress.deviator);
  return a;
}

Fabric fabric(const ContactNetwork& network, const StressInvariants& stress,
              const FabricOptions& options) {
  Fabric f;
  const std::size_t nc = network.size();
  f.contacts = nc;
  f.has_lammps_tangential = options.lammps_tangential;
  if (nc == 0) return f;
  const double inv_nc = 1.0 / static_cast<double>(nc);

  // Pass 1: R and A^c (Eq. 2 and the text after Eq. 3).
  Sym6 r_sum;
  for (std::size_t c = 0; c < nc; ++c) r_sum.add(network.normal[c], 1.0);
  f.contact_tensor = r_sum.matrix(inv_nc);
  const Mat3 ac = 7.5 * deviatoric_part(f.contact_tensor);

  // Pass 2: the force tensors, each contact weighted by 1 / (1 + A^c:nn).
  Sym6 hn_sum, htl_sum;
  double ht[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  double min_denominator = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3& n = network.normal[c];
    const double denominator = 1.0 + n.dot(ac * n);
    min_denominator = std::min(min_denominator, denominator);
    const double w = 1.0 / denominator;
    hn_sum.add(n, w * network.normal_force[c]);
    const Vec3 ft = w * network.tangential_force[c];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ht[a][b] += ft[a] * n[b];
    if (options.lammps_tangential) htl_sum.add(n, w * network.tangential_force[c].norm());
  }
  f.min_weight_denominator = min_denominator;
  f.normal_force_tensor = hn_sum.matrix(inv_nc);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) f.tangential_force_tensor(a, b) = ht[a][b] * inv_nc;
  f.mean_normal_force = f.normal_force_tensor.trace();
  const double f0 = f.mean_normal_force;

  f.contact = anisotropy(ac, stress);
  f.normal = anisotropy(7.5 * deviatoric_part(f.normal_force_tensor) / f0, stress);
  f.tangential = anisotropy(5.0 * symmetric_part(f.tangential_force_tensor) / f0, stress);
  if (options.lammps_tangential) {
    f.lammps_tangential_force_tensor = htl_sum.matrix(inv_nc);
    f.lammps_tangential =
        anisotropy(5.0 * deviatoric_part(f.lammps_tangential_force_tensor) / f0, stress);
  }
  return f;
}

namespace {

ScaledAnisotropies scaled(double ac, double an, double at, double mu) {
  ScaledAnisotropies s;
  s.predicted_ratio = 0.4 * (ac + an + 1.5 * at);
  s.contact = 0.4 * ac / mu;
  s.normal = 0.4 * an / mu;
  s.tangential = 0.6 * at / mu;
  s.sum = s.contact + s.normal + s.tangential;
  return s;
}

}  // namespace

StressForceFabric stress_force_fabric(const Fabric& fabric, const StressInvariants& stress) {
  StressForceFabric r;
  r.ratio = stress.ratio;
  r.magnitude = scaled(fabric.contact.magnitude, fabric.normal.magnitude,
                       fabric.tangential.magnitude, stress.ratio);
  r.projection = scaled(fabric.contact.projection, fabric.normal.projection,
                        fabric.tangential.projection, stress.ratio);
  return r;
}

}  // namespace flowarrest
