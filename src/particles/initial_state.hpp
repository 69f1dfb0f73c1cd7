// Starting states: a dilute random gas at rest (physics.md "Initial state").
#pragma once

#include <cstdint>

#include "box/box.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct GasSpec {
  std::size_t n = 1000;
  double volume_fraction = 0.05;
  double diameter_min = 0.95;
  double diameter_max = 1.05;
  double density = unit_mass_density;
  std::uint64_t seed = 1;
};

struct InitialState {
  Box box;
  Particles particles;
};

// N spheres at random non-overlapping positions in a cube at the requested volume fraction,
// at rest. Diameters are uniform in [diameter_min, diameter_max]. The same spec gives the same
// state on every platform (the random numbers are drawn without std distributions, whose
// algorithms differ between standard libraries). Throws InputError for bad fields and
// SimulationError if the spheres cannot be placed (volume fraction too high for insertion).
InitialState random_gas(const GasSpec& spec);

}  // namespace flowarrest
