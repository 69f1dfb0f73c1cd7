// The pairs of a Verlet list that the force loop tests for contact at every step: those whose
// surfaces were within a small gap when they were chosen. A dense packing lists some five pairs
// per sphere within the skin but has fewer than three contacts; testing only the candidates
// spares the force loop the distance test of the pairs that cannot touch before the candidates
// are chosen again (neighbor/neighbor_list.hpp says when).
//
// The candidates are a subsequence of the list in slot order, so the touching pairs reach the
// force loop in the same order whichever candidates were chosen: the forces do not depend on the
// gap, bitwise (contact/pair_forces.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// The candidates, one array per field (the force loop's selection loads eight of each at once):
// the pair's particles and image, copied from the list, its slot in the list (where its spring is
// kept between choices; the force loop has it in candidate order, contact/contact_history.hpp),
// and its reduced mass m_i m_j / (m_i + m_j), computed once per choice, not at every step.
struct CandidatePairs {
  std::vector<std::uint32_t> owner, partner;
  std::vector<std::uint32_t> slot;
  std::vector<std::uint32_t> image;  // image code (neighbor/pair_list.hpp)
  std::vector<double> reduced_mass;
  // Distinct for every choice made (across all CandidatePairs), so that what is derived from a
  // choice (contact/threaded_forces.hpp) knows when it is out of date. 0: never chosen.
  std::uint64_t generation = 0;

  std::size_t size() const { return slot.size(); }
  bool empty() const { return slot.empty(); }
  void resize(std::size_t n) {
    owner.resize(n), partner.resize(n), slot.resize(n), image.resize(n), reduced_mass.resize(n);
  }
};

// The listed pairs whose surfaces are closer than `gap` at the particles' present positions,
// chosen on `threads` threads (each among the rows of its chunks of spheres, core/chunks.hpp), the
// same on any number.
void choose_candidates(const Box& box, const Particles& particles, const PairList& list, double gap,
                       CandidatePairs& candidates, int threads = 1);

// Every listed pair, for callers that test them all (tests, one-off evaluations).
CandidatePairs all_listed_pairs(const Box& box, const Particles& particles, const PairList& list);

namespace detail {

// What the choice reads of the spheres and the list.
struct NearPairTest {
  NearPairTest(const Box& box, const Particles& particles, const PairList& list, double gap);
  const Vec3* position;
  const double* radius;
  const double* mass;
  const std::uint32_t* owner;
  const std::uint32_t* partner;
  const std::uint8_t* image;
  std::array<Vec3, image_codes> shifts;
  double gap;
};

// The near pairs among the listed pairs [begin, end), written from candidates[k] on (which must
// have room for end - begin more); returns the new count. Two versions with the same results, bit
// for bit (tests/unit/neighbor_list_test.cpp): one pair at a time, and, when the compiler targets
// AVX-512, eight at a time, the near ones stored with compress (at 10^5 spheres a choice took
// 2.5 ms one pair at a time, docs/performance.md). Without AVX-512 the scalar one runs.
std::size_t choose_near_scalar(const NearPairTest& t, std::size_t begin, std::size_t end,
                               std::size_t k, CandidatePairs& candidates);
std::size_t choose_near_avx512(const NearPairTest& t, std::size_t begin, std::size_t end,
                               std::size_t k, CandidatePairs& candidates);

}  // namespace detail

}  // namespace flowarrest
