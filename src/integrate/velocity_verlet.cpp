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

// Raw pointers and locals, and no alias checks (the arrays are distinct): the loops vectorise.
void VelocityVerlet::first_half(Particles& p) const {
  const double dt = dt_, half = 0.5 * dt_;
  Vec3* const velocity = p.velocity.data();
  Vec3* const position = p.position.data();
  Vec3* const omega = p.omega.data();
  const Vec3* const force = p.force.data();
  const Vec3* const torque = p.torque.data();
  const double* const mass = p.mass.data();
  const double* const inertia = p.inertia.data();
#pragma GCC ivdep
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = velocity[i] + (half / mass[i]) * force[i];
    velocity[i] = v;
    position[i] += dt * v;
    omega[i] += (half / inertia[i]) * torque[i];
  }
}

void VelocityVerlet::second_half(Particles& p) const {
  const double half = 0.5 * dt_;
  Vec3* const velocity = p.velocity.data();
  Vec3* const omega = p.omega.data();
  const Vec3* const force = p.force.data();
  const Vec3* const torque = p.torque.data();
  const double* const mass = p.mass.data();
  const double* const inertia = p.inertia.data();
#pragma GCC ivdep
  for (std::size_t i = 0; i < p.size(); ++i) {
    velocity[i] += (half / mass[i]) * force[i];
    omega[i] += (half / inertia[i]) * torque[i];
  }
}

}  // namespace flowarrest
