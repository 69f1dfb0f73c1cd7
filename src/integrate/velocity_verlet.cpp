#include "integrate/velocity_verlet.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

VelocityVerlet::VelocityVerlet(double dt) : dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw InputError("dt", std::to_string(dt), "must be positive and finite");
  }
}

void VelocityVerlet::first_half(Particles& p) const {
  const double half = 0.5 * dt_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] += (half / p.mass[i]) * p.force[i];
    p.position[i] += dt_ * p.velocity[i];
    p.omega[i] += (half / p.inertia[i]) * p.torque[i];
  }
}

void VelocityVerlet::second_half(Particles& p) const {
  const double half = 0.5 * dt_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] += (half / p.mass[i]) * p.force[i];
    p.omega[i] += (half / p.inertia[i]) * p.torque[i];
  }
}

}  // namespace flowarrest
