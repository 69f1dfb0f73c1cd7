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

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "box/box.hpp"
#include "contact/contact_batch.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_model.hpp"
#include "contact/gather_inputs.hpp"
#include "contact/packed_spheres.hpp"
#include "contact/scatter_results.hpp"
#include "contact/select_touching.hpp"
#include "contact/threaded_forces.hpp"
#include "core/chunks.hpp"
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

inline void add(BatchSums& total, const BatchSums& s) {
  total.w00 += s.w00, total.w01 += s.w01, total.w02 += s.w02;
  total.w10 += s.w10, total.w11 += s.w11, total.w12 += s.w12;
  total.w20 += s.w20, total.w21 += s.w21, total.w22 += s.w22;
  total.elastic_energy += s.elastic_energy;
}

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
                            b.radius_i[k],
                            b.radius_j[k],
                            b.m_eff[k],
                            Vec3(b.vx[k], b.vy[k], b.vz[k]),
                            Vec3(b.spin_x[k], b.spin_y[k], b.spin_z[k]),
                            b.r[k],
                            Vec3(b.nx[k], b.ny[k], b.nz[k])};
    Vec3 spring(b.xix[k], b.xiy[k], b.xiz[k]);
    const ContactForce c = model.evaluate(g, spring, UpdateHistory, dt);
    b.xix[k] = spring.x(), b.xiy[k] = spring.y(), b.xiz[k] = spring.z();
    b.fx[k] = c.force_on_i.x(), b.fy[k] = c.force_on_i.y(), b.fz[k] = c.force_on_i.z();
    b.tx[k] = c.torque_per_radius.x(), b.ty[k] = c.torque_per_radius.y();
    b.tz[k] = c.torque_per_radius.z();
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
  add(sums, BatchSums{w00, w01, w02, w10, w11, w12, w20, w21, w22, energy});
}

// The listed pairs are taken in blocks of slots: the unit of work of a thread, and the unit whose
// virial and energy are summed on their own before the blocks' sums are added in block order, so
// that the sums do not depend on the number of threads. A list of up to one_block_slots pairs is
// one block, so that the systems of the paper's ensembles (N = 1000) sum as the loop before
// threads did; a longer one is cut into blocks of block_slots, small enough that the threads'
// shares of the blocks are even (N = 10^4: some 25 blocks).
inline constexpr std::size_t one_block_slots = 8192;
inline constexpr std::size_t block_slots = 2048;
inline std::size_t slots_per_block(std::size_t pairs) {
  return pairs <= one_block_slots ? one_block_slots : block_slots;
}

// The contact forces of the candidates [begin, end) (one block), in batches of
// ContactBatch::capacity touching pairs (the last one the rest), each batch's results handed to
// `keep`.
template <class Model, class Keep>
BatchSums block_forces(const Model& model, const Particles& p, const CandidatePairs& candidates,
                       const std::array<Vec3, image_codes>& shifts, const PackedSpheres& packed,
                       std::size_t begin, std::size_t end, std::vector<Vec3>& springs,
                       bool update_history, double dt, const Mat3* affine, std::size_t& contacts,
                       Keep&& keep) {
  // Thread-local: the batch is too large for the stack of every caller, and reused across steps.
  thread_local ContactBatch batch;
  constexpr std::size_t capacity = ContactBatch::capacity;
  BatchSums sums;
  std::size_t next = begin;
  while (next < end) {
    batch.size = 0;
    // Each candidate adds at most one lane, so taking as many as there are free lanes never
    // overflows; repeat until the batch is full.
    while (batch.size < capacity && next < end) {
      const std::size_t last = std::min(end, next + (capacity - batch.size));
      select_touching(p, candidates, shifts, packed, next, last, springs, batch);
      next = last;
    }
    if (update_history) {
      evaluate_batch<true>(model, batch, p, springs, dt, affine, sums);
    } else {
      evaluate_batch<false>(model, batch, p, springs, dt, affine, sums);
    }
    keep.results(batch);
    contacts += batch.size;
  }
  return sums;
}

// One thread: each batch's results added to the spheres at once.
struct ScatterToSpheres {
  Particles& p;
  PackedSpheres& packed;
  std::vector<Vec3>& springs;
  void results(const ContactBatch& b) const { scatter_results(b, p, packed, springs); }
};

// Hands out, in order, the chunks of spheres (core/chunks.hpp) whose forces and torques are final.
// A row of the list holds partners j >= i only (neighbor/pair_list.hpp) and the candidates are in
// row order, so once the loop has passed the candidates of the rows before row i, the spheres
// before i get nothing more. Each such chunk's sums are taken from the packed ones (when in use)
// and the chunk given to `work` (if any) while its numbers are still in the caches.
struct FinishedChunks {
  PackedSpheres& packed;
  Particles& p;
  const ChunkWork* work;
  std::size_t next = 0;
  // The spheres [0, final_spheres) are final.
  void up_to(std::size_t final_spheres) {
    for (;; ++next) {
      const std::size_t begin = next * chunk_size;
      const std::size_t end = std::min(p.size(), begin + chunk_size);
      if (begin >= p.size() || end > final_spheres) return;
      if (packed.sums) packed.take_sums(p, begin, end);
      if (work) (*work)(next, begin, end);
    }
  }
};

// Several threads: thread t's results added or kept (contact/threaded_forces.hpp).
struct AddOrKeep {
  ThreadedForces& threaded;
  int thread;
  Particles& p;
  PackedSpheres& packed;
  std::vector<Vec3>& springs;
  void results(const ContactBatch& b) const { threaded.add(thread, b, p, packed, springs); }
};

}  // namespace detail

// Whether the force loop over a list of `listed_pairs` is cut into several blocks, which it
// spreads over threads; a list of up to 8192 pairs (a dilute gas, or the paper's N = 1000) is
// one block, evaluated on one thread.
inline bool force_loop_is_split(std::size_t listed_pairs) {
  return listed_pairs > detail::one_block_slots;
}

// Sets particles.force and particles.torque to the contact forces of all touching pairs, testing
// the candidates of the list (all touching pairs must be among them). The history of a candidate
// that does not touch is erased (LAMMPS semantics). A non-null affine_gradient (the cell's L)
// adds the affine flow L r_ij to each contact's relative velocity. A non-null `threaded` with
// more than one thread spreads the blocks over its threads; the results are the same bit for bit.
// A non-null `after_forces` is called for each chunk of spheres (core/chunks.hpp) as soon as its
// forces and torques are final, on the thread that integrates it (the integrator's second half
// kick, so that it finds the chunk's numbers in the caches); each chunk once, a thread's in order.
//
// The blocks and the batches within them are fixed by the slots and the touching pairs alone
// (the candidates are a subsequence of the slots): the sums of a batch are grouped by lanes, so
// every sum is independent of which candidates were tested and of the threads.
template <ContactModel Model>
ContactSums compute_pair_forces(const Model& model, const Box& box, Particles& p,
                                const PairList& list, const CandidatePairs& candidates,
                                ContactHistory& history, bool update_history, double dt,
                                const Mat3* affine_gradient = nullptr,
                                ThreadedForces* threaded = nullptr,
                                const ChunkWork* after_forces = nullptr) {
  const auto shifts = image_shifts(box);
  if (history.pairs() != list.pairs() ||
      (!candidates.empty() && candidates.slot.back() >= list.pairs())) {
    throw SimulationError("contact forces: " + std::to_string(history.pairs()) + " springs and " +
                          std::to_string(candidates.size()) + " candidates for " +
                          std::to_string(list.pairs()) + " listed pairs");
  }
  std::vector<Vec3>& springs = history.candidate_springs(candidates);
  // The candidates of block b: [bounds[b], bounds[b + 1]).
  const std::size_t per_block = detail::slots_per_block(list.pairs());
  const std::size_t blocks = std::max<std::size_t>(1, (list.pairs() + per_block - 1) / per_block);
  // Thread-local storage reused across calls, used through references: inside the parallel loop
  // a thread-local name would mean the worker thread's own (empty) copy.
  thread_local std::vector<std::size_t> bounds_storage;
  thread_local detail::PackedSpheres packed_storage;
  thread_local std::vector<detail::BatchSums> block_sums_storage;
  thread_local std::vector<std::size_t> block_contacts_storage;
  std::vector<std::size_t>& bounds = bounds_storage;
  detail::PackedSpheres& packed = packed_storage;
  std::vector<detail::BatchSums>& block_sums = block_sums_storage;
  std::vector<std::size_t>& block_contacts = block_contacts_storage;
  bounds.resize(blocks + 1);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::uint32_t first_slot = static_cast<std::uint32_t>(b * per_block);
    bounds[b] = static_cast<std::size_t>(
        std::lower_bound(candidates.slot.begin(), candidates.slot.end(), first_slot) -
        candidates.slot.begin());
  }
  bounds[blocks] = candidates.size();

  const bool several = threaded && threaded->threads() > 1 && force_loop_is_split(list.pairs());
  block_sums.assign(blocks, {});
  block_contacts.assign(blocks, 0);
  // Few candidates (a gas): the scalar selection and scatter, straight from and into the
  // particles' arrays, without packing (detail::PackedSpheres::worth_packing()).
  const bool packing = detail::PackedSpheres::worth_packing(candidates.size(), p.size());
  if (!several) {
    if (packing) {
      packed.pack(p, shifts);
    } else {
      packed.leave_unpacked();
    }
    detail::clear_force_sums(packed, p);
    const detail::ScatterToSpheres keep{p, packed, springs};
    detail::FinishedChunks finished{packed, p, after_forces};
    for (std::size_t b = 0; b < blocks; ++b) {
      block_sums[b] = detail::block_forces(model, p, candidates, shifts, packed, bounds[b],
                                           bounds[b + 1], springs, update_history, dt,
                                           affine_gradient, block_contacts[b], keep);
      // The owner of the next candidate: the first row not yet passed.
      if (bounds[b + 1] < candidates.size()) finished.up_to(candidates.owner[bounds[b + 1]]);
    }
    finished.up_to(p.size());
  } else {
    packed.prepare(p.size(), shifts);
    if (!packing) packed.leave_unpacked();
    const std::size_t chunks = chunk_count(p.size());
#pragma omp parallel num_threads(threaded->threads())
    {
      // The team may be smaller than asked for; the work is shared out among those there are.
      const int team = omp_get_num_threads(), t = omp_get_thread_num();
      // Each thread packs and clears the chunks of spheres that it integrates (core/chunks.hpp),
      // so that their cache lines stay in its core's caches. (Packed sums are zero already.)
      for (std::size_t c = first_chunk(chunks, team, t); c < first_chunk(chunks, team, t + 1);
           ++c) {
        const std::size_t begin = c * chunk_size;
        const std::size_t end = std::min(p.size(), begin + chunk_size);
        if (packing) packed.pack_spheres(p, begin, end);
        if (packed.sums) continue;
        for (std::size_t i = begin; i < end; ++i) {
          p.force[i].setZero();
          p.torque[i].setZero();
        }
      }
#pragma omp single
      threaded->prepare(candidates, p.size(), bounds, team);
      const detail::AddOrKeep keep{*threaded, t, p, packed, springs};
      for (std::size_t b = threaded->first_block(t); b < threaded->first_block(t + 1); ++b) {
        block_sums[b] = detail::block_forces(model, p, candidates, shifts, packed, bounds[b],
                                             bounds[b + 1], springs, update_history, dt,
                                             affine_gradient, block_contacts[b], keep);
      }
#pragma omp barrier
      // The results added at once are the first terms of their spheres' sums, the kept ones the
      // rest.
      const std::size_t own_begin = first_chunk(chunks, team, t) * chunk_size;
      const std::size_t own_end = std::min(p.size(), first_chunk(chunks, team, t + 1) * chunk_size);
      if (packed.sums) packed.take_sums(p, own_begin, own_end);
      threaded->add_kept(t, p);
      if (after_forces) {
        for (std::size_t c = first_chunk(chunks, team, t); c < first_chunk(chunks, team, t + 1);
             ++c) {
          const std::size_t begin = c * chunk_size;
          (*after_forces)(c, begin, std::min(p.size(), begin + chunk_size));
        }
      }
    }
  }
  detail::BatchSums total;
  std::size_t contacts = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    detail::add(total, block_sums[b]);
    contacts += block_contacts[b];
  }
  ContactSums sums;
  sums.virial << total.w00, total.w01, total.w02, total.w10, total.w11, total.w12, total.w20,
      total.w21, total.w22;
  sums.elastic_energy = total.elastic_energy;
  sums.contacts = contacts;
  return sums;
}

// The same, testing every listed pair.
template <ContactModel Model>
ContactSums compute_pair_forces(const Model& model, const Box& box, Particles& p,
                                const PairList& list, ContactHistory& history, bool update_history,
                                double dt, const Mat3* affine_gradient = nullptr,
                                ThreadedForces* threaded = nullptr) {
  return compute_pair_forces(model, box, p, list, all_listed_pairs(box, p, list), history,
                             update_history, dt, affine_gradient, threaded);
}

}  // namespace flowarrest
