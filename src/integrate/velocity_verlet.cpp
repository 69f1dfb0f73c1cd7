#include "integrate/velocity_verlet.hpp"

#include <cmath>
#include <string>

#include "core/chunks.hpp"
#include "core/errors.hpp"

namespace flowarrest {

VelocityVerlet::VelocityVerlet(double dt) : dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw InputError("dt", std::to_string(dt), "must be positive and finite");
  }
}

// Locals and IntegrationArrays, so that the loops vectorise (particles/particles.hpp).
void VelocityVerlet::first_half(Particles& p) const {
  const double dt = dt_, half = 0.5 * dt_;
  const IntegrationArrays a(p);
  for_each_chunk(a.size, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
#pragma GCC ivdep
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 v = a.velocity[i] + (half / a.mass[i]) * a.force[i];
      a.velocity[i] = v;
      a.position[i] += dt * v;
      a.omega[i] += (half / a.inertia[i]) * a.torque[i];
    }
  });
}

void VelocityVerlet::second_half(Particles& p) const {
  const double half = 0.5 * dt_;
  const IntegrationArrays a(p);
  for_each_chunk(a.size, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
#pragma GCC ivdep
    for (std::size_t i = begin; i < end; ++i) {
      a.velocity[i] += (half / a.mass[i]) * a.force[i];
      a.omega[i] += (half / a.inertia[i]) * a.torque[i];
    }
  });
}

}  // namespace flowarrest
