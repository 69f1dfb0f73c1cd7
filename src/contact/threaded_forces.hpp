// What the force loop (contact/pair_forces.hpp) needs to run on several threads with results that
// do not depend on how many. The one-thread loop adds each touching pair's force and torques to
// its two spheres in the candidates' order; a sphere's force is that sum, in that order. On T
// threads, thread t evaluates a contiguous run of blocks of candidates, so the threads' runs are
// in the candidates' order too. The first thread whose candidates hold a sphere adds its results
// to that sphere at once: they are the first terms of the sum. A later thread's results for it
// (the spatial sort keeps neighbours in nearby blocks, so only the spheres near the border of two
// threads' runs have any) are kept, in that thread's order, and added after every thread has
// finished, thread by thread. Every sum is the one-thread sum, the same additions in the same
// order: the forces are bitwise those of one thread (tests/unit/threaded_forces_test.cpp).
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

  // Called by one thread of a team of `team` before the team evaluates the blocks of candidates
  // (block b: candidates [bounds[b], bounds[b + 1])): gives each thread a contiguous run of
  // blocks with about the same number of candidates and, when the candidates or the team are new,
  // finds each sphere's first thread.
  void prepare(const CandidatePairs& candidates, std::size_t particles,
               const std::vector<std::size_t>& bounds, int team);
  // Thread t's blocks: [first_block(t), first_block(t + 1)).
  std::size_t first_block(int t) const { return first_block_[t]; }

  // Thread t's batch: its results added to the spheres whose first thread t is and kept for the
  // others; the springs stored back (in candidate order, contact/contact_history.hpp).
  void add(int t, const detail::ContactBatch& b, Particles& p, std::vector<Vec3>& springs);
  // After every thread's blocks: thread t adds the kept results of its share of the spheres.
  void add_kept(int t, Particles& p);

 private:
  struct Kept {
    std::uint32_t sphere;
    Vec3 force, torque;
  };
  // Sphere s's results from thread t: added at once by the first thread of s, else kept for the
  // thread that adds s's kept results.
  void add_one(int t, std::uint32_t s, const Vec3& force, const Vec3& torque, Particles& p) {
    if (first_thread_[s] == t) {
      p.force[s] += force;
      p.torque[s] += torque;
    } else {
      kept_[t][s % team_].push_back(Kept{s, force, torque});
    }
  }

  int threads_;
  int team_ = 0;
  std::vector<std::size_t> first_block_;  // team_ + 1 entries
  // Per sphere: the first thread whose candidates hold it (none: in no candidate).
  std::vector<std::int32_t> first_thread_;
  std::vector<std::vector<std::vector<Kept>>> kept_;  // [thread that evaluated][adder]
  // What first_thread_ was found for: the candidates' generation and the blocks of each thread.
  std::uint64_t generation_ = 0;
  std::vector<std::size_t> claimed_blocks_;
};

}  // namespace flowarrest
