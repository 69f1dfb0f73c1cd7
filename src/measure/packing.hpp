// Volume fraction, contact count, coordination number and rattlers (physics.md "Measurements").
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "measure/contact_network.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// phi = sum_i (pi/6) d_i^3 / V.
double volume_fraction(const Box& box, const Particles& particles);

struct Coordination {
  std::size_t particles = 0;                  // N
  std::size_t contacts = 0;                   // Nc: pairs with overlap > 0
  double z = 0.0;                             // 2 Nc / N
  int min_contacts = 0;                       // k of the rattler removal
  std::size_t rattlers = 0;                   // particles removed by the iterative rule
  double rattler_fraction = 0.0;              // rattlers / N
  std::size_t contacts_without_rattlers = 0;  // contacts between two remaining particles
  double z_without_rattlers = 0.0;            // 2 Nc' / (N - rattlers); 0 when nothing remains
};

// Rattlers: particles left with fewer than min_contacts contacts after repeatedly removing those
// with fewer than min_contacts contacts (removing one lowers its partners' counts, which can make
// them rattlers in turn; the rule cascades until every remaining particle has at least
// min_contacts contacts with remaining particles). The result does not depend on the order of
// removal. O(N + Nc). Returns one flag per particle (1: rattler). Throws InputError unless
// min_contacts >= 1 and every contact's particles are below particle_count.
std::vector<std::uint8_t> rattlers(const ContactNetwork& network, std::size_t particle_count,
                                   int min_contacts);

// Nc, z and the rattler statistics. The default k = 4 = d + 1 is the contact count a
// frictionless sphere needs for stability in 3D; frictional packings are often analysed with
// k = 2 as well, so it is a parameter.
Coordination coordination(const ContactNetwork& network, std::size_t particle_count,
                          int min_contacts = 4);

}  // namespace flowarrest
