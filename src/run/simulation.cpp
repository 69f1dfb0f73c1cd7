#include "run/simulation.hpp"

#include <utility>
#include <vector>

#include "particles/spatial_sort.hpp"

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
  std::vector<std::uint32_t> new_index_of_old;
  const bool sort_due = spec_.sort_interval > 0 &&
                        (!sorted_once_ || state_.step - last_sort_step_ >= spec_.sort_interval);
  if (sort_due) {
    const auto order =
        spatial_order(state_.box, state_.particles, 0.5 * (state_.particles.max_diameter() + spec_.skin));
    state_.particles.permute(order);
    new_index_of_old = inverse_permutation(order);
    last_sort_step_ = state_.step;
    sorted_once_ = true;
  }
  neighbors_.build(state_.box, state_.particles);
  history_.carry_over(neighbors_.previous_pairs(), neighbors_.pairs(), new_index_of_old);
}

void Simulation::compute_forces(bool update_history) {
  sums_ = compute_pair_forces(spec_.contact, state_.box, state_.particles, neighbors_.pairs(),
                              history_, update_history, spec_.dt);
}

}  // namespace flowarrest
