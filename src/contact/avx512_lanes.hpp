// AVX-512 helpers of the force loop's vectorised stages (contact/select_touching.hpp,
// contact/gather_inputs.hpp, contact/scatter_results.hpp): eight pairs' four-number records,
// computed in 256-bit vectors, are turned into four 512-bit vectors of eight lanes, one per
// component, in pair order, and back.
#pragma once

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define FLOWARREST_AVX512_LANES 1

// GCC 12's AVX-512 intrinsics pass an undefined vector as the unused source of unmasked
// operations, which -Wmaybe-uninitialized reports where they are inlined (GCC bug 105593, fixed
// in GCC 13). Files using them wrap their AVX-512 code in these. (Clang knows no such warning.)
#if defined(__clang__)
#define FLOWARREST_AVX512_BEGIN
#define FLOWARREST_AVX512_END
#else
#define FLOWARREST_AVX512_BEGIN                                                              \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"") \
      _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")
#define FLOWARREST_AVX512_END _Pragma("GCC diagnostic pop")
#endif

namespace flowarrest::detail {

FLOWARREST_AVX512_BEGIN

struct Lanes4 {
  __m512d a, b, c, d;  // the records' first, second, third and fourth numbers
};

inline Lanes4 transpose_8x4(const __m256d (&r)[8]) {
  auto halves = [](__m256d low, __m256d high) {
    return _mm512_shuffle_f64x2(_mm512_zextpd256_pd512(low), _mm512_zextpd256_pd512(high), 0x44);
  };
  // z_l = (r_l, r_{l+4}); the unpacks interleave two records per 128-bit lane, the permutes put
  // the lanes in record order.
  const __m512d z0 = halves(r[0], r[4]), z1 = halves(r[1], r[5]);
  const __m512d z2 = halves(r[2], r[6]), z3 = halves(r[3], r[7]);
  const __m512d ac01 = _mm512_unpacklo_pd(z0, z1), bd01 = _mm512_unpackhi_pd(z0, z1);
  const __m512d ac23 = _mm512_unpacklo_pd(z2, z3), bd23 = _mm512_unpackhi_pd(z2, z3);
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  return Lanes4{
      _mm512_permutex2var_pd(ac01, first, ac23), _mm512_permutex2var_pd(bd01, first, bd23),
      _mm512_permutex2var_pd(ac01, second, ac23), _mm512_permutex2var_pd(bd01, second, bd23)};
}

// The inverse: record l of `lanes` into r[l].
inline void untranspose_8x4(const Lanes4& lanes, __m256d (&r)[8]) {
  // ab_even = (a0 b0 a2 b2 a4 b4 a6 b6), ab_odd = (a1 b1 a3 b3 ...), and so for c, d; the
  // permutes pair them into two records per vector.
  const __m512d ab_even = _mm512_unpacklo_pd(lanes.a, lanes.b);
  const __m512d ab_odd = _mm512_unpackhi_pd(lanes.a, lanes.b);
  const __m512d cd_even = _mm512_unpacklo_pd(lanes.c, lanes.d);
  const __m512d cd_odd = _mm512_unpackhi_pd(lanes.c, lanes.d);
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
  const __m512i second = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  const __m512d r02 = _mm512_permutex2var_pd(ab_even, first, cd_even);
  const __m512d r46 = _mm512_permutex2var_pd(ab_even, second, cd_even);
  const __m512d r13 = _mm512_permutex2var_pd(ab_odd, first, cd_odd);
  const __m512d r57 = _mm512_permutex2var_pd(ab_odd, second, cd_odd);
  r[0] = _mm512_castpd512_pd256(r02), r[2] = _mm512_extractf64x4_pd(r02, 1);
  r[1] = _mm512_castpd512_pd256(r13), r[3] = _mm512_extractf64x4_pd(r13, 1);
  r[4] = _mm512_castpd512_pd256(r46), r[6] = _mm512_extractf64x4_pd(r46, 1);
  r[5] = _mm512_castpd512_pd256(r57), r[7] = _mm512_extractf64x4_pd(r57, 1);
}

// -v, exactly (the sign bits flipped).
inline __m256d negated(__m256d v) {
  return _mm256_xor_pd(v, _mm256_set1_pd(-0.0));
}

// Adds (force, torque), four numbers each, into the eight-number record at `sums` (64-byte
// aligned; a sphere's packed sums, contact/packed_spheres.hpp): one load, add and store.
[[gnu::always_inline]] inline void add_to_sums(double* sums, __m256d force, __m256d torque) {
  const __m512d record = _mm512_insertf64x4(_mm512_castpd256_pd512(force), torque, 1);
  _mm512_store_pd(sums, _mm512_add_pd(_mm512_load_pd(sums), record));
}

FLOWARREST_AVX512_END

}  // namespace flowarrest::detail

#endif
