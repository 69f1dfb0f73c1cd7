#include "run/compaction.hpp"

#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

State compact(State state, const SimulationSpec& spec, const CompactionSpec& compaction) {
  if (!(compaction.strain_rate > 0.0 && compaction.strain_rate * spec.dt < 0.01)) {
    throw InputError("strain_rate", std::to_string(compaction.strain_rate),
                     "must be positive and small against 1/dt");
  }
  if (!(compaction.target_volume_fraction > volume_fraction(state.box, state.particles) &&
        compaction.target_volume_fraction < 0.8)) {
    throw InputError("target_volume_fraction", std::to_string(compaction.target_volume_fraction),
                     "must exceed the current volume fraction and be below 0.8");
  }
  Simulation sim(std::move(state), spec);
  sim.setup();
  const Mat3 shrink = Mat3::Identity() * (1.0 - compaction.strain_rate * spec.dt);
  while (volume_fraction(sim.state().box, sim.state().particles) <
         compaction.target_volume_fraction) {
    sim.deform(shrink);
    sim.step();
  }
  sim.run(compaction.relax_steps);
  return sim.state();
}

}  // namespace flowarrest
