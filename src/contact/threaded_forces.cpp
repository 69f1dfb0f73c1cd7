#include "contact/threaded_forces.hpp"

#include <algorithm>

#include "core/chunks.hpp"

namespace flowarrest {

void ThreadedForces::prepare(const CandidatePairs& candidates, std::size_t particles,
                             const std::vector<std::size_t>& bounds, int team) {
  const std::size_t chunks = chunk_count(particles);
  // Thread t's rows start at its first sphere, where a block starts (the blocks are cut there).
  first_block_.assign(team + 1, bounds.size() - 1);
  for (int t = 0; t < team; ++t) {
    const std::uint32_t first_row =
        static_cast<std::uint32_t>(std::min(particles, first_chunk(chunks, team, t) * chunk_size));
    const std::size_t first_candidate = static_cast<std::size_t>(
        std::lower_bound(candidates.owner.begin(), candidates.owner.end(), first_row) -
        candidates.owner.begin());
    first_block_[t] = static_cast<std::size_t>(
        std::lower_bound(bounds.begin(), bounds.end(), first_candidate) - bounds.begin());
  }
  if (generation_ == candidates.generation && team_ == team && particles_ == particles) return;

  // The thread of each sphere, and each thread's pairs from earlier threads' rows.
  std::vector<std::int32_t> chunk_thread(chunks);
  for (int t = 0; t < team; ++t) {
    for (std::size_t c = first_chunk(chunks, team, t); c < first_chunk(chunks, team, t + 1); ++c) {
      chunk_thread[c] = t;
    }
  }
  crossing_index_.assign(team, {});
  clean_chunk_.assign(chunks, 1);
  for (int t = 0; t < team; ++t) {
    for (std::size_t c = bounds[first_block_[t]]; c < bounds[first_block_[t + 1]]; ++c) {
      const std::uint32_t j = candidates.partner[c];
      const std::int32_t u = chunk_thread[j / chunk_size];
      if (u == t) continue;
      // Both threads read both spheres.
      crossing_index_[u].push_back(static_cast<std::uint32_t>(c));
      clean_chunk_[candidates.owner[c] / chunk_size] = 0;
      clean_chunk_[j / chunk_size] = 0;
    }
  }
  crossing_.assign(team, {});
  crossing_springs_.assign(team, {});
  for (int u = 0; u < team; ++u) {
    const std::vector<std::uint32_t>& index = crossing_index_[u];
    CandidatePairs& pairs = crossing_[u];
    pairs.resize(index.size());
    for (std::size_t k = 0; k < index.size(); ++k) {
      const std::uint32_t c = index[k];
      pairs.owner[k] = candidates.owner[c], pairs.partner[k] = candidates.partner[c];
      pairs.slot[k] = candidates.slot[c], pairs.image[k] = candidates.image[c];
      pairs.reduced_mass[k] = candidates.reduced_mass[c];
    }
    crossing_springs_[u].resize(index.size());
  }
  generation_ = candidates.generation;
  team_ = team;
  particles_ = particles;
}

void ThreadedForces::take_springs(int t, const std::vector<Vec3>& springs) {
  const std::vector<std::uint32_t>& index = crossing_index_[t];
  std::vector<Vec3>& copy = crossing_springs_[t];
  for (std::size_t k = 0; k < index.size(); ++k) copy[k] = springs[index[k]];
}

}  // namespace flowarrest
