// The tangential spring of every listed pair, kept across neighbour-list rebuilds.
//
// A contact's history is identified by its pair of particle ids. It is stored in a slot parallel
// to the pair list; when the list is rebuilt (and the particles possibly reordered in memory),
// carry_over() finds each touching pair of the old list in the new one by its particles, so no
// history is lost or attached to the wrong pair.
//
// The force loop works on the springs of the contact candidates only (all others are zero), and
// in candidate order: candidate_springs() copies them out of their slots once per choice of the
// candidates, and every reading of the slots first copies them back. The force loop so reads,
// writes and erases one dense array (3.3 springs per sphere in a dense packing, against 5.3
// slots) in the order it visits the candidates. The numbers are the same either way.
#pragma once

#include <concepts>
#include <cstdint>
#include <vector>

#include "contact/contact_model.hpp"
#include "core/types.hpp"
#include "neighbor/candidate_pairs.hpp"
#include "neighbor/pair_list.hpp"

namespace flowarrest {

class ContactHistory {
 public:
  // What it stores per pair, and how a flip and an empty history are told (contact_model.hpp).
  using Declared = StoredHistory;
  static_assert(std::same_as<Declared::Value, Vec3>, "the slots below hold 3-vectors");

  // The springs by slot. The mutable access lets go of the candidates' copy (the caller may change
  // the slots; the next candidate_springs() copies them out again).
  std::vector<Vec3>& slots() {
    release();
    return xi_;
  }
  const std::vector<Vec3>& slots() const {
    write_back();
    return xi_;
  }
  std::size_t pairs() const { return xi_.size(); }

  // The springs of `candidates` (their slots' springs, in candidate order), for the force loop to
  // read and change: kept until the candidates change (a new generation; generation 0, a
  // one-off choice, is copied out every time).
  std::vector<Vec3>& candidate_springs(const CandidatePairs& candidates);

  // Moves the histories of `old_list` to the slots of `new_list`. new_index_of_old maps a
  // particle's index at the old build to its index now (empty: the particles were not
  // reordered). A pair listed as (j, i) after having been (i, j) gets Declared::flipped(xi)
  // (-xi: the spring is the displacement of i relative to j). Pairs new to the list start at zero;
  // pairs that left it were not in contact (their history is already zero).
  void carry_over(const PairList& old_list, const PairList& new_list,
                  const std::vector<std::uint32_t>& new_index_of_old = {});

  // Erases the springs of the pairs that are not candidates (after a new choice of them): the
  // force loop tests only candidates, so it would not see these pairs separate. They are apart
  // (by at least the candidate gap), so erasing is what the force loop would have done. Springs
  // handed over from the last choice's copy go on `threads` threads (the same on any number).
  void erase_non_candidates(const CandidatePairs& candidates, int threads = 1);

  std::size_t nonzero() const;

 private:
  // Copies the candidates' springs back into their slots; release() also lets go of them.
  void write_back() const;
  void release();
  // Copies the springs of `candidates` out of their slots (after release()).
  void copy_out(const CandidatePairs& candidates);
  // erase_non_candidates() from the copy of the last candidates (while clean_).
  void hand_over(const CandidatePairs& candidates, int threads);

  struct Carried {
    std::uint32_t partner;
    Vec3 xi;
  };
  mutable std::vector<Vec3> xi_;  // written back from the candidates' copy by const readers
  // The candidates' copy: their springs, their slots, and the choice they were copied for.
  std::vector<Vec3> by_candidate_;
  std::vector<std::uint32_t> candidate_slots_;
  std::uint64_t copied_generation_ = 0;
  bool copied_ = false;
  // Every slot outside the copy holds zero: true from erase_non_candidates() until the copy is let
  // go of (a new copy without erasing, or the slots handed out for change).
  bool clean_ = false;
  std::vector<Vec3> handed_;  // the next copy, while hand_over() builds it
  std::vector<Vec3> next_;
  std::vector<std::uint32_t> bucket_start_;
  std::vector<Carried> carried_;
};

}  // namespace flowarrest
