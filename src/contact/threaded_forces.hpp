// What the force loop (contact/pair_forces.hpp) needs to run on several threads with results that
// do not depend on how many. The one-thread loop adds each touching pair's force and torques to
// its two spheres in the candidates' order; a sphere's force is that sum, in that order. On T
// threads, thread t evaluates a contiguous run of blocks of candidates, so the threads' runs are
// in the candidates' order too. Each sphere's sums are written by the thread that integrates it
// (its chunk's thread, core/chunks.hpp) and by no other: another core writing into the same
// cache lines would take them away from it, at a few hundred nanoseconds each (docs/
// performance.md). That thread adds its own results to the sphere at once when they are the
// first terms of the sum (no earlier thread's candidates hold the sphere); every other result is
// kept, in the evaluating thread's order, and added by the sphere's thread after every thread has
// finished, evaluating thread by evaluating thread. Every sum is the one-thread sum, the same
// additions in the same order: the forces are bitwise those of one thread
// (tests/unit/threaded_forces_test.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "contact/contact_batch.hpp"
#include "contact/packed_spheres.hpp"
#include "core/chunks.hpp"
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
  // finds the spheres whose results their own thread adds at once.
  void prepare(const CandidatePairs& candidates, std::size_t particles,
               const std::vector<std::size_t>& bounds, int team);
  // Thread t's blocks: [first_block(t), first_block(t + 1)).
  std::size_t first_block(int t) const { return first_block_[t]; }

  // Thread t's batch: its results added at once where they may be (into the packed sums when
  // they are in use, detail::PackedSpheres::sums, else into the particles' force and torque),
  // kept otherwise; the springs stored back (in candidate order, contact/contact_history.hpp).
  void add(int t, const detail::ContactBatch& b, Particles& p, detail::PackedSpheres& packed,
           std::vector<Vec3>& springs);
  // After every thread's blocks: thread t adds the kept results of the spheres it integrates
  // (after it has taken their packed sums, when in use).
  void add_kept(int t, Particles& p);

 private:
  struct Kept {
    std::uint32_t sphere;
    Vec3 force, torque;
  };
  // Sphere s's results from thread t: added at once if t adds them so, else kept for s's thread.
  void add_one(int t, std::uint32_t s, const Vec3& force, const Vec3& torque, Particles& p) {
    if (at_once_[s] == t) {
      p.force[s] += force;
      p.torque[s] += torque;
    } else {
      keep(t, s, force, torque);
    }
  }
  void keep(int t, std::uint32_t s, const Vec3& force, const Vec3& torque) {
    kept_[t][chunk_thread_[s / chunk_size]].push_back(Kept{s, force, torque});
  }
  // add() with the results at once added into the packed sums, one 512-bit add per sphere.
  void add_packed(int t, const detail::ContactBatch& b, detail::PackedSpheres& packed,
                  std::vector<Vec3>& springs);

  int threads_;
  int team_ = 0;
  std::vector<std::size_t> first_block_;  // team_ + 1 entries
  // Per sphere: the thread that adds its results at once (its own thread, when that is the first
  // whose candidates hold it), or none.
  std::vector<std::int32_t> at_once_;
  std::vector<std::int32_t> chunk_thread_;  // per chunk of spheres: the thread that integrates it
  std::vector<std::vector<std::vector<Kept>>> kept_;  // [thread that evaluated][sphere's thread]
  // What at_once_ was found for: the candidates' generation and the blocks of each thread.
  std::uint64_t generation_ = 0;
  std::vector<std::size_t> claimed_blocks_;
};

}  // namespace flowarrest
