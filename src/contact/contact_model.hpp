// The contract between a contact model and the engine. A model is a small value holding its
// parameters, with
//   ContactForce evaluate(const ContactGeometry& g, Vec3& xi, bool update_history, double dt)
// which the force loop (contact/pair_forces.hpp, a template: no virtual call per pair) and the
// contact network (measure/contact_network.hpp) call for every touching pair. What a model may
// rely on, and must keep to:
// - inputs: the pair's geometry as ContactGeometry holds it (separation r_ij and its square,
//   both radii, the reduced mass, the relative velocity v_i - v_j, the spins' sum
//   R_i omega_i + R_j omega_j); the force loop gathers exactly these for every model;
// - contact test: the spheres overlap, r < R_i + R_j (contact/contact_geometry.hpp), for every
//   model, so that the vectorised selection tests pairs without the model;
// - history: one 3-vector per listed pair (the tangential spring xi), zero for a new pair,
//   erased (zeroed) when the pair is apart, negated when the pair's order flips at a neighbour
//   rebuild (contact/contact_history.hpp), kept in checkpoints; with update_history false it is
//   read but not advanced (LAMMPS' setup evaluation);
// - results: the force on i (the force on j is its negative), the torques on i and on j, the
//   normal force's magnitude, and the pair's elastic energy.
// A model whose history is not one spring vector (rolling resistance, say) needs the lanes of
// contact/contact_batch.hpp, the history and the checkpoint extended: they are shaped by this
// contract.
#pragma once

#include <concepts>

#include "contact/contact_geometry.hpp"
#include "core/types.hpp"

namespace flowarrest {

struct ContactForce {
  Vec3 force_on_i;  // F_n + F_t; the force on j is its negative
  Vec3 torque_i;
  Vec3 torque_j;
  double normal_magnitude;  // the normal force along n (negative when damping pulls)
  double elastic_energy;    // after the history update
};

template <class M>
concept ContactModel = std::copyable<M> &&
    requires(const M m, const ContactGeometry& g, Vec3& xi, bool u, double dt) {
  { m.evaluate(g, xi, u, dt) } -> std::same_as<ContactForce>;
};

}  // namespace flowarrest
