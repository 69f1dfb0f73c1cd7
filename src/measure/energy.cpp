#include "measure/energy.hpp"

#include <cmath>

namespace flowarrest {

double translational_kinetic_energy(const Particles& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.mass[i] * p.velocity[i].squaredNorm();
  return 0.5 * sum;
}

double rotational_kinetic_energy(const Particles& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.inertia[i] * p.omega[i].squaredNorm();
  return 0.5 * sum;
}

double elastic_energy(double kn, double kt, const Box& box, const Particles& p,
                      const PairList& list, const ContactHistory& history) {
  const auto shifts = image_shifts(box);
  double sum = 0.0;
  for (std::size_t i = 0; i < list.rows(); ++i) {
    for (std::uint32_t s = list.row_start[i]; s < list.row_start[i + 1]; ++s) {
      const std::uint32_t j = list.partner[s];
      const double r = (p.position[i] - p.position[j] - shifts[list.image[s]]).norm();
      const double overlap = p.radius[i] + p.radius[j] - r;
      if (overlap <= 0.0) continue;
      sum += 0.5 * kn * overlap * overlap + 0.5 * kt * history.slots()[s].squaredNorm();
    }
  }
  return sum;
}

}  // namespace flowarrest
