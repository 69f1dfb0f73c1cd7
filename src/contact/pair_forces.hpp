// The contact-force loop over the pair list, templated on the contact model so that the model's
// evaluate() is inlined into the hot loop. Accumulates forces, torques and the contact virial.
#pragma once

#include "box/box.hpp"
#include "contact/contact_history.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct ContactSums {
  Mat3 virial = Mat3::Zero();  // sum over contacts of r_ij (x) F_ij (compressive positive)
  double elastic_energy = 0.0;
  std::size_t contacts = 0;
};

// Sets particles.force and particles.torque to the contact forces of all touching listed pairs.
// The history of a listed pair that does not touch is erased (LAMMPS semantics).
template <class Model>
ContactSums compute_pair_forces(const Model& model, const Box& box, Particles& p,
                                const PairList& list, ContactHistory& history, bool update_history,
                                double dt) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  const auto shifts = image_shifts(box);
  std::vector<Vec3>& xi = history.slots();
  ContactSums sums;
  // Accumulate the virial in scalars: Eigen's 3x3 += outer product is slower in this loop.
  double w[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 ri = p.position[i];
    Vec3 fi = Vec3::Zero();
    Vec3 ti = Vec3::Zero();
    for (std::uint32_t s = list.row_start[i]; s < list.row_start[i + 1]; ++s) {
      const std::uint32_t j = list.partner[s];
      const Vec3 r_ij = ri - p.position[j] - shifts[list.image[s]];
      const double r_sq = r_ij.squaredNorm();
      if (!Model::touching(r_sq, p.radius[i], p.radius[j])) {
        xi[s].setZero();
        continue;
      }
      const ContactGeometry g{r_ij,
                              r_sq,
                              p.radius[i],
                              p.radius[j],
                              p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
                              p.velocity[i] - p.velocity[j],
                              p.omega[i],
                              p.omega[j]};
      const ContactForce c = model.evaluate(g, xi[s], update_history, dt);
      fi += c.force_on_i;
      ti += c.torque_i;
      p.force[j] -= c.force_on_i;
      p.torque[j] += c.torque_j;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) w[a][b] += r_ij[a] * c.force_on_i[b];
      sums.elastic_energy += c.elastic_energy;
      ++sums.contacts;
    }
    p.force[i] += fi;
    p.torque[i] += ti;
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) sums.virial(a, b) = w[a][b];
  return sums;
}

}  // namespace flowarrest
