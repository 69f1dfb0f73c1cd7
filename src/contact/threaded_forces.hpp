// What the force loop (contact/pair_forces.hpp) needs to run on several threads with results that
// do not depend on how many: each thread evaluates whole blocks of listed pairs and stores every
// pair's force and torques in the pair's slot instead of adding them to the spheres (two threads
// would add to one sphere in an order that depends on timing); then each sphere sums what its
// pairs left, in the candidates' order, which is the order in which the one-thread loop adds
// them. The sums are the same additions in the same order, so the forces are bitwise those of
// one thread (tests/unit/threaded_forces_test.cpp).
//
// A non-touching candidate's slot holds zeros, and adding zero changes no sum (a sum of forces
// is never -0: IEEE addition of opposite values gives +0).
#pragma once

#include <cstdint>
#include <vector>

#include "contact/contact_batch.hpp"
#include "core/types.hpp"
#include "neighbor/candidate_pairs.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

class ThreadedForces {
 public:
  explicit ThreadedForces(int threads = 1) : threads_(threads) {}
  int threads() const { return threads_; }

  // Before a force evaluation: sizes the per-slot results for `slots` listed pairs and, when the
  // candidates are new, indexes which candidates each of the `particles` spheres belongs to.
  void prepare(const CandidatePairs& candidates, std::size_t particles, std::size_t slots);

  // A batch's results into the slots of its pairs; its springs back into theirs.
  void store(const detail::ContactBatch& b, std::vector<Vec3>& springs);
  // The slots of the candidates that the last selection found apart.
  void clear_apart(const detail::ContactBatch& b);

  // Sets each sphere's force and torque to the sum over its candidates, on all threads.
  void gather(Particles& p) const;

 private:
  int threads_;
  // One record per slot, so that a sphere's sum loads one place per pair (the loads are scattered
  // over the slots; three arrays cost three cache misses per pair).
  struct SlotResult {
    Vec3 force;      // on the pair's owner (the partner gets its negative)
    Vec3 torque[2];  // [0]: on the owner, [1]: on the partner
  };
  std::vector<SlotResult> results_;
  std::vector<std::uint32_t> start_;    // sphere i's entries: entries_[start_[i], start_[i + 1])
  std::vector<std::uint32_t> entries_;  // 2 slot + (1 if the sphere is the pair's partner)
  std::uint64_t generation_ = 0;        // of the candidates that entries_ indexes
};

}  // namespace flowarrest
