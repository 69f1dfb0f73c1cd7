#include "measure/energy.hpp"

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

}  // namespace flowarrest
