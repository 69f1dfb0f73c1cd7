#include "contact/threaded_forces.hpp"

#include "contact/contact_geometry.hpp"

namespace flowarrest {

void ThreadedForces::prepare(const CandidatePairs& candidates, std::size_t particles,
                             const std::vector<std::size_t>& bounds, int team) {
  const std::size_t blocks = bounds.size() - 1;
  const std::size_t total = bounds[blocks] - bounds[0];
  // Thread t's run ends at the first block boundary at or after t + 1 team-th of the candidates.
  first_block_.assign(team + 1, 0);
  std::size_t b = 0;
  for (int t = 1; t < team; ++t) {
    const std::size_t target = bounds[0] + total * static_cast<std::size_t>(t) / team;
    while (b < blocks && bounds[b] < target) ++b;
    first_block_[t] = b;
  }
  first_block_[team] = blocks;
  if (kept_.size() != static_cast<std::size_t>(team)) {
    kept_.assign(team, std::vector<std::vector<Kept>>(team));
  }
  if (generation_ == candidates.generation && team_ == team && claimed_blocks_ == first_block_ &&
      at_once_.size() == particles) {
    return;
  }
  const std::size_t chunks = chunk_count(particles);
  chunk_thread_.resize(chunks);
  for (int t = 0; t < team; ++t) {
    for (std::size_t c = first_chunk(chunks, team, t); c < first_chunk(chunks, team, t + 1); ++c) {
      chunk_thread_[c] = t;
    }
  }
  // The threads' candidates are visited in thread order: the first to hold a sphere is the first
  // to add to its sums. Where that is not the sphere's own thread, all its results are kept.
  constexpr std::int32_t none = -1, unclaimed = -2;
  at_once_.assign(particles, unclaimed);
  for (int t = 0; t < team; ++t) {
    for (std::size_t c = bounds[first_block_[t]]; c < bounds[first_block_[t + 1]]; ++c) {
      for (const std::uint32_t s : {candidates.owner[c], candidates.partner[c]}) {
        if (at_once_[s] == unclaimed) at_once_[s] = chunk_thread_[s / chunk_size] == t ? t : none;
      }
    }
  }
  generation_ = candidates.generation;
  team_ = team;
  claimed_blocks_ = first_block_;
}

void ThreadedForces::add(int t, const detail::ContactBatch& b, Particles& p,
                         [[maybe_unused]] detail::PackedSpheres& packed,
                         std::vector<Vec3>& springs) {
#ifdef FLOWARREST_AVX512_LANES
  if (packed.sums) return add_packed(t, b, packed, springs);
#endif
  for (std::size_t k = 0; k < b.size; ++k) {
    const Vec3 f(b.fx[k], b.fy[k], b.fz[k]);
    // The owner's results first, as the one-thread loop adds them (a sphere paired with its own
    // image is both). Adding the negated force is the same IEEE operation as subtracting it.
    const Vec3 torque(b.tx[k], b.ty[k], b.tz[k]);
    add_one(t, b.i[k], f, contact_torque(b.radius_i[k], torque), p);
    add_one(t, b.j[k], -f, contact_torque(b.radius_j[k], torque), p);
    springs[b.spring[k]] = Vec3(b.xix[k], b.xiy[k], b.xiz[k]);
  }
}

#ifdef FLOWARREST_AVX512_LANES
FLOWARREST_AVX512_BEGIN
void ThreadedForces::add_packed(int t, const detail::ContactBatch& b, detail::PackedSpheres& packed,
                                std::vector<Vec3>& springs) {
  double* const sums = detail::PackedSpheres::numbers(packed.force_torque);
  double* const spring = springs.data()->data();
  for (std::size_t k = 0; k < b.size; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    // The same operations as the scalar add(): the force added to i and subtracted from j (the
    // same IEEE operation as adding its negation), contact_torque()'s products rounded (the asm
    // keeps them from being fused into the adds). Each sphere's add-or-keep is written out: one
    // helper for both (called with the force sign-flipped for j) gave the same numbers 5% slower
    // (docs/performance.md).
    const __m256d f = _mm256_setr_pd(b.fx[k], b.fy[k], b.fz[k], 0.0);
    const __m256d per_radius = _mm256_setr_pd(b.tx[k], b.ty[k], b.tz[k], 0.0);
    __m256d ti = _mm256_mul_pd(_mm256_broadcast_sd(b.radius_i + k), per_radius);
    __m256d tj = _mm256_mul_pd(_mm256_broadcast_sd(b.radius_j + k), per_radius);
    asm("" : "+v"(ti), "+v"(tj));
    if (at_once_[i] == t) {
      detail::add_to_sums(sums + 8 * std::size_t(i), f, ti);
    } else {
      const Vec3 torque_per_radius(b.tx[k], b.ty[k], b.tz[k]);
      keep(t, i, Vec3(b.fx[k], b.fy[k], b.fz[k]), contact_torque(b.radius_i[k], torque_per_radius));
    }
    if (at_once_[j] == t) {
      detail::add_to_sums(sums + 8 * std::size_t(j), detail::negated(f), tj);
    } else {
      const Vec3 torque_per_radius(b.tx[k], b.ty[k], b.tz[k]);
      keep(t, j, -Vec3(b.fx[k], b.fy[k], b.fz[k]),
           contact_torque(b.radius_j[k], torque_per_radius));
    }
    // Three numbers: the masked lane is not written, so the neighbouring spring stays as it is.
    _mm256_mask_storeu_pd(spring + 3 * std::size_t(b.spring[k]), 0x7,
                          _mm256_setr_pd(b.xix[k], b.xiy[k], b.xiz[k], 0.0));
  }
}
FLOWARREST_AVX512_END
#endif

void ThreadedForces::add_kept(int t, Particles& p) {
  // In thread order: a sphere's results from an earlier thread are earlier terms of its sum.
  for (int from = 0; from < team_; ++from) {
    std::vector<Kept>& kept = kept_[from][t];
    for (const Kept& k : kept) {
      p.force[k.sphere] += k.force;
      p.torque[k.sphere] += k.torque;
    }
    kept.clear();
  }
}

}  // namespace flowarrest
