#include "run/simulation.hpp"

#include <utility>

namespace flowarrest {

Simulation::Simulation(State state, const SimulationSpec& spec)
    : state_(std::move(state)), spec_(spec), neighbors_(spec.skin), integrator_(spec.dt) {}

void Simulation::setup() {
  rebuild_neighbors();
  compute_forces(/*update_history=*/false);
  ready_ = true;
}

void Simulation::step() {
  if (!ready_) setup();
  timers_.time(Phase::integrate, [&] { integrator_.first_half(state_.particles); });
  timers_.time(Phase::neighbor, [&] { update_neighbors(); });
  timers_.time(Phase::force, [&] { compute_forces(/*update_history=*/true); });
  timers_.time(Phase::integrate, [&] { integrator_.second_half(state_.particles); });
  ++state_.step;
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step();
}

void Simulation::deform(const Mat3& deformation) {
  const Vec3 origin = state_.box.origin();
  for (Vec3& r : state_.particles.position) r = origin + deformation * (r - origin);
  state_.box = Box(deformation * state_.box.h(), origin);
}

void Simulation::update_neighbors() {
  if (neighbors_.needs_rebuild(state_.box, state_.particles)) rebuild_neighbors();
}

void Simulation::rebuild_neighbors() {
  neighbors_.build(state_.box, state_.particles);
  history_.carry_over(neighbors_.previous_pairs(), neighbors_.pairs(), state_.particles);
}

void Simulation::compute_forces(bool update_history) {
  sums_ = compute_pair_forces(spec_.contact, state_.box, state_.particles, neighbors_.pairs(),
                              history_, update_history, spec_.dt);
}

}  // namespace flowarrest
