// The tangential spring of every listed pair, kept across neighbour-list rebuilds.
//
// A contact's history is identified by its pair of particle ids. For speed it is stored in a slot
// parallel to the pair list; when the list is rebuilt, carry_over() finds each pair of the new
// list in the old one by ids, so no history is lost or attached to the wrong pair. Particles keep
// their index for the whole run, so a pair's ids and the row it is listed in (the lower index)
// never change between builds.
#pragma once

#include <vector>

#include "core/types.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

class ContactHistory {
 public:
  std::vector<Vec3>& slots() { return xi_; }
  const std::vector<Vec3>& slots() const { return xi_; }

  // Moves the histories listed in `old_list` to the slots of `new_list`; pairs new to the list
  // start at zero, pairs that left it are dropped (they were not in contact: their history is 0).
  void carry_over(const PairList& old_list, const PairList& new_list, const Particles& particles);

  std::size_t nonzero() const;

 private:
  std::vector<Vec3> xi_;
  std::vector<Vec3> scratch_;
};

}  // namespace flowarrest
