// The contact-force loop over the pair list, templated on the contact model so that the model's
// evaluate() is inlined into the hot loop. Accumulates forces, torques and the contact virial.
//
// Why batches: evaluate() is some 150 floating-point operations with a square root and divisions;
// written pair by pair it runs one pair at a time. The loop therefore takes the touching pairs in
// batches of ContactBatch::capacity and works on each in three stages:
//   1. select: distance test of the contact candidates (neighbor/candidate_pairs.hpp), appending
//      the touching ones to the batch without branching (contact/select_touching.hpp), in one
//      flat loop over the pairs (a loop per row would mispredict at every row's end);
//   2. gather + evaluate: copy each touching pair's inputs into structure-of-arrays lanes, then
//      run evaluate() over the lanes in a loop the compiler vectorises;
//   3. scatter: add forces and torques to both spheres and store the springs back.
// The batch (some 110 KB) stays in the second-level cache. Results equal a pair-by-pair loop's to
// round-off in the order of the sums (measured against LAMMPS by the `lammps` tests).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "box/box.hpp"
#include "contact/contact_batch.hpp"
#include "contact/contact_history.hpp"
#include "contact/gather_inputs.hpp"
#include "contact/hooke_history.hpp"
#include "contact/packed_spheres.hpp"
#include "contact/scatter_results.hpp"
#include "contact/select_touching.hpp"
#include "core/errors.hpp"
#include "neighbor/candidate_pairs.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct ContactSums {
  Mat3 virial = Mat3::Zero();  // sum over contacts of r_ij (x) F_ij (compressive positive)
  double elastic_energy = 0.0;
  std::size_t contacts = 0;
};

namespace detail {

struct BatchSums {
  double w00 = 0, w01 = 0, w02 = 0, w10 = 0, w11 = 0, w12 = 0, w20 = 0, w21 = 0, w22 = 0;
  double elastic_energy = 0;
};

// Stage 2: gather (contact/gather_inputs.hpp) and evaluate. UpdateHistory is a template parameter
// so that the vectorised loop has a single body. A non-null `affine` is the cell's velocity
// gradient L: the contact's relative velocity then gets the affine flow L r_ij on top of the
// peculiar velocities (see SimulationSpec).
template <bool UpdateHistory, class Model>
void evaluate_batch(const Model& model, ContactBatch& b, const Particles& p,
                    const std::vector<Vec3>& xi, double dt, const Mat3* affine, BatchSums& sums) {
  gather_inputs(b, p, xi, affine);
  const std::size_t size = b.size;
  // The model over the lanes: no reductions here, so that the loop vectorises as it is.
  for (std::size_t k = 0; k < size; ++k) {
    const ContactGeometry g{Vec3(b.rx[k], b.ry[k], b.rz[k]),
                            b.r_sq[k],
                            b.radius_i[k],
                            b.radius_j[k],
                            b.m_eff[k],
                            Vec3(b.vx[k], b.vy[k], b.vz[k]),
                            Vec3(b.spin_x[k], b.spin_y[k], b.spin_z[k])};
    Vec3 spring(b.xix[k], b.xiy[k], b.xiz[k]);
    const ContactForce c = model.evaluate(g, spring, UpdateHistory, dt);
    b.xix[k] = spring.x(), b.xiy[k] = spring.y(), b.xiz[k] = spring.z();
    b.fx[k] = c.force_on_i.x(), b.fy[k] = c.force_on_i.y(), b.fz[k] = c.force_on_i.z();
    b.tix[k] = c.torque_i.x(), b.tiy[k] = c.torque_i.y(), b.tiz[k] = c.torque_i.z();
    b.tjx[k] = c.torque_j.x(), b.tjy[k] = c.torque_j.y(), b.tjz[k] = c.torque_j.z();
    b.energy[k] = c.elastic_energy;
  }
  double w00 = 0, w01 = 0, w02 = 0, w10 = 0, w11 = 0, w12 = 0, w20 = 0, w21 = 0, w22 = 0;
  double energy = 0;
#pragma omp simd reduction(+ : w00, w01, w02, w10, w11, w12, w20, w21, w22, energy)
  for (std::size_t k = 0; k < size; ++k) {
    w00 += b.rx[k] * b.fx[k], w01 += b.rx[k] * b.fy[k], w02 += b.rx[k] * b.fz[k];
    w10 += b.ry[k] * b.fx[k], w11 += b.ry[k] * b.fy[k], w12 += b.ry[k] * b.fz[k];
    w20 += b.rz[k] * b.fx[k], w21 += b.rz[k] * b.fy[k], w22 += b.rz[k] * b.fz[k];
    energy += b.energy[k];
  }
  sums.w00 += w00, sums.w01 += w01, sums.w02 += w02;
  sums.w10 += w10, sums.w11 += w11, sums.w12 += w12;
  sums.w20 += w20, sums.w21 += w21, sums.w22 += w22;
  sums.elastic_energy += energy;
}

}  // namespace detail

// Sets particles.force and particles.torque to the contact forces of all touching pairs, testing
// the candidates of the list (all touching pairs must be among them). The history of a candidate
// that does not touch is erased (LAMMPS semantics). A non-null affine_gradient (the cell's L)
// adds the affine flow L r_ij to each contact's relative velocity.
//
// Each batch holds exactly ContactBatch::capacity touching pairs (the last one the rest): the
// sums of a batch are grouped by lanes, so fixing the batches by the touching pairs alone makes
// every sum independent of which candidates were tested.
template <class Model>
ContactSums compute_pair_forces(const Model& model, const Box& box, Particles& p,
                                const PairList& list, const CandidatePairs& candidates,
                                ContactHistory& history, bool update_history, double dt,
                                const Mat3* affine_gradient = nullptr) {
  const auto shifts = image_shifts(box);
  std::vector<Vec3>& springs = history.slots();
  if (springs.size() != list.pairs() ||
      (!candidates.empty() && candidates.slot.back() >= list.pairs())) {
    throw SimulationError("contact forces: " + std::to_string(springs.size()) + " springs and " +
                          std::to_string(candidates.size()) + " candidates for " +
                          std::to_string(list.pairs()) + " listed pairs");
  }
  // Thread-local: the batch is too large for the stack of every caller, and reused across steps.
  thread_local detail::ContactBatch batch;
  thread_local detail::PackedSpheres packed;
  packed.pack(p, shifts);
  detail::clear_force_sums(packed, p);
  constexpr std::size_t capacity = detail::ContactBatch::capacity;
  detail::BatchSums batch_sums;
  std::size_t contacts = 0;
  std::size_t next = 0;
  while (next < candidates.size()) {
    batch.size = 0;
    // Each candidate adds at most one lane, so taking as many as there are free lanes never
    // overflows; repeat until the batch is full.
    while (batch.size < capacity && next < candidates.size()) {
      const std::size_t end = std::min(candidates.size(), next + (capacity - batch.size));
      detail::select_touching(p, candidates, shifts, packed, next, end, springs, batch);
      next = end;
    }
    if (update_history) {
      detail::evaluate_batch<true>(model, batch, p, springs, dt, affine_gradient, batch_sums);
    } else {
      detail::evaluate_batch<false>(model, batch, p, springs, dt, affine_gradient, batch_sums);
    }
    detail::scatter_results(batch, p, packed, springs);
    contacts += batch.size;
  }
  detail::finish_force_sums(packed, p);
  ContactSums sums;
  sums.virial << batch_sums.w00, batch_sums.w01, batch_sums.w02, batch_sums.w10, batch_sums.w11,
      batch_sums.w12, batch_sums.w20, batch_sums.w21, batch_sums.w22;
  sums.elastic_energy = batch_sums.elastic_energy;
  sums.contacts = contacts;
  return sums;
}

// The same, testing every listed pair.
template <class Model>
ContactSums compute_pair_forces(const Model& model, const Box& box, Particles& p,
                                const PairList& list, ContactHistory& history, bool update_history,
                                double dt, const Mat3* affine_gradient = nullptr) {
  return compute_pair_forces(model, box, p, list, all_listed_pairs(box, p, list), history,
                             update_history, dt, affine_gradient);
}

}  // namespace flowarrest
