#include "contact/contact_history.hpp"

#include <omp.h>

#include <algorithm>

namespace flowarrest {

namespace {

// Room for a quarter more than `n`: the candidates' count creeps up as a packing compacts, and
// each growth by reallocation touches fresh memory, which costs far more than the copy itself on
// a virtual machine whose host backs memory only when first touched (13 ms for the 5.7 MB of
// 10^5 spheres' springs against 0.5 ms for the copy, docs/performance.md).
template <class T>
void reserve_with_room(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 4);
}

}  // namespace

std::vector<Vec3>& ContactHistory::candidate_springs(const CandidatePairs& candidates) {
  if (copied_ && candidates.generation != 0 && candidates.generation == copied_generation_ &&
      by_candidate_.size() == candidates.size()) {
    return by_candidate_;
  }
  release();
  copy_out(candidates);
  return by_candidate_;
}

void ContactHistory::copy_out(const CandidatePairs& candidates) {
  const std::size_t n = candidates.size();
  reserve_with_room(by_candidate_, n);
  reserve_with_room(candidate_slots_, n);
  candidate_slots_.assign(candidates.slot.begin(), candidates.slot.end());
  by_candidate_.resize(n);
  for (std::size_t c = 0; c < n; ++c) by_candidate_[c] = xi_[candidate_slots_[c]];
  copied_generation_ = candidates.generation;
  copied_ = true;
}

void ContactHistory::write_back() const {
  if (!copied_) return;
  for (std::size_t c = 0; c < by_candidate_.size(); ++c)
    xi_[candidate_slots_[c]] = by_candidate_[c];
}

void ContactHistory::release() {
  write_back();
  copied_ = false;
  clean_ = false;
}

void ContactHistory::carry_over(const PairList& old_list, const PairList& new_list,
                                const std::vector<std::uint32_t>& new_index_of_old) {
  release();
  auto now = [&](std::uint32_t old_index) {
    return new_index_of_old.empty() ? old_index : new_index_of_old[old_index];
  };
  // Bucket the springs of the old list by the row (lower current index) that lists them now.
  const std::size_t rows = new_list.rows();
  bucket_start_.assign(rows + 2, 0);
  auto for_each_spring = [&](auto&& visit) {
    for (std::size_t i = 0; i < old_list.rows(); ++i) {
      for (std::uint32_t s = old_list.row_start[i]; s < old_list.row_start[i + 1]; ++s) {
        if (Declared::empty(xi_[s])) continue;
        const std::uint32_t a = now(static_cast<std::uint32_t>(i)), b = now(old_list.partner[s]);
        if (a < b) {
          visit(a, b, xi_[s]);
        } else {
          visit(b, a, Declared::flipped(xi_[s]));
        }
      }
    }
  };
  for_each_spring([&](std::uint32_t row, std::uint32_t, const Vec3&) { ++bucket_start_[row + 2]; });
  for (std::size_t r = 2; r < bucket_start_.size(); ++r) bucket_start_[r] += bucket_start_[r - 1];
  carried_.resize(bucket_start_.back());
  for_each_spring([&](std::uint32_t row, std::uint32_t partner, const Vec3& xi) {
    carried_[bucket_start_[row + 1]++] = Carried{partner, xi};
  });

  next_.assign(new_list.pairs(), Vec3::Zero());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::uint32_t c = bucket_start_[i]; c < bucket_start_[i + 1]; ++c) {
      const auto end = new_list.partner.begin() + new_list.row_start[i + 1];
      const auto found =
          std::find(new_list.partner.begin() + new_list.row_start[i], end, carried_[c].partner);
      // A touching pair is always within the list cutoff, so it is always found.
      if (found != end) next_[found - new_list.partner.begin()] = carried_[c].xi;
    }
  }
  xi_.swap(next_);
}

void ContactHistory::erase_non_candidates(const CandidatePairs& candidates, int threads) {
  if (copied_ && clean_) {
    hand_over(candidates, threads);
  } else {
    // The candidates' springs are copied out, as the force loop will want them, and then every
    // slot is cleared: the copy is written back before the slots are read. Clearing all is a
    // fill; testing each slot for a candidate was a branch as unpredictable as whether the pair
    // is near (it took as long as choosing the candidates, docs/performance.md).
    release();
    copy_out(candidates);
    std::fill(xi_.begin(), xi_.end(), Vec3::Zero());
    // The next hand-over's buffer, written now (a set-up or a rebuild) so that its memory is
    // not touched for the first time in the loop (resize() leaves Eigen vectors unwritten).
    if (handed_.capacity() < by_candidate_.capacity()) {
      handed_.assign(by_candidate_.capacity(), Vec3::Zero());
    }
  }
  clean_ = true;
}

// Old and new candidates are both subsequences of the list in slot order, so one merge of their
// slots hands each new candidate its spring: the old copy's if the slot was a candidate, else
// zero (the slot's value while clean_). The slots of candidates that are no longer ones are
// zeroed, since a reader may have written their springs back. The slots are otherwise left
// alone: where the old way wrote all candidates' springs back, copied the new ones out and
// cleared every slot, this touches the two copies and the few slots that change (at 10^5 spheres,
// some 5 MB instead of 25, docs/performance.md).
void ContactHistory::hand_over(const CandidatePairs& candidates, int threads) {
  const std::size_t n = candidates.size(), old_n = candidate_slots_.size();
  reserve_with_room(handed_, n);
  handed_.resize(n);
  reserve_with_room(candidate_slots_, n);
  candidate_slots_.resize(std::max(n, old_n));  // the old slots are read until all are merged
  const std::uint32_t* const old_slot = candidate_slots_.data();
  const std::uint32_t* const new_slot = candidates.slot.data();
  // Where new candidate c's slot falls among the old ones: each thread merges a run of the new
  // candidates with the old ones of the same slots, so that together they do the one merge.
  auto old_at = [&](std::size_t c) {
    return c >= n ? old_n
                  : static_cast<std::size_t>(
                        std::lower_bound(old_slot, old_slot + old_n, new_slot[c]) - old_slot);
  };
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t c_begin = n * t / team, c_end = n * (t + 1) / team;
    std::size_t o = t == 0 ? 0 : old_at(c_begin);
    const std::size_t o_end = t + 1 == team ? old_n : old_at(c_end);
    for (std::size_t c = c_begin; c < c_end; ++c) {
      const std::uint32_t s = new_slot[c];
      while (o < o_end && old_slot[o] < s) xi_[old_slot[o++]] = Vec3::Zero();
      const bool kept = o < o_end && old_slot[o] == s;
      handed_[c] = kept ? by_candidate_[o] : Vec3::Zero();
      o += kept;
    }
    for (; o < o_end; ++o) xi_[old_slot[o]] = Vec3::Zero();
#pragma omp barrier
    std::copy(new_slot + c_begin, new_slot + c_end, candidate_slots_.begin() + c_begin);
  }
  candidate_slots_.resize(n);
  by_candidate_.swap(handed_);
  copied_generation_ = candidates.generation;
}

std::size_t ContactHistory::nonzero() const {
  write_back();
  return static_cast<std::size_t>(
      std::count_if(xi_.begin(), xi_.end(), [](const Vec3& v) { return !Declared::empty(v); }));
}

}  // namespace flowarrest
