// The contact network: one entry per touching pair, with its geometry and its force, as a
// structure of arrays. Every contact measurement (coordination, rattlers, contact stress, fabric)
// is a pure function of this view.
//
// For a contact between spheres i and j (physics.md "Measurements"):
//   branch r_ij = r_i - r_j (nearest image), unit normal n = r_ij / |r_ij| (from j to i),
//   F the force on i from j, normal force f^n = F . n, tangential force f^t = F - f^n n.
//
// From a state, the network re-evaluates the contact model on a copy of each tangential spring
// with the history update off, as LAMMPS' compute fabric recalculates pair forces through
// Pair::single(): the state and the stored springs are not touched, and the forces are those of
// the current positions, velocities and springs. After a step they differ from the forces the
// step used only in the damping terms (the step's second half kick has changed the velocities).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "box/box.hpp"
#include "contact/contact_geometry.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_model.hpp"
#include "core/errors.hpp"
#include "core/types.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// A contact given by hand (synthetic tests, other programs' output).
struct PlainContact {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  Vec3 branch = Vec3::Zero();      // r_i - r_j
  Vec3 force_on_i = Vec3::Zero();  // force on i from j
};

// i and j are indices into the Particles the network was built from (memory order, which the
// spatial sort changes from time to time: use Particles::id to follow a sphere across outputs).
struct ContactNetwork {
  std::vector<std::uint32_t> i;
  std::vector<std::uint32_t> j;
  std::vector<Vec3> normal;            // unit, along r_ij
  std::vector<Vec3> branch;            // r_ij
  std::vector<double> normal_force;    // f^n = F . n (positive: repulsive)
  std::vector<Vec3> tangential_force;  // f^t = F - f^n n

  std::size_t size() const { return i.size(); }
  bool empty() const { return i.empty(); }
  // Empties the arrays and keeps their capacity, so that a network rebuilt at every output
  // interval allocates only when the contact count grows past its largest value so far.
  void clear();
  void reserve(std::size_t contacts);

  // Adds a contact; F is split into its normal and tangential parts.
  void add(std::uint32_t first, std::uint32_t second, const Vec3& r_ij, const Vec3& force_on_i) {
    const Vec3 n = r_ij / r_ij.norm();
    const double fn = force_on_i.dot(n);
    i.push_back(first);
    j.push_back(second);
    normal.push_back(n);
    branch.push_back(r_ij);
    normal_force.push_back(fn);
    tangential_force.push_back(force_on_i - fn * n);
  }

  // The force on i of contact c.
  Vec3 force(std::size_t c) const { return normal_force[c] * normal[c] + tangential_force[c]; }
};

ContactNetwork contact_network_from(std::span<const PlainContact> contacts);

// Fills `out` (cleared first) with the touching pairs of the list and the forces that `model`
// gives them in the current state. `history` must hold one spring per listed pair (as after
// Simulation::setup()); the springs are copied, never changed. Throws SimulationError otherwise.
// affine_gradient as for compute_pair_forces (Simulation::contact_velocity_gradient()).
template <ContactModel Model>
void build_contact_network(ContactNetwork& out, const Model& model, const Box& box,
                           const Particles& p, const PairList& list, const ContactHistory& history,
                           const Mat3* affine_gradient = nullptr) {
  const std::vector<Vec3>& springs = history.slots();
  if (springs.size() != list.pairs() || (list.rows() != 0 && list.rows() != p.size())) {
    throw SimulationError("contact network: " + std::to_string(springs.size()) +
                          " tangential springs for " + std::to_string(list.pairs()) +
                          " listed pairs of " + std::to_string(list.rows()) + " rows and " +
                          std::to_string(p.size()) + " particles");
  }
  out.clear();
  const auto shifts = image_shifts(box);
  for (std::size_t a = 0; a < list.rows(); ++a) {
    const Vec3 ra = p.position[a];
    for (std::uint32_t s = list.row_start[a]; s < list.row_start[a + 1]; ++s) {
      const std::uint32_t b = list.partner[s];
      const Vec3 r_ij = ra - p.position[b] - shifts[list.image[s]];
      const double r_sq = squared_length(r_ij);
      if (!spheres_overlap(r_sq, p.radius[a], p.radius[b])) continue;
      const ContactGeometry g = contact_geometry(
          p, a, b, r_ij, affine_gradient ? Vec3(*affine_gradient * r_ij) : Vec3::Zero());
      Vec3 xi = springs[s];  // a copy: measuring never advances or rescales the stored spring
      const ContactForce c = model.evaluate(g, xi, /*update_history=*/false, /*dt=*/0.0);
      out.add(static_cast<std::uint32_t>(a), b, r_ij, c.force_on_i);
    }
  }
}

template <ContactModel Model>
ContactNetwork contact_network(const Model& model, const Box& box, const Particles& p,
                               const PairList& list, const ContactHistory& history) {
  ContactNetwork out;
  build_contact_network(out, model, box, p, list, history);
  return out;
}

}  // namespace flowarrest
