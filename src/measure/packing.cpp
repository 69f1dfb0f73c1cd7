#include "measure/packing.hpp"

#include <string>

#include "core/errors.hpp"

namespace flowarrest {

double volume_fraction(const Box& box, const Particles& particles) {
  constexpr double pi = 3.14159265358979323846;
  double solid = 0.0;
  for (double d : particles.diameter) solid += pi / 6.0 * d * d * d;
  return solid / box.volume();
}

std::vector<std::uint8_t> rattlers(const ContactNetwork& network, std::size_t particle_count,
                                   int min_contacts) {
  if (min_contacts < 1) {
    throw InputError("min_contacts", std::to_string(min_contacts), "must be at least 1");
  }
  const std::size_t n = particle_count;
  const std::size_t nc = network.size();
  // Contacts per particle, then the adjacency in compressed rows (each contact twice).
  std::vector<std::uint32_t> count(n, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    if (network.i[c] >= n || network.j[c] >= n) {
      throw InputError("contact " + std::to_string(c),
                       std::to_string(network.i[c]) + "-" + std::to_string(network.j[c]),
                       "particle index not below the particle count " + std::to_string(n));
    }
    ++count[network.i[c]];
    ++count[network.j[c]];
  }
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::size_t a = 0; a < n; ++a) start[a + 1] = start[a] + count[a];
  std::vector<std::uint32_t> partner(2 * nc);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < nc; ++c) {
      partner[fill[network.i[c]]++] = network.j[c];
      partner[fill[network.j[c]]++] = network.i[c];
    }
  }

  // Removal by a work list: a particle enters it once, when its count first drops below k.
  const auto k = static_cast<std::uint32_t>(min_contacts);
  std::vector<std::uint8_t> removed(n, 0);
  std::vector<std::uint32_t> work;
  work.reserve(n);
  for (std::size_t a = 0; a < n; ++a) {
    if (count[a] < k) {
      removed[a] = 1;
      work.push_back(static_cast<std::uint32_t>(a));
    }
  }
  while (!work.empty()) {
    const std::uint32_t a = work.back();
    work.pop_back();
    for (std::uint32_t s = start[a]; s < start[a + 1]; ++s) {
      const std::uint32_t b = partner[s];
      if (removed[b]) continue;
      if (--count[b] < k) {
        removed[b] = 1;
        work.push_back(b);
      }
    }
  }
  return removed;
}

Coordination coordination(const ContactNetwork& network, std::size_t particle_count,
                          int min_contacts) {
  Coordination c;
  c.particles = particle_count;
  c.contacts = network.size();
  c.min_contacts = min_contacts;
  c.z = particle_count > 0 ? 2.0 * static_cast<double>(c.contacts) / particle_count : 0.0;

  const std::vector<std::uint8_t> removed = rattlers(network, particle_count, min_contacts);
  for (std::uint8_t r : removed) c.rattlers += r;
  for (std::size_t k = 0; k < network.size(); ++k) {
    if (!removed[network.i[k]] && !removed[network.j[k]]) ++c.contacts_without_rattlers;
  }
  c.rattler_fraction = particle_count > 0 ? static_cast<double>(c.rattlers) / particle_count : 0.0;
  const std::size_t remaining = particle_count - c.rattlers;
  c.z_without_rattlers =
      remaining > 0 ? 2.0 * static_cast<double>(c.contacts_without_rattlers) / remaining : 0.0;
  return c;
}

}  // namespace flowarrest
