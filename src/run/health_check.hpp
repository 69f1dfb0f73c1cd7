// Cheap checks that a run has not gone numerically wrong, made at every time-series row (O(N),
// against a row's measurement of O(N) as well): a run that blows up must stop as `failed` with
// the reason, never be written up as physics (docs/reliability.md).
#pragma once

#include <optional>
#include <string>

#include "measure/contact_network.hpp"
#include "run/simulation.hpp"

namespace flowarrest {

struct HealthLimits {
  // A sphere may move at most this fraction of the neighbour-list skin in one step: beyond it the
  // list (rebuilt when displacements reach half the skin) can miss a contact within one step.
  double max_step_fraction_of_skin = 0.5;
  // Overlaps beyond this fraction of the smaller diameter: the linear spring model has broken
  // down (a dense packing at p_a = 1e-4 overlaps by ~1e-4 d).
  double max_overlap_fraction = 0.25;
  // The cell's volume may change by at most this factor either way from the start (the paper's
  // compaction from phi = 0.05 to 0.64 is a factor 13).
  double max_volume_factor = 1e3;
};

// The first problem found, in words naming the quantity, the value and the sphere's id, or
// nullopt for a healthy state.
std::optional<std::string> health_problem(const State& state, const SimulationSpec& spec,
                                          const ContactNetwork& network, double initial_volume,
                                          const HealthLimits& limits = {});

}  // namespace flowarrest
