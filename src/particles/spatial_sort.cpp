#include "particles/spatial_sort.hpp"

#include <algorithm>
#include <cmath>

namespace flowarrest {

std::vector<std::uint32_t> spatial_order(const Box& box, const Particles& particles,
                                         double bin_size) {
  const Vec3 widths = box.perpendicular_widths();
  int bins[3];
  for (int k = 0; k < 3; ++k) {
    bins[k] = std::clamp(static_cast<int>(widths[k] / bin_size), 1, 1024);
  }
  const std::size_t n = particles.size();
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 s = box.fractional(particles.position[i]);
    std::uint64_t cell = 0;
    for (int k = 0; k < 3; ++k) {
      const double f = s[k] - std::floor(s[k]);
      cell = cell * static_cast<std::uint64_t>(bins[k]) +
             static_cast<std::uint64_t>(std::min(static_cast<int>(f * bins[k]), bins[k] - 1));
    }
    key[i] = cell;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&key](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  return order;
}

std::vector<std::uint32_t> inverse_permutation(const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> inverse(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) inverse[order[k]] = static_cast<std::uint32_t>(k);
  return inverse;
}

}  // namespace flowarrest
