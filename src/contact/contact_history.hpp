// The tangential spring of every listed pair, kept across neighbour-list rebuilds.
//
// A contact's history is identified by its pair of particle ids. For speed it is stored in a slot
// parallel to the pair list; when the list is rebuilt (and the particles possibly reordered in
// memory), carry_over() finds each touching pair of the old list in the new one by its particles,
// so no history is lost or attached to the wrong pair.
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

  std::vector<Vec3>& slots() { return xi_; }
  const std::vector<Vec3>& slots() const { return xi_; }

  // Moves the histories of `old_list` to the slots of `new_list`. new_index_of_old maps a
  // particle's index at the old build to its index now (empty: the particles were not
  // reordered). A pair listed as (j, i) after having been (i, j) gets Declared::flipped(xi)
  // (-xi: the spring is the displacement of i relative to j). Pairs new to the list start at zero;
  // pairs that left it were not in contact (their history is already zero).
  void carry_over(const PairList& old_list, const PairList& new_list,
                  const std::vector<std::uint32_t>& new_index_of_old = {});

  // Erases the springs of the pairs that are not candidates (after a new choice of them): the
  // force loop tests only candidates, so it would not see these pairs separate. They are apart
  // (by at least the candidate gap), so erasing is what the force loop would have done.
  void erase_non_candidates(const CandidatePairs& candidates);

  std::size_t nonzero() const;

 private:
  struct Carried {
    std::uint32_t partner;
    Vec3 xi;
  };
  std::vector<Vec3> xi_;
  std::vector<Vec3> next_;
  std::vector<std::uint32_t> bucket_start_;
  std::vector<Carried> carried_;
};

}  // namespace flowarrest
