// The contact-force loop over the pair list, templated on the contact model so that the model's
// evaluate() is inlined into the hot loop. Accumulates forces, torques and the contact virial.
//
// Why batches: evaluate() is some 150 floating-point operations with a square root and divisions;
// written pair by pair it runs one pair at a time. The loop therefore takes the touching pairs in
// batches of ContactBatch::capacity and works on each in three stages:
//   1. select: distance test of the contact candidates (neighbor/candidate_pairs.hpp), appending
//      the touching ones to the batch without branching (the test is unpredictable in a dense
//      packing), in one flat loop over the pairs (a loop per row would mispredict at every row's
//      end);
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
#include "contact/contact_history.hpp"
#include "contact/hooke_history.hpp"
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

// Structure-of-arrays lanes of one batch of touching pairs.
struct ContactBatch {
  static constexpr std::size_t capacity = 512;  // touching pairs per batch
  // Each array is padded by a cache line: arrays exactly 4 KiB apart would all map to the same
  // first-level cache sets, and a lane's loads would evict each other.
  static constexpr std::size_t stride = capacity + 8;
  std::size_t size = 0;
  // Filled by the selection stage.
  alignas(64) std::uint32_t i[stride], j[stride], slot[stride];
  alignas(64) double rx[stride], ry[stride], rz[stride], r_sq[stride];
  alignas(64) double m_eff[stride];
  // Filled by the gather stage.
  alignas(64) double radius_i[stride], radius_j[stride];
  alignas(64) double vx[stride], vy[stride], vz[stride];
  alignas(64) double spin_x[stride], spin_y[stride], spin_z[stride];
  // Springs: read by the gather stage, advanced in place by the model.
  alignas(64) double xix[stride], xiy[stride], xiz[stride];
  // Results of the model.
  alignas(64) double fx[stride], fy[stride], fz[stride];
  alignas(64) double tix[stride], tiy[stride], tiz[stride];
  alignas(64) double tjx[stride], tjy[stride], tjz[stride];
  alignas(64) double energy[stride];
  // Slots of the pairs tested by one selection call that touched at the last evaluation and are
  // apart now.
  alignas(64) std::uint32_t apart[stride];
};

struct BatchSums {
  double w00 = 0, w01 = 0, w02 = 0, w10 = 0, w11 = 0, w12 = 0, w20 = 0, w21 = 0, w22 = 0;
  double elastic_energy = 0;
};

// Stage 1 for the candidates [start, end): appends the touching pairs to the batch's lanes and
// erases the springs of the pairs that have just separated. The caller keeps end - start within
// the batch's free lanes.
template <class Model>
void select_touching(const Particles& p, const CandidatePairs& candidates,
                     const std::array<Vec3, image_codes>& shifts, std::size_t start,
                     std::size_t end, const ContactHistory::ForceLoopView& history,
                     ContactBatch& b) {
  // Raw pointers: the byte stores to was_touching may alias anything, and would make the compiler
  // reload every vector's data pointer at each pair.
  const Vec3* const position = p.position.data();
  const double* const radius = p.radius.data();
  const CandidatePair* const candidate = candidates.data();
  std::uint8_t* const was_touching = history.may_be_nonzero.data();
  std::size_t k = b.size, apart = 0;
  for (std::size_t c = start; c < end; ++c) {
    const CandidatePair& pair = candidate[c];
    const std::uint32_t i = pair.owner, j = pair.partner, s = pair.slot;
    const Vec3 r_ij = position[i] - position[j] - shifts[pair.image];
    const double r_sq = r_ij.squaredNorm();
    const bool touching = Model::touching(r_sq, radius[i], radius[j]);
    // Written unconditionally; the lane is kept only if the pair touches.
    b.i[k] = i, b.j[k] = j, b.slot[k] = s, b.m_eff[k] = pair.reduced_mass;
    b.rx[k] = r_ij.x(), b.ry[k] = r_ij.y(), b.rz[k] = r_ij.z(), b.r_sq[k] = r_sq;
    b.apart[apart] = s;
    k += touching;
    apart += was_touching[s] > touching;  // touched at the last evaluation, apart now
    was_touching[s] = touching;
  }
  b.size = k;
  for (std::size_t a = 0; a < apart; ++a) history.springs[b.apart[a]].setZero();
}

// Stages 2 (gather and evaluate). UpdateHistory is a template parameter so that the vectorised loop
// has a single body.
// A non-null `affine` is the cell's velocity gradient L: the contact's relative velocity then gets
// the affine flow L r_ij on top of the peculiar velocities (see SimulationSpec).
template <bool UpdateHistory, class Model>
void evaluate_batch(const Model& model, ContactBatch& b, const Particles& p,
                    const std::vector<Vec3>& xi, double dt, const Mat3* affine, BatchSums& sums) {
  const std::size_t size = b.size;
  for (std::size_t k = 0; k < size; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    const double radius_i = p.radius[i], radius_j = p.radius[j];
    b.radius_i[k] = radius_i, b.radius_j[k] = radius_j;
    Vec3 v = p.velocity[i] - p.velocity[j];
    if (affine) v += *affine * Vec3(b.rx[k], b.ry[k], b.rz[k]);
    b.vx[k] = v.x(), b.vy[k] = v.y(), b.vz[k] = v.z();
    const Vec3 spin = radius_i * p.omega[i] + radius_j * p.omega[j];
    b.spin_x[k] = spin.x(), b.spin_y[k] = spin.y(), b.spin_z[k] = spin.z();
    const Vec3& spring = xi[b.slot[k]];
    b.xix[k] = spring.x(), b.xiy[k] = spring.y(), b.xiz[k] = spring.z();
  }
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

// Stage 3.
inline void scatter_batch(const ContactBatch& b, Particles& p, std::vector<Vec3>& xi) {
  for (std::size_t k = 0; k < b.size; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    const Vec3 f(b.fx[k], b.fy[k], b.fz[k]);
    p.force[i] += f;
    p.force[j] -= f;
    p.torque[i] += Vec3(b.tix[k], b.tiy[k], b.tiz[k]);
    p.torque[j] += Vec3(b.tjx[k], b.tjy[k], b.tjz[k]);
    xi[b.slot[k]] = Vec3(b.xix[k], b.xiy[k], b.xiz[k]);
  }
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
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  const auto shifts = image_shifts(box);
  const ContactHistory::ForceLoopView view = history.force_loop_view();
  if (view.springs.size() != list.pairs() ||
      (!candidates.empty() && candidates.back().slot >= list.pairs())) {
    throw SimulationError("contact forces: " + std::to_string(view.springs.size()) +
                          " springs and " + std::to_string(candidates.size()) + " candidates for " +
                          std::to_string(list.pairs()) + " listed pairs");
  }
  // Thread-local: the batch is too large for the stack of every caller, and reused across steps.
  thread_local detail::ContactBatch batch;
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
      detail::select_touching<Model>(p, candidates, shifts, next, end, view, batch);
      next = end;
    }
    if (update_history) {
      detail::evaluate_batch<true>(model, batch, p, view.springs, dt, affine_gradient, batch_sums);
    } else {
      detail::evaluate_batch<false>(model, batch, p, view.springs, dt, affine_gradient, batch_sums);
    }
    detail::scatter_batch(batch, p, view.springs);
    contacts += batch.size;
  }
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
