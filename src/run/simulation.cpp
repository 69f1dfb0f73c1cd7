#include "run/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/chunks.hpp"
#include "core/errors.hpp"
#include "measure/energy.hpp"
#include "particles/spatial_sort.hpp"

namespace flowarrest {

Simulation::Simulation(State state, const SimulationSpec& spec)
    : state_(std::move(state)),
      spec_(spec),
      neighbors_(spec.skin, spec.candidate_gap),
      integrator_(spec.dt),
      threaded_forces_(spec.threads) {
  if (spec_.threads < 1) {
    throw InputError("threads", std::to_string(spec_.threads), "must be at least 1");
  }
  if (spec_.stress_control) cell_integrator_.emplace(*spec_.stress_control, spec_.dt);
}

void Simulation::setup() {
  rebuild_neighbors();
  compute_forces(/*update_history=*/false);
  if (cell_integrator_) cell_integrator_->setup(state_.box, state_.particles, sums_.virial);
  ready_ = true;
}

void Simulation::step() {
  if (!ready_) setup();
  timers_.time(Phase::integrate, [&] { first_half(); });
  timers_.time(Phase::neighbor, [&] { update_neighbors(); });
  // The second half-kick of each chunk of spheres runs in the force loop, as soon as the chunk's
  // forces are final (contact/pair_forces.hpp), and is timed with it.
  timers_.time(Phase::force, [&] {
    const ChunkWork kicks = second_half_kicks();
    compute_forces(/*update_history=*/true, &kicks);
  });
  timers_.time(Phase::integrate, [&] { finish_second_half(); });
  ++state_.step;
}

void Simulation::first_half() {
  // The drift measures what decides the list's and the candidates' staleness
  // (neighbor/displacement_probe.hpp), when there is a list to measure it from: the
  // displacements themselves, or only its largest speed while the bounds it gives
  // (neighbor/displacement_bounds.hpp) are likely to prove both fresh, guessing that this drift's
  // step is at most twice the last one's (a wrong guess costs a pass over the spheres).
  const std::size_t n = state_.particles.size();
  drift_measure_ = DriftMeasure::nothing;
  DisplacementProbe probe;
  if (neighbors_.has_references(n)) {
    const double guess = 2.0 * bounds_.last_step();
    const bool likely_fresh =
        bounds_.known() &&
        neighbors_.surely_fresh(state_.box, bounds_.list() + guess, bounds_.candidates() + guess);
    drift_measure_ = likely_fresh ? DriftMeasure::speeds : DriftMeasure::displacements;
    probe = neighbors_.probe(probed_max_);
    if (likely_fresh) probe.built = probe.chosen = nullptr;
    probed_speed_.assign(std::max<std::size_t>(1, chunk_count(n)), 0.0);
    probe.chunk_speed = &probed_speed_;
  }
  const DisplacementProbe* const given = drift_measure_ == DriftMeasure::nothing ? nullptr : &probe;
  const Box before = state_.box;
  if (cell_integrator_) {
    cell_integrator_->first_half(state_.box, state_.particles, sums_.virial, given);
  } else {
    integrator_.first_half(state_.box, state_.particles, given);
  }
  if (drift_measure_ == DriftMeasure::nothing) return;
  const double max_speed = std::sqrt(*std::max_element(probed_speed_.begin(), probed_speed_.end()));
  const double stretch = cell_integrator_ ? cell_integrator_->drift_stretch() : 1.0;
  // Also after a drift that measured: its step guesses the next one's, and the measurement
  // replaces the bounds.
  bounds_.drifted(before, state_.box, stretch, spec_.dt, max_speed);
}

ChunkWork Simulation::second_half_kicks() {
  return cell_integrator_ ? cell_integrator_->second_half_kicks(state_.particles)
                          : integrator_.second_half_kicks(state_.particles);
}

void Simulation::finish_second_half() {
  if (cell_integrator_) cell_integrator_->finish_second_half(state_.box, sums_.virial);
}

double Simulation::conserved_quantity() const {
  const Particles& p = state_.particles;
  if (cell_integrator_)
    return cell_integrator_->conserved_quantity(state_.box, p, sums_.elastic_energy);
  return translational_kinetic_energy(p) + rotational_kinetic_energy(p) + sums_.elastic_energy;
}

Simulation::Internals Simulation::internals() const {
  if (!ready_) throw SimulationError("simulation: internals() before setup()");
  Internals in;
  in.neighbors = neighbors_.snapshot();
  in.springs = history_.slots();
  in.sums = sums_;
  in.last_sort_step = last_sort_step_;
  in.sorted_once = sorted_once_;
  in.flips = flips_;
  if (cell_integrator_) in.cell = cell_integrator_->snapshot();
  return in;
}

void Simulation::restore(Internals in) {
  const std::size_t n = state_.particles.size();
  const std::size_t rows = in.neighbors.list.rows();
  if (rows != n || in.neighbors.built_positions.size() != n) {
    throw InputError("neighbor list", std::to_string(rows) + " rows",
                     "does not fit the " + std::to_string(n) + " particles");
  }
  if (in.springs.size() != in.neighbors.list.pairs()) {
    throw InputError(
        "contact springs", std::to_string(in.springs.size()),
        "need one per listed pair (" + std::to_string(in.neighbors.list.pairs()) + ")");
  }
  if (in.cell.has_value() != cell_integrator_.has_value()) {
    throw InputError("cell state", in.cell ? "present" : "absent",
                     cell_integrator_ ? "the stress-controlled cell needs its state"
                                      : "the cell is fixed in this simulation");
  }
  neighbors_.restore(std::move(in.neighbors), state_.box, state_.particles);
  bounds_.forget();
  follow_the_force_loop_threads();
  history_.slots() = std::move(in.springs);
  history_.erase_non_candidates(neighbors_.candidates());
  sums_ = in.sums;
  last_sort_step_ = in.last_sort_step;
  sorted_once_ = in.sorted_once;
  flips_ = in.flips;
  if (cell_integrator_) {
    cell_integrator_->restore(*in.cell);
    cell_integrator_->refresh_kinetic_tensor(state_.particles);
  }
  ready_ = true;
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) step();
}

void Simulation::deform(const Mat3& deformation) {
  const Vec3 origin = state_.box.origin();
  for (Vec3& r : state_.particles.position) r = origin + deformation * (r - origin);
  bounds_.forget();
  state_.box = Box(deformation * state_.box.h(), origin);
}

void Simulation::update_neighbors() {
  NeighborList::Staleness stale;
  if (drift_measure_ == DriftMeasure::nothing) {
    stale = neighbors_.staleness(state_.box, state_.particles, integrator_.threads());
    ++displacement_measurements_;
  } else if (drift_measure_ == DriftMeasure::displacements ||
             !neighbors_.surely_fresh(state_.box, bounds_.list(), bounds_.candidates())) {
    // Measured in the drift, or now in a pass of their own: the bounds could not tell.
    if (drift_measure_ == DriftMeasure::speeds) {
      neighbors_.displacement_maxima(state_.box, state_.particles, integrator_.threads(),
                                     probed_max_);
    }
    stale = neighbors_.staleness_from(state_.box, probed_max_);
    const std::array<double, 2> measured = NeighborList::largest_of_chunks(probed_max_);
    bounds_.measured(measured[0], measured[1]);
    ++displacement_measurements_;
  }
  drift_measure_ = DriftMeasure::nothing;
  if (stale.list) {
    flip_cell();
    rebuild_neighbors();
  } else if (stale.candidates) {
    neighbors_.choose_candidates(state_.box, state_.particles, integrator_.threads());
    history_.erase_non_candidates(neighbors_.candidates(), integrator_.threads());
    bounds_.chosen();
  }
}

// As LAMMPS (FixNH::pre_exchange), only when the list is rebuilt anyway: the list's image codes
// refer to the cell of its build. Positions keep their Cartesian values; the build that follows
// wraps them into the new cell.
void Simulation::flip_cell() {
  if (!cell_integrator_) return;
  const std::optional<CellFlip> flip = state_.box.flipped(cell_integrator_->spec().flip_tilt);
  if (!flip) return;
  for (IVec3& n : state_.particles.image) n = flip->image_map * n;
  state_.box = flip->box;
  cell_integrator_->on_flip(*flip);
  ++flips_;
}

void Simulation::rebuild_neighbors() {
  std::vector<std::uint32_t> new_index_of_old;
  const bool sort_due = spec_.sort_interval > 0 &&
                        (!sorted_once_ || state_.step - last_sort_step_ >= spec_.sort_interval);
  if (sort_due) {
    const auto order = spatial_order(state_.box, state_.particles,
                                     0.5 * (state_.particles.max_diameter() + spec_.skin));
    state_.particles.permute(order);
    new_index_of_old = inverse_permutation(order);
    last_sort_step_ = state_.step;
    sorted_once_ = true;
  }
  neighbors_.build(state_.box, state_.particles);
  bounds_.built();
  history_.carry_over(neighbors_.previous_pairs(), neighbors_.pairs(), new_index_of_old);
  history_.erase_non_candidates(neighbors_.candidates());
  follow_the_force_loop_threads();  // only a new list changes the pairs' count
}

void Simulation::follow_the_force_loop_threads() {
  const int threads = force_loop_is_split(neighbors_.pairs().pairs()) ? spec_.threads : 1;
  integrator_.set_threads(threads);
  if (cell_integrator_) cell_integrator_->set_threads(threads);
}

void Simulation::compute_forces(bool update_history, const ChunkWork* after_forces) {
  sums_ = with_contact_model(spec_.contact_law, spec_.contact, [&](const auto& model) {
    return compute_pair_forces(model, state_.box, state_.particles, neighbors_.pairs(),
                               neighbors_.candidates(), history_, update_history, spec_.dt,
                               contact_velocity_gradient(), &threaded_forces_, after_forces);
  });
}

}  // namespace flowarrest
