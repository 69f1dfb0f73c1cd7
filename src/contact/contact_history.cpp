#include "contact/contact_history.hpp"

#include <cassert>

namespace flowarrest {

void ContactHistory::carry_over(const PairList& old_list, const PairList& new_list,
                                const Particles& particles) {
  scratch_.assign(new_list.pairs(), Vec3::Zero());
  const std::size_t rows = std::min(old_list.rows(), new_list.rows());
  for (std::size_t i = 0; i < rows; ++i) {
    const std::uint32_t new_begin = new_list.row_start[i], new_end = new_list.row_start[i + 1];
    for (std::uint32_t o = old_list.row_start[i]; o < old_list.row_start[i + 1]; ++o) {
      const Vec3& xi = xi_[o];
      if (xi.x() == 0.0 && xi.y() == 0.0 && xi.z() == 0.0) continue;
      const std::int64_t partner_id = particles.id[old_list.partner[o]];
      for (std::uint32_t s = new_begin; s < new_end; ++s) {
        if (particles.id[new_list.partner[s]] == partner_id) {
          scratch_[s] = xi;
          break;
        }
      }
    }
  }
  xi_.swap(scratch_);
}

std::size_t ContactHistory::nonzero() const {
  std::size_t count = 0;
  for (const Vec3& xi : xi_) count += (xi.x() != 0.0 || xi.y() != 0.0 || xi.z() != 0.0);
  return count;
}

}  // namespace flowarrest
