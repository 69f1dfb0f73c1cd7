#include "measure/measurements.hpp"

#include "measure/stress.hpp"

namespace flowarrest {

Measurements measure(const ContactNetwork& network, const Box& box, const Particles& particles,
                     const MeasureOptions& options) {
  Measurements m;
  m.volume_fraction = volume_fraction(box, particles);
  m.coordination = coordination(network, particles.size(), options.rattler_min_contacts);
  m.contact_stress = contact_stress(network, box);
  m.stress = stress_invariants(m.contact_stress);
  m.kinetic_stress = kinetic_stress(particles, box);
  m.kinetic_pressure = m.kinetic_stress.trace() / 3.0;
  m.total_stress = stress_invariants(m.contact_stress + m.kinetic_stress);
  m.fabric = fabric(network, m.stress, options.fabric);
  m.stress_force_fabric = stress_force_fabric(m.fabric, m.stress);
  return m;
}

}  // namespace flowarrest
