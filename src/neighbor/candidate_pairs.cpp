#include "neighbor/candidate_pairs.hpp"

#include <atomic>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

void choose_candidates(const Box& box, const Particles& particles, const PairList& list, double gap,
                       CandidatePairs& candidates) {
  const auto shifts = image_shifts(box);
  const std::size_t pairs = list.pairs();
  if (list.owner.size() != pairs || list.image.size() != pairs) {
    throw SimulationError("contact candidates: " + std::to_string(list.owner.size()) +
                          " pair owners and " + std::to_string(list.image.size()) + " images for " +
                          std::to_string(pairs) + " listed pairs");
  }
  // Written unconditionally and kept by advancing the count: whether a pair is near is as
  // unpredictable as whether it touches.
  candidates.resize(pairs);
  const Vec3* const position = particles.position.data();
  const double* const radius = particles.radius.data();
  const double* const mass = particles.mass.data();
  std::size_t k = 0;
  for (std::size_t s = 0; s < pairs; ++s) {
    const std::uint32_t i = list.owner[s], j = list.partner[s];
    const double reach = radius[i] + radius[j] + gap;
    const Vec3 r_ij = position[i] - position[j] - shifts[list.image[s]];
    candidates.owner[k] = i, candidates.partner[k] = j;
    candidates.slot[k] = static_cast<std::uint32_t>(s), candidates.image[k] = list.image[s];
    candidates.reduced_mass[k] = mass[i] * mass[j] / (mass[i] + mass[j]);
    k += r_ij.squaredNorm() < reach * reach;
  }
  candidates.resize(k);
  static std::atomic<std::uint64_t> choices{0};
  candidates.generation = ++choices;
}

CandidatePairs all_listed_pairs(const Box& box, const Particles& particles, const PairList& list) {
  CandidatePairs all;
  choose_candidates(box, particles, list, std::numeric_limits<double>::infinity(), all);
  return all;
}

}  // namespace flowarrest
