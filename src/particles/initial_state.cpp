#include "particles/initial_state.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

// Uniform double in [0, 1) from the top 53 bits: the same on every platform.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

void validate(const GasSpec& spec) {
  if (spec.n < 1) throw InputError("n", std::to_string(spec.n), "need at least one particle");
  if (!(spec.volume_fraction > 0.0 && spec.volume_fraction <= 0.35)) {
    throw InputError("volume_fraction", std::to_string(spec.volume_fraction),
                     "random insertion needs 0 < phi <= 0.35");
  }
  if (!(spec.diameter_min > 0.0 && spec.diameter_max >= spec.diameter_min)) {
    throw InputError("diameter_min/diameter_max",
                     std::to_string(spec.diameter_min) + "/" + std::to_string(spec.diameter_max),
                     "need 0 < diameter_min <= diameter_max");
  }
}

// Grid of cubic cells of side >= the largest diameter, for overlap checks during insertion.
class InsertionGrid {
 public:
  InsertionGrid(double length, double dmax)
      : length_(length),
        cells_(std::max(1, static_cast<int>(length / dmax))),
        bins_(cells_ * cells_ * cells_) {}

  int cell_of(double x) const {
    int c = static_cast<int>(x / length_ * cells_);
    return std::min(std::max(c, 0), cells_ - 1);
  }
  std::vector<std::size_t>& bin(int i, int j, int k) {
    auto wrap = [this](int c) { return ((c % cells_) + cells_) % cells_; };
    return bins_[(wrap(i) * cells_ + wrap(j)) * cells_ + wrap(k)];
  }
  int cells() const { return cells_; }

 private:
  double length_;
  int cells_;
  std::vector<std::vector<std::size_t>> bins_;
};

}  // namespace

InitialState random_gas(const GasSpec& spec) {
  validate(spec);
  std::mt19937_64 rng(spec.seed);

  std::vector<double> diameters(spec.n);
  double solid_volume = 0.0;
  constexpr double pi = 3.14159265358979323846;
  for (auto& d : diameters) {
    d = spec.diameter_min + (spec.diameter_max - spec.diameter_min) * uniform01(rng);
    solid_volume += pi / 6.0 * d * d * d;
  }
  const double length = std::cbrt(solid_volume / spec.volume_fraction);
  const Box box = Box::cube(length);
  InsertionGrid grid(length, spec.diameter_max);
  const bool small = grid.cells() < 3;

  Particles particles;
  particles.reserve(spec.n);
  constexpr int max_attempts = 100000;
  for (std::size_t i = 0; i < spec.n; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      // Drawn one by one, z first: the order in which a call's arguments are evaluated is the
      // compiler's choice (GCC takes them last first, Clang first first), and the same seed must
      // give the same gas with either. z first keeps the gases of the builds with GCC before.
      const double z = length * uniform01(rng);
      const double y = length * uniform01(rng);
      const double x = length * uniform01(rng);
      const Vec3 r(x, y, z);
      auto overlaps = [&](std::size_t j) {
        const double contact = 0.5 * (diameters[i] + particles.diameter[j]);
        return box.minimum_image(r - particles.position[j]).squaredNorm() < contact * contact;
      };
      bool clash = false;
      if (small) {
        for (std::size_t j = 0; j < particles.size() && !clash; ++j) clash = overlaps(j);
      } else {
        const int ci = grid.cell_of(r.x()), cj = grid.cell_of(r.y()), ck = grid.cell_of(r.z());
        for (int a = -1; a <= 1 && !clash; ++a)
          for (int b = -1; b <= 1 && !clash; ++b)
            for (int c = -1; c <= 1 && !clash; ++c)
              for (std::size_t j : grid.bin(ci + a, cj + b, ck + c)) {
                if (overlaps(j)) {
                  clash = true;
                  break;
                }
              }
      }
      if (clash) continue;
      const std::size_t index =
          particles.add(static_cast<std::int64_t>(i + 1), diameters[i], spec.density, r);
      grid.bin(grid.cell_of(r.x()), grid.cell_of(r.y()), grid.cell_of(r.z())).push_back(index);
      placed = true;
    }
    if (!placed) {
      throw SimulationError("random_gas: could not place sphere " + std::to_string(i + 1) +
                            " without overlap at volume fraction " +
                            std::to_string(spec.volume_fraction));
    }
  }
  return {box, std::move(particles)};
}

}  // namespace flowarrest
