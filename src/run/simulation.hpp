// One simulation: the state, the neighbour list shared by everything that needs pairs, the
// contact model and the integrator, and the step loop.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "box/box.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_models.hpp"
#include "contact/pair_forces.hpp"
#include "core/phase_timer.hpp"
#include "integrate/stress_controlled.hpp"
#include "integrate/velocity_verlet.hpp"
#include "neighbor/displacement_bounds.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct State {
  Box box;
  Particles particles;
  std::uint64_t step = 0;
};

struct SimulationSpec {
  // The contact model (contact/contact_models.hpp) and its parameters.
  ContactLaw contact_law = ContactLaw::hooke_history;
  SpringDashpotParameters contact;
  double dt = 0.02;
  double skin = 0.3;
  // The force loop tests the listed pairs closer than this gap, chosen again as displacements
  // require (neighbor/neighbor_list.hpp). A speed setting only: results do not depend on it.
  double candidate_gap = NeighborList::default_candidate_gap;
  // Particles are reordered in memory to follow space at the first neighbour-list build after
  // this many steps since the last reordering (0: never). Ids, and so all results up to
  // round-off in the order of force sums, are unaffected.
  std::uint64_t sort_interval = 1000;
  // The stress-controlled cell (integrate/stress_controlled.hpp); absent: the cell stays fixed
  // and the spheres move by velocity Verlet.
  std::optional<StressControlSpec> stress_control;
  // Contacts see the full relative velocity, peculiar plus the cell's affine flow L r_ij, so that
  // their dashpots (and tangential springs) resist the cell's deformation too (physics.md's
  // option). Off by default: LAMMPS' fix nph/sphere and the paper use the peculiar velocities
  // alone, and then nothing but the cell drag damps the cell's motion. No effect in a fixed cell.
  bool affine_contact_velocity = false;
  // Threads of the step's loops (OpenMP). Results are the same bit for bit for any number
  // (contact/threaded_forces.hpp).
  int threads = 1;
};

class Simulation {
 public:
  Simulation(State state, const SimulationSpec& spec);

  // Builds the neighbour list and computes the forces of the initial state without advancing the
  // tangential springs (as LAMMPS' setup does), so that step() can start its first half kick.
  void setup();
  void step();
  void run(std::uint64_t steps);

  // Deforms the cell by hand, H -> F H, carrying the spheres with it (r -> o + F (r - o)); the
  // velocities are left alone. F must keep H upper triangular. Used by compaction and tests.
  void deform(const Mat3& deformation);

  const State& state() const { return state_; }
  const SimulationSpec& spec() const { return spec_; }
  const NeighborList& neighbors() const { return neighbors_; }
  const ContactHistory& history() const { return history_; }
  const ContactSums& contact_sums() const { return sums_; }
  const PhaseTimers& timers() const { return timers_; }
  // The stress-controlled integrator, or nullptr in a fixed cell.
  const StressControlledIntegrator* stress_control() const {
    return cell_integrator_ ? &*cell_integrator_ : nullptr;
  }
  StressControlledIntegrator* stress_control() {
    return cell_integrator_ ? &*cell_integrator_ : nullptr;
  }
  // The velocity gradient the contacts see (spec.affine_contact_velocity), else nullptr.
  const Mat3* contact_velocity_gradient() const {
    return spec_.affine_contact_velocity && cell_integrator_ ? &cell_integrator_->cell_velocity()
                                                             : nullptr;
  }
  // Steps whose staleness check measured the displacements (in the drift or in a pass of its
  // own); the others were decided by bounds (neighbor/displacement_bounds.hpp).
  std::uint64_t displacement_measurements() const { return displacement_measurements_; }
  // Cell flips done so far (stress-controlled cell only).
  std::uint64_t flips() const { return flips_; }
  // Kinetic (translation and rotation) plus contact energy, plus the cell's energy when the cell
  // is stress controlled: the conserved quantity of undamped dynamics.
  double conserved_quantity() const;

  // Everything besides the State and the spec that the run's future depends on, for checkpoints
  // (run/checkpoint.hpp): the neighbour list as built, the tangential springs (one per listed
  // pair), the force sums of the last step (the next cell kick uses their virial), the sort
  // schedule, the flips and the cell integrator's state. A Simulation made from the same State
  // and spec and given restore(internals()) continues bitwise as the original would have.
  struct Internals {
    NeighborList::Snapshot neighbors;
    std::vector<Vec3> springs;
    ContactSums sums;
    std::uint64_t last_sort_step = 0;
    bool sorted_once = false;
    std::uint64_t flips = 0;
    std::optional<StressControlledIntegrator::Snapshot> cell;
  };
  // Throws SimulationError before setup().
  Internals internals() const;
  // In place of setup(). Throws InputError when the internals do not fit the state (particle
  // count, one spring per listed pair) or the spec (a cell state exactly when stress-controlled).
  void restore(Internals internals);

 private:
  void first_half();
  // The second half of the step in two parts: the kicks of the spheres, chunk by chunk, which
  // the force loop runs (valid until the particles' arrays are resized or reordered); then the
  // cell's kick.
  ChunkWork second_half_kicks();
  void finish_second_half();
  void update_neighbors();
  void flip_cell();
  void rebuild_neighbors();
  // `after_forces`: as compute_pair_forces()'s.
  void compute_forces(bool update_history, const ChunkWork* after_forces = nullptr);
  // The threads of the loops over the spheres follow the force loop's: while the list is one
  // block (a dilute gas; N ~ 1000), the force loop runs on one thread and so does everything
  // else, since the passes over the spheres then cost more on two threads than on one (each
  // core would read what the other wrote: docs/performance.md). Every loop gives the same
  // results on any number of threads, so this changes no number.
  void follow_the_force_loop_threads();

  State state_;
  SimulationSpec spec_;
  // The contacts' tangential springs start at zero, as after LAMMPS' read_data.
  ContactHistory history_;
  NeighborList neighbors_;
  VelocityVerlet integrator_;
  std::optional<StressControlledIntegrator> cell_integrator_;
  ContactSums sums_;
  ThreadedForces threaded_forces_;
  PhaseTimers timers_;
  bool ready_ = false;
  std::uint64_t last_sort_step_ = 0;
  bool sorted_once_ = false;
  std::uint64_t flips_ = 0;
  // What the last first_half()'s drift measured for the staleness check, and what it measured
  // (per chunk of spheres): the largest squared displacements and speeds, and the drift's step.
  DriftMeasure drift_measure_ = DriftMeasure::nothing;
  std::vector<std::array<double, 2>> probed_max_;
  std::vector<double> probed_speed_;
  // Bounds on the displacements between measurements (neighbor/displacement_bounds.hpp).
  DisplacementBounds bounds_;
  std::uint64_t displacement_measurements_ = 0;
};

}  // namespace flowarrest
