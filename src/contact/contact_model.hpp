// The contract between a contact model and the engine. A model is a small value holding its
// parameters, with
//   ContactForce evaluate(const ContactGeometry& g, Vec3& xi, bool update_history, double dt)
// which the force loop (contact/pair_forces.hpp, a template: no virtual call per pair) and the
// contact network (measure/contact_network.hpp) call for every touching pair. What a model may
// rely on, and must keep to:
// - inputs: the pair's geometry as ContactGeometry holds it (separation r_ij, its length and
//   the unit normal along it, both radii, the reduced mass, the relative velocity v_i - v_j, the
//   spins' sum R_i omega_i + R_j omega_j); the force loop gathers exactly these for every model;
// - contact test: the spheres overlap, r < R_i + R_j (contact/contact_geometry.hpp), for every
//   model, so that the vectorised selection tests pairs without the model;
// - history: what the model keeps per listed pair between steps, declared as M::History (below:
//   its value type, how to tell an empty one, what becomes of it when the pair's order flips).
//   The engine stores one per listed pair, zero for a new pair, erases it when the pair is
//   apart, applies the declared flip at neighbour rebuilds (contact/contact_history.hpp) and
//   keeps it in checkpoints; with update_history false it is read but not advanced (LAMMPS'
//   setup evaluation);
// - results: the force on i (the force on j is its negative), the torques on i and on j as the
//   radii times one vector, the normal force's magnitude, and the pair's elastic energy.
// The engine's storage knows one history, TangentialSpring (ContactHistory::Declared); the
// concept refuses a model that declares another, so that a model with, say, a rolling spring
// fails to compile here rather than running with a history it does not have. Such a model
// needs ContactHistory, the lanes of contact/contact_batch.hpp and the checkpoint's springs
// extended to its declaration.
#pragma once

#include <concepts>

#include "contact/contact_geometry.hpp"
#include "core/types.hpp"

namespace flowarrest {

// The tangential spring xi of a contact: the displacement of i relative to j, so that when the
// pair is listed as (j, i) after having been (i, j) it becomes -xi.
struct TangentialSpring {
  using Value = Vec3;
  static Value flipped(const Value& xi) { return -xi; }
  static bool empty(const Value& xi) { return xi.x() == 0.0 && xi.y() == 0.0 && xi.z() == 0.0; }
};

// The history the engine stores for every listed pair.
using StoredHistory = TangentialSpring;

struct ContactForce {
  Vec3 force_on_i;  // F_n + F_t; the force on j is its negative
  // The torques on i and on j are R_i and R_j times this: the tangential force acts at the
  // contact point, -R n from each centre's side (T_i = -R_i n x F_t). (A model with torques of
  // its own, rolling resistance say, would need both torques here and in the batch's lanes.)
  Vec3 torque_per_radius;
  double normal_magnitude;  // the normal force along n (negative when damping pulls)
  double elastic_energy;    // after the history update
};

template <class M>
concept ContactModel = std::copyable<M> && std::same_as<typename M::History, StoredHistory> &&
    requires(const M m, const ContactGeometry& g, typename M::History::Value& xi, bool u,
             double dt) {
  { m.evaluate(g, xi, u, dt) } -> std::same_as<ContactForce>;
};

}  // namespace flowarrest
