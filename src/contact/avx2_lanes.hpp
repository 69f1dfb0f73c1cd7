// AVX2 helpers of the force loop's selection and gather (contact/select_touching.hpp,
// contact/gather_inputs.hpp), for machines with
// AVX2 and FMA but without AVX-512 (the AVX-512 stages are preferred where both exist). AVX2 has
// no compress instruction: the kept lanes of four are moved to the front by a permutation looked
// up from the four-bit mask of the lanes to keep.
#pragma once

#if defined(__AVX2__) && defined(__FMA__) && !(defined(__AVX512F__) && defined(__AVX512VL__))
#include <immintrin.h>

#include <cstdint>
#define FLOWARREST_AVX2_LANES 1

namespace flowarrest::detail {

// For each mask of four lanes, the 32-bit lane indices that bring the kept lanes to the front
// (the rest after them): of four 32-bit lanes (`narrow`, in the low half) and of four 64-bit
// lanes as eight 32-bit halves (`wide`).
struct CompressTables {
  alignas(32) std::int32_t narrow[16][8];
  alignas(32) std::int32_t wide[16][8];
};

constexpr CompressTables make_compress_tables() {
  CompressTables t{};
  for (int mask = 0; mask < 16; ++mask) {
    int order[4] = {0, 0, 0, 0}, n = 0;
    for (int l = 0; l < 4; ++l) {
      if (mask & (1 << l)) order[n++] = l;
    }
    for (int l = 0; l < 4; ++l) {
      if (!(mask & (1 << l))) order[n++] = l;
    }
    for (int l = 0; l < 4; ++l) {
      t.narrow[mask][l] = order[l];
      t.narrow[mask][l + 4] = l + 4;
      t.wide[mask][2 * l] = 2 * order[l];
      t.wide[mask][2 * l + 1] = 2 * order[l] + 1;
    }
  }
  return t;
}

inline constexpr CompressTables compress_tables = make_compress_tables();

// Stores the kept lanes of four 32-bit indices (from[0..3]) at `to`, first; writes four lanes.
inline void store_kept(std::uint32_t* to, const std::uint32_t* from, int mask) {
  const __m256i v = _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(from)));
  const __m256i order =
      _mm256_load_si256(reinterpret_cast<const __m256i*>(compress_tables.narrow[mask]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(to),
                   _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(v, order)));
}

// Stores the kept lanes of four doubles at `to`, first; writes four lanes.
inline void store_kept(double* to, __m256d v, int mask) {
  const __m256i order =
      _mm256_load_si256(reinterpret_cast<const __m256i*>(compress_tables.wide[mask]));
  _mm256_storeu_pd(to, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), order)));
}

// Four records of four numbers (one per lane, in lane order) stored as four-lane fields, the
// first component at `a`, ..., the fourth at `d` (not stored if null); the fields 32-byte aligned.
inline void store_transposed(const __m256d record[4], double* a, double* b, double* c, double* d) {
  const __m256d ac01 = _mm256_unpacklo_pd(record[0], record[1]);  // a0 a1 c0 c1
  const __m256d bd01 = _mm256_unpackhi_pd(record[0], record[1]);
  const __m256d ac23 = _mm256_unpacklo_pd(record[2], record[3]);
  const __m256d bd23 = _mm256_unpackhi_pd(record[2], record[3]);
  _mm256_store_pd(a, _mm256_permute2f128_pd(ac01, ac23, 0x20));
  _mm256_store_pd(b, _mm256_permute2f128_pd(bd01, bd23, 0x20));
  _mm256_store_pd(c, _mm256_permute2f128_pd(ac01, ac23, 0x31));
  if (d) _mm256_store_pd(d, _mm256_permute2f128_pd(bd01, bd23, 0x31));
}

}  // namespace flowarrest::detail
#endif
