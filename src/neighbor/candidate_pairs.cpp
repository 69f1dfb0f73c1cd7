#include "neighbor/candidate_pairs.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <string>

#include "contact/avx512_lanes.hpp"
#include "contact/contact_geometry.hpp"
#include "core/chunks.hpp"
#include "core/errors.hpp"

namespace flowarrest {

namespace detail {

NearPairTest::NearPairTest(const Box& box, const Particles& particles, const PairList& list,
                           double gap)
    : position(particles.position.data()),
      radius(particles.radius.data()),
      mass(particles.mass.data()),
      owner(list.owner.data()),
      partner(list.partner.data()),
      image(list.image.data()),
      shifts(image_shifts(box)),
      gap(gap) {}

std::size_t choose_near_scalar(const NearPairTest& t, std::size_t begin, std::size_t end,
                               std::size_t k, CandidatePairs& candidates) {
  // Written unconditionally and kept by advancing the count: whether a pair is near is as
  // unpredictable as whether it touches.
  for (std::size_t s = begin; s < end; ++s) {
    const std::uint32_t i = t.owner[s], j = t.partner[s];
    const double reach = t.radius[i] + t.radius[j] + t.gap;
    const Vec3 r_ij = t.position[i] - t.position[j] - t.shifts[t.image[s]];
    candidates.owner[k] = i, candidates.partner[k] = j;
    candidates.slot[k] = static_cast<std::uint32_t>(s), candidates.image[k] = t.image[s];
    candidates.reduced_mass[k] = t.mass[i] * t.mass[j] / (t.mass[i] + t.mass[j]);
    k += squared_length(r_ij) < reach * reach;
  }
  return k;
}

#ifdef FLOWARREST_AVX512_LANES
FLOWARREST_AVX512_BEGIN
std::size_t choose_near_avx512(const NearPairTest& t, std::size_t begin, std::size_t end,
                               std::size_t k, CandidatePairs& candidates) {
  alignas(32) double shift[image_codes][4];
  for (int c = 0; c < image_codes; ++c) {
    for (int d = 0; d < 3; ++d) shift[c][d] = t.shifts[c][d];
    shift[c][3] = 0.0;
  }
  const double* const xyz = t.position->data();
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d gap = _mm512_set1_pd(t.gap);
  std::size_t s = begin;
  for (; s + 8 <= end; s += 8) {
    // Record l: r_i - r_j - shift of pair s + l, in the scalar version's order of operations
    // (the positions' three numbers by masked loads; a fourth of zero).
    __m256d record[8];
    for (int l = 0; l < 8; ++l) {
      const __m256d ri = _mm256_maskz_loadu_pd(0x7, xyz + 3 * std::size_t(t.owner[s + l]));
      const __m256d rj = _mm256_maskz_loadu_pd(0x7, xyz + 3 * std::size_t(t.partner[s + l]));
      record[l] = _mm256_sub_pd(_mm256_sub_pd(ri, rj), _mm256_load_pd(shift[t.image[s + l]]));
    }
    const Lanes4 r = transpose_8x4(record);
    const __m256i owners = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.owner + s));
    const __m256i partners = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t.partner + s));
    const __m256i images =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(t.image + s)));
    const __m512d reach = _mm512_add_pd(_mm512_add_pd(_mm512_i32gather_pd(owners, t.radius, 8),
                                                      _mm512_i32gather_pd(partners, t.radius, 8)),
                                        gap);
    // squared_length() (contact/contact_geometry.hpp), lane by lane.
    const __m512d r_sq =
        _mm512_fmadd_pd(r.a, r.a, _mm512_fmadd_pd(r.c, r.c, _mm512_mul_pd(r.b, r.b)));
    const __mmask8 near = _mm512_cmp_pd_mask(r_sq, _mm512_mul_pd(reach, reach), _CMP_LT_OQ);
    const __m512d m_i = _mm512_i32gather_pd(owners, t.mass, 8);
    const __m512d m_j = _mm512_i32gather_pd(partners, t.mass, 8);
    auto keep = [near, k](std::vector<std::uint32_t>& lanes, __m256i v) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes.data() + k),
                          _mm256_maskz_compress_epi32(near, v));
    };
    keep(candidates.owner, owners);
    keep(candidates.partner, partners);
    keep(candidates.slot, _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(s)), lane));
    keep(candidates.image, images);
    _mm512_storeu_pd(candidates.reduced_mass.data() + k,
                     _mm512_maskz_compress_pd(
                         near, _mm512_div_pd(_mm512_mul_pd(m_i, m_j), _mm512_add_pd(m_i, m_j))));
    k += static_cast<std::size_t>(__builtin_popcount(near));
  }
  // The last few pairs one at a time.
  return choose_near_scalar(t, s, end, k, candidates);
}
FLOWARREST_AVX512_END
#endif

}  // namespace detail

namespace {

std::size_t choose_near(const detail::NearPairTest& test, std::size_t begin, std::size_t end,
                        std::size_t k, CandidatePairs& candidates) {
#ifdef FLOWARREST_AVX512_LANES
  return detail::choose_near_avx512(test, begin, end, k, candidates);
#else
  return detail::choose_near_scalar(test, begin, end, k, candidates);
#endif
}

// Moves the candidates [from, from + count) to [to, to + count), to <= from.
void move_down(CandidatePairs& c, std::size_t from, std::size_t to, std::size_t count) {
  auto move = [&](auto& lanes) {
    std::memmove(lanes.data() + to, lanes.data() + from, count * sizeof(lanes[0]));
  };
  move(c.owner), move(c.partner), move(c.slot), move(c.image), move(c.reduced_mass);
}

}  // namespace

void choose_candidates(const Box& box, const Particles& particles, const PairList& list, double gap,
                       CandidatePairs& candidates, int threads) {
  const std::size_t pairs = list.pairs();
  if (list.owner.size() != pairs || list.image.size() != pairs) {
    throw SimulationError("contact candidates: " + std::to_string(list.owner.size()) +
                          " pair owners and " + std::to_string(list.image.size()) + " images for " +
                          std::to_string(pairs) + " listed pairs");
  }
  // Room for every pair: the loops write each pair's lanes before they know whether to keep it.
  candidates.resize(pairs);
  const detail::NearPairTest test(box, particles, list, gap);
  const std::size_t rows = list.rows(), chunks = chunk_count(rows);
  if (threads <= 1 || chunks <= 1) {
    candidates.resize(choose_near(test, 0, pairs, 0, candidates));
  } else {
    // Each thread chooses among the rows of its own chunks of spheres (whose positions it has
    // just moved), packing its near pairs from the start of its rows' pairs; then, in thread
    // order, each moves its pairs down behind those of the threads before it. The near pairs
    // and their order do not depend on where a pass starts and ends (the two versions above
    // agree bit for bit), so the candidates are those of one pass on any number of threads.
    std::vector<std::size_t> kept(static_cast<std::size_t>(threads), 0);
#pragma omp parallel num_threads(threads)
    {
      const int team = omp_get_num_threads(), t = omp_get_thread_num();
      auto first_pair = [&](int thread) {
        return std::size_t{
            list.row_start[std::min(rows, first_chunk(chunks, team, thread) * chunk_size)]};
      };
      const std::size_t begin = first_pair(t), end = first_pair(t + 1);
      kept[t] = choose_near(test, begin, end, begin, candidates) - begin;
#pragma omp barrier
#pragma omp for ordered schedule(static, 1)
      for (int u = 0; u < team; ++u) {
#pragma omp ordered
        {
          // Iteration u runs on thread u (static schedule, one iteration each).
          std::size_t to = 0;
          for (int v = 0; v < u; ++v) to += kept[v];
          if (to != begin) move_down(candidates, begin, to, kept[u]);
        }
      }
    }
    std::size_t total = 0;
    for (std::size_t k : kept) total += k;
    candidates.resize(total);
  }
  static std::atomic<std::uint64_t> choices{0};
  candidates.generation = ++choices;
}

CandidatePairs all_listed_pairs(const Box& box, const Particles& particles, const PairList& list) {
  CandidatePairs all;
  choose_candidates(box, particles, list, std::numeric_limits<double>::infinity(), all);
  return all;
}

}  // namespace flowarrest
