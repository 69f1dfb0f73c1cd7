// Stage 1 of the force loop (contact/pair_forces.hpp): the distance test of the contact
// candidates [start, end), appending the touching ones to the batch's lanes and erasing the
// springs of the others (LAMMPS erases a pair's history when it is apart). The caller keeps
// end - start within the batch's free lanes.
//
// Three versions with the same results, bit for bit (tests/unit/pair_forces_test.cpp):
// - scalar: one candidate at a time, without branching (whether a pair touches is unpredictable
//   in a dense packing): every lane is written and kept by advancing the count;
// - AVX-512, when the compiler targets it (the default build targets the build machine):
//   eight candidates at a time, each sphere's (x, y, z, R) in one load, the touching lanes
//   stored with compress, one store per field for eight candidates where the scalar loop stores
//   every field of every candidate, and the springs of the others zeroed by masked stores where
//   they lie (in candidate order). (Gathering the coordinates instead was slower.)
// - AVX2 (with FMA, without AVX-512): the same four candidates at a time, the kept lanes moved to
//   the front by a looked-up permutation (contact/avx2_lanes.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "contact/avx2_lanes.hpp"
#include "contact/avx512_lanes.hpp"
#include "contact/contact_batch.hpp"
#include "contact/contact_geometry.hpp"
#include "contact/packed_spheres.hpp"
#include "core/types.hpp"
#include "neighbor/candidate_pairs.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest::detail {

// `apart_start`: apart candidates already recorded by the caller in this call.
inline void select_touching_scalar(const Particles& p, const CandidatePairs& candidates,
                                   const std::array<Vec3, image_codes>& shifts, std::size_t start,
                                   std::size_t end, std::vector<Vec3>& springs, ContactBatch& b,
                                   std::size_t apart_start = 0) {
  const Vec3* const position = p.position.data();
  const double* const radius = p.radius.data();
  std::size_t k = b.size, apart = apart_start;
  for (std::size_t c = start; c < end; ++c) {
    const std::uint32_t i = candidates.owner[c], j = candidates.partner[c];
    const std::uint32_t s = static_cast<std::uint32_t>(c);  // the spring's index
    const Vec3 r_ij = position[i] - position[j] - shifts[candidates.image[c]];
    const double r_sq = squared_length(r_ij);
    const bool touching = spheres_overlap(r_sq, radius[i], radius[j]);
    const ContactNormal normal = contact_normal(r_ij, r_sq);
    b.i[k] = i, b.j[k] = j, b.spring[k] = s, b.m_eff[k] = candidates.reduced_mass[c];
    b.rx[k] = r_ij.x(), b.ry[k] = r_ij.y(), b.rz[k] = r_ij.z(), b.r[k] = normal.r;
    b.nx[k] = normal.n.x(), b.ny[k] = normal.n.y(), b.nz[k] = normal.n.z();
    b.apart[apart] = s;
    k += touching;
    apart += !touching;
  }
  b.size = k;
  b.apart_size = apart;
  for (std::size_t a = apart_start; a < apart; ++a) springs[b.apart[a]].setZero();
}

#ifdef FLOWARREST_AVX512_LANES
FLOWARREST_AVX512_BEGIN
// Sets to zero the springs of the lanes in `apart` among eight candidates whose springs (three
// numbers each, in candidate order) start at `springs`: three masked stores of 24 numbers, lane l
// owning numbers 3l to 3l + 2. (Recording the lanes and erasing them after the selection, as the
// scalar version does, cost a compressed store per eight candidates and a loop of dependent
// stores.)
[[gnu::always_inline]] inline void erase_springs(double* springs, __mmask8 apart) {
  // Each bit of `apart` spread to three: bit l to bits 3l, 3l + 1 and 3l + 2.
  std::uint32_t spread = apart;
  spread = (spread | spread << 8) & 0x00F00Fu;
  spread = (spread | spread << 4) & 0x0C30C3u;
  spread = (spread | spread << 2) & 0x249249u;
  spread *= 7u;
  const __m512d zero = _mm512_setzero_pd();
  _mm512_mask_storeu_pd(springs, static_cast<__mmask8>(spread), zero);
  _mm512_mask_storeu_pd(springs + 8, static_cast<__mmask8>(spread >> 8), zero);
  _mm512_mask_storeu_pd(springs + 16, static_cast<__mmask8>(spread >> 16), zero);
}

inline void select_touching_avx512(const Particles& p, const CandidatePairs& candidates,
                                   const std::array<Vec3, image_codes>& shifts,
                                   const PackedSpheres& packed, std::size_t start, std::size_t end,
                                   std::vector<Vec3>& springs, ContactBatch& b) {
  const double* const xyzr = PackedSpheres::numbers(packed.position);
  const std::uint32_t* const owner = candidates.owner.data();
  const std::uint32_t* const partner = candidates.partner.data();
  const std::uint32_t* const image = candidates.image.data();
  double* const spring = springs.data()->data();
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t k = b.size;
  std::size_t c = start;
  for (; c + 8 <= end; c += 8) {
    // Record l: (r_i - r_j - shift, R_i + R_j) of candidate c + l, in the scalar version's order
    // of operations.
    __m256d record[8];
    for (int l = 0; l < 8; ++l) {
      const __m256d ri = _mm256_load_pd(xyzr + 4 * std::size_t(owner[c + l]));
      const __m256d rj = _mm256_load_pd(xyzr + 4 * std::size_t(partner[c + l]));
      const __m256d shift = _mm256_load_pd(packed.shift + 4 * image[c + l]);
      record[l] = _mm256_sub_pd(_mm256_mask_add_pd(_mm256_sub_pd(ri, rj), 0x8, ri, rj), shift);
    }
    const Lanes4 r = transpose_8x4(record);  // r.d: contact distance R_i + R_j
    // squared_length() (contact/contact_geometry.hpp), lane by lane.
    const __m512d r_sq =
        _mm512_fmadd_pd(r.a, r.a, _mm512_fmadd_pd(r.c, r.c, _mm512_mul_pd(r.b, r.b)));
    const __mmask8 touching = _mm512_cmp_pd_mask(r_sq, _mm512_mul_pd(r.d, r.d), _CMP_LT_OQ);
    const __mmask8 not_touching = static_cast<__mmask8>(~touching);
    auto keep_indices = [c](std::uint32_t* lanes, const std::uint32_t* from, __mmask8 mask) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(from + c));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes), _mm256_maskz_compress_epi32(mask, v));
    };
    auto keep = [touching](double* lanes, __m512d v) {
      _mm512_storeu_pd(lanes, _mm512_maskz_compress_pd(touching, v));
    };
    keep_indices(b.i + k, owner, touching);
    keep_indices(b.j + k, partner, touching);
    // The candidates' own indices: their springs' places.
    const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(c)), lane);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.spring + k),
                        _mm256_maskz_compress_epi32(touching, index));
    erase_springs(spring + 3 * c, not_touching);
    keep(b.m_eff + k, _mm512_loadu_pd(candidates.reduced_mass.data() + c));
    keep(b.rx + k, r.a), keep(b.ry + k, r.b), keep(b.rz + k, r.c);
    // contact_normal(), lane by lane.
    const __m512d distance = _mm512_sqrt_pd(r_sq);
    const __m512d inverse = _mm512_div_pd(_mm512_set1_pd(1.0), distance);
    keep(b.r + k, distance), keep(b.nx + k, _mm512_mul_pd(r.a, inverse));
    keep(b.ny + k, _mm512_mul_pd(r.b, inverse)), keep(b.nz + k, _mm512_mul_pd(r.c, inverse));
    k += static_cast<std::size_t>(__builtin_popcount(touching));
  }
  b.size = k;
  b.apart_size = 0;
  // The last few candidates one at a time.
  if (c < end) select_touching_scalar(p, candidates, shifts, c, end, springs, b);
}
FLOWARREST_AVX512_END
#endif

#ifdef FLOWARREST_AVX2_LANES
inline void select_touching_avx2(const Particles& p, const CandidatePairs& candidates,
                                 const std::array<Vec3, image_codes>& shifts,
                                 const PackedSpheres& packed, std::size_t start, std::size_t end,
                                 std::vector<Vec3>& springs, ContactBatch& b) {
  const double* const xyzr = PackedSpheres::numbers(packed.position);
  const std::uint32_t* const owner = candidates.owner.data();
  const std::uint32_t* const partner = candidates.partner.data();
  const std::uint32_t* const image = candidates.image.data();
  std::size_t k = b.size, apart = 0;
  std::size_t c = start;
  for (; c + 4 <= end; c += 4) {
    // Record l: (r_i - r_j - shift, R_i + R_j) of candidate c + l, in the scalar version's order
    // of operations.
    __m256d record[4];
    for (int l = 0; l < 4; ++l) {
      const __m256d ri = _mm256_load_pd(xyzr + 4 * std::size_t(owner[c + l]));
      const __m256d rj = _mm256_load_pd(xyzr + 4 * std::size_t(partner[c + l]));
      const __m256d shift = _mm256_load_pd(packed.shift + 4 * image[c + l]);
      record[l] =
          _mm256_sub_pd(_mm256_blend_pd(_mm256_sub_pd(ri, rj), _mm256_add_pd(ri, rj), 0x8), shift);
    }
    // Transposed: one vector per component, the candidates in order.
    const __m256d xz01 = _mm256_unpacklo_pd(record[0], record[1]);
    const __m256d yd01 = _mm256_unpackhi_pd(record[0], record[1]);
    const __m256d xz23 = _mm256_unpacklo_pd(record[2], record[3]);
    const __m256d yd23 = _mm256_unpackhi_pd(record[2], record[3]);
    const __m256d x = _mm256_permute2f128_pd(xz01, xz23, 0x20);
    const __m256d z = _mm256_permute2f128_pd(xz01, xz23, 0x31);
    const __m256d y = _mm256_permute2f128_pd(yd01, yd23, 0x20);
    const __m256d d = _mm256_permute2f128_pd(yd01, yd23, 0x31);  // contact distance R_i + R_j
    // squared_length() (contact/contact_geometry.hpp), lane by lane.
    const __m256d r_sq = _mm256_fmadd_pd(x, x, _mm256_fmadd_pd(z, z, _mm256_mul_pd(y, y)));
    const int touching = _mm256_movemask_pd(_mm256_cmp_pd(r_sq, _mm256_mul_pd(d, d), _CMP_LT_OQ));
    const int not_touching = ~touching & 0xF;
    store_kept(b.i + k, owner + c, touching);
    store_kept(b.j + k, partner + c, touching);
    // The candidates' own indices: their springs' places.
    const std::uint32_t index[4] = {
        static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(c + 1),
        static_cast<std::uint32_t>(c + 2), static_cast<std::uint32_t>(c + 3)};
    store_kept(b.spring + k, index, touching);
    store_kept(b.apart + apart, index, not_touching);
    store_kept(b.m_eff + k, _mm256_loadu_pd(candidates.reduced_mass.data() + c), touching);
    store_kept(b.rx + k, x, touching), store_kept(b.ry + k, y, touching);
    store_kept(b.rz + k, z, touching);
    // contact_normal(), lane by lane.
    const __m256d distance = _mm256_sqrt_pd(r_sq);
    const __m256d inverse = _mm256_div_pd(_mm256_set1_pd(1.0), distance);
    store_kept(b.r + k, distance, touching);
    store_kept(b.nx + k, _mm256_mul_pd(x, inverse), touching);
    store_kept(b.ny + k, _mm256_mul_pd(y, inverse), touching);
    store_kept(b.nz + k, _mm256_mul_pd(z, inverse), touching);
    k += static_cast<std::size_t>(__builtin_popcount(touching));
    apart += static_cast<std::size_t>(__builtin_popcount(not_touching));
  }
  b.size = k;
  b.apart_size = apart;
  for (std::size_t a = 0; a < apart; ++a) springs[b.apart[a]].setZero();
  // The last few candidates one at a time.
  if (c < end) select_touching_scalar(p, candidates, shifts, c, end, springs, b, apart);
}
#endif

inline void select_touching(const Particles& p, const CandidatePairs& candidates,
                            const std::array<Vec3, image_codes>& shifts,
                            [[maybe_unused]] const PackedSpheres& packed, std::size_t start,
                            std::size_t end, std::vector<Vec3>& springs, ContactBatch& b) {
#if defined(FLOWARREST_AVX512_LANES)
  if (packed.positions)
    return select_touching_avx512(p, candidates, shifts, packed, start, end, springs, b);
#elif defined(FLOWARREST_AVX2_LANES)
  if (packed.positions)
    return select_touching_avx2(p, candidates, shifts, packed, start, end, springs, b);
#endif
  select_touching_scalar(p, candidates, shifts, start, end, springs, b);
}

}  // namespace flowarrest::detail
