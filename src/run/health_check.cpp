#include "run/health_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace flowarrest {

std::optional<std::string> health_problem(const State& s, const SimulationSpec& spec,
                                          const ContactNetwork& network, double initial_volume,
                                          const HealthLimits& limits) {
  const Mat3& h = s.box.h();
  if (!h.allFinite()) return fmt::format("the cell is not finite (step {})", s.step);
  const double volume = s.box.volume();
  if (!(volume > initial_volume / limits.max_volume_factor &&
        volume < initial_volume * limits.max_volume_factor)) {
    return fmt::format("the cell's volume is {:.6g}, {:.3g} times the initial {:.6g} (step {})",
                       volume, volume / initial_volume, initial_volume, s.step);
  }
  const Particles& p = s.particles;
  const double max_speed = limits.max_step_fraction_of_skin * spec.skin / spec.dt;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() || !p.omega[i].allFinite()) {
      return fmt::format("sphere {} has a non-finite position, velocity or spin (step {})", p.id[i],
                         s.step);
    }
    const double speed = p.velocity[i].norm();
    if (speed > max_speed) {
      return fmt::format(
          "sphere {} moves {:.3g} d per step, more than {} of the skin {} (step {}): the time "
          "step is too large for the forces (integration.dt, contact.kn)",
          p.id[i], speed * spec.dt, limits.max_step_fraction_of_skin, spec.skin, s.step);
    }
  }
  for (std::size_t c = 0; c < network.size(); ++c) {
    const std::uint32_t i = network.i[c], j = network.j[c];
    const double overlap = p.radius[i] + p.radius[j] - network.branch[c].norm();
    const double smaller = std::min(p.diameter[i], p.diameter[j]);
    if (overlap > limits.max_overlap_fraction * smaller) {
      return fmt::format(
          "spheres {} and {} overlap by {:.3g} d, more than {} of the smaller "
          "diameter (step {})",
          p.id[i], p.id[j], overlap, limits.max_overlap_fraction, s.step);
    }
  }
  return std::nullopt;
}

}  // namespace flowarrest
