// Dense packings made by compressing a random gas affinely in a fixed-shape cell, then letting it
// relax: the stored dense states of the benchmark and of the LAMMPS comparisons come from here.
#pragma once

#include <cstdint>

#include "measure/packing.hpp"
#include "particles/initial_state.hpp"
#include "run/simulation.hpp"

namespace flowarrest {

struct CompactionSpec {
  double target_volume_fraction = 0.6;
  double strain_rate = 1e-3;  // rate of the isotropic linear compression, 1/tau0
  std::uint64_t relax_steps = 2000;
};

// Compresses the state isotropically at the given rate until the target volume fraction, then
// runs relax_steps steps in the fixed cell. Returns the positions and velocities; the contacts'
// tangential springs are not part of a State and restart at zero in the next Simulation.
State compact(State state, const SimulationSpec& spec, const CompactionSpec& compaction);

}  // namespace flowarrest
