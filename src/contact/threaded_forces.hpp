// What the force loop (contact/pair_forces.hpp) needs to run on several threads with results that
// do not depend on how many. The one-thread loop adds each touching pair's force and torques to
// its two spheres in the candidates' order; a sphere's force is that sum, in that order.
//
// On T threads, thread t integrates a contiguous run of chunks of spheres (core/chunks.hpp) and
// evaluates the rows of those spheres (the loop's blocks are cut at every chunk's first row, so
// that the threads' rows are whole blocks), adding to its own spheres only: each sphere's sums are
// written by the core that integrates it and by no other (another core writing into the same
// cache lines would take them away from it, at a few hundred nanoseconds each, docs/
// performance.md). A row pairs a sphere with partners of higher index only, so a pair whose
// partner is a later thread's sphere (the pairs that cross between the threads' spheres) is
// evaluated again by the partner's thread, for the partner's terms, before its own rows: in the
// candidates' order those pairs come before every row of the partner's thread, and their numbers
// are the same bit for bit on either thread (the same inputs through the same code). Every sum is
// then the one-thread sum, the same additions in the same order: the forces are bitwise those of
// one thread (tests/unit/threaded_forces_test.cpp). A thread's spheres are final as soon as it
// has passed their rows; those that no other thread reads are integrated then, the others once
// every thread has evaluated its pairs.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "neighbor/candidate_pairs.hpp"

namespace flowarrest {

class ThreadedForces {
 public:
  explicit ThreadedForces(int threads = 1) : threads_(threads) {}
  int threads() const { return threads_; }

  // Called by one thread of a team of `team` before the team evaluates the blocks of candidates
  // (block b: candidates [bounds[b], bounds[b + 1]), cut at every chunk's first row): gives each
  // thread the blocks of its spheres' rows and, when the candidates or the team are new, finds
  // the pairs that each thread evaluates again for its spheres.
  void prepare(const CandidatePairs& candidates, std::size_t particles,
               const std::vector<std::size_t>& bounds, int team);
  // Thread t's blocks: [first_block(t), first_block(t + 1)).
  std::size_t first_block(int t) const { return first_block_[t]; }

  // The pairs of earlier threads' rows whose partners are thread t's spheres, in the candidates'
  // order, and a copy of their springs for t to advance and discard (the rows' own threads keep
  // the springs).
  const CandidatePairs& crossing(int t) const { return crossing_[t]; }
  std::vector<Vec3>& crossing_springs(int t) { return crossing_springs_[t]; }
  // Whether no other thread reads chunk c's spheres (none is in a pair that crosses between the
  // threads' spheres): its thread may integrate them as soon as it has their forces, while the
  // others still evaluate theirs.
  bool clean_chunk(std::size_t c) const { return clean_chunk_[c] != 0; }
  // Copies those springs from the candidates' springs: before any thread of the team writes them
  // (so that both threads of a pair start from the same spring).
  void take_springs(int t, const std::vector<Vec3>& springs);

 private:
  int threads_;
  int team_ = 0;
  std::vector<std::size_t> first_block_;  // team_ + 1 entries
  std::vector<CandidatePairs> crossing_;
  std::vector<std::vector<std::uint32_t>> crossing_index_;  // their indices among the candidates
  std::vector<std::vector<Vec3>> crossing_springs_;
  std::vector<char> clean_chunk_;  // per chunk of spheres: clean_chunk()
  // What the crossing pairs were found for: the candidates' generation and the system's size.
  std::uint64_t generation_ = 0;
  std::size_t particles_ = 0;
};

}  // namespace flowarrest
