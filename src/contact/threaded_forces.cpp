#include "contact/threaded_forces.hpp"

#include <string>

#include "core/errors.hpp"

namespace flowarrest {

void ThreadedForces::prepare(const CandidatePairs& candidates, std::size_t particles,
                             std::size_t slots) {
  if (2 * slots + 1 > UINT32_MAX) {
    throw SimulationError("threaded contact forces: " + std::to_string(slots) +
                          " listed pairs exceed the 32-bit slot index");
  }
  if (results_.size() != slots) {
    results_.assign(slots, SlotResult{Vec3::Zero(), {Vec3::Zero(), Vec3::Zero()}});
  }
  if (generation_ == candidates.generation && start_.size() == particles + 1) return;
  // Counting sort of the candidates by sphere, each sphere's in the candidates' order (and, for a
  // pair of a sphere with its own image, the owner's entry first, as the one-thread loop adds).
  start_.assign(particles + 1, 0);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    ++start_[candidates.owner[c] + 1];
    ++start_[candidates.partner[c] + 1];
  }
  for (std::size_t i = 0; i < particles; ++i) start_[i + 1] += start_[i];
  entries_.resize(start_[particles]);
  std::vector<std::uint32_t> next(start_.begin(), start_.end() - 1);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const std::uint32_t s = candidates.slot[c];
    entries_[next[candidates.owner[c]]++] = 2 * s;
    entries_[next[candidates.partner[c]]++] = 2 * s + 1;
  }
  generation_ = candidates.generation;
}

void ThreadedForces::store(const detail::ContactBatch& b, std::vector<Vec3>& springs) {
  for (std::size_t k = 0; k < b.size; ++k) {
    const std::uint32_t s = b.slot[k];
    results_[s] =
        SlotResult{Vec3(b.fx[k], b.fy[k], b.fz[k]),
                   {Vec3(b.tix[k], b.tiy[k], b.tiz[k]), Vec3(b.tjx[k], b.tjy[k], b.tjz[k])}};
    springs[s] = Vec3(b.xix[k], b.xiy[k], b.xiz[k]);
  }
}

void ThreadedForces::clear_apart(const detail::ContactBatch& b) {
  for (std::size_t a = 0; a < b.apart_size; ++a) {
    const std::uint32_t s = b.apart[a];
    results_[s] = SlotResult{Vec3::Zero(), {Vec3::Zero(), Vec3::Zero()}};
  }
}

void ThreadedForces::gather(Particles& p) const {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::uint32_t e = start_[i]; e < start_[i + 1]; ++e) {
      const std::uint32_t s = entries_[e] >> 1, partner = entries_[e] & 1;
      // Subtracting and adding the negation are the same IEEE operation.
      const SlotResult& r = results_[s];
      f += (partner ? -1.0 : 1.0) * r.force;
      t += r.torque[partner];
    }
    p.force[i] = f;
    p.torque[i] = t;
  }
}

}  // namespace flowarrest
