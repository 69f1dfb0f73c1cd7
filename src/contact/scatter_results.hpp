// Stage 3 of the force loop (contact/pair_forces.hpp): adds each touching pair's force and
// torques to both spheres, in lane order, and stores its spring back.
//
// Two versions with the same results, bit for bit (tests/unit/pair_forces_test.cpp): scalar,
// into the particles' force and torque; and AVX-512 (when the compiler targets it and the system
// is small enough, see PackedSpheres::sums), into the packed sums of contact/packed_spheres.hpp
// (a sphere's force and torque in one 64-byte record), one 512-bit load, add and store per sphere
// and pair, the lanes turned back into per-pair records eight at a time. The sums are the same
// additions in the same order either way.
#pragma once

#include <cstddef>
#include <vector>

#include "contact/avx512_lanes.hpp"
#include "contact/contact_batch.hpp"
#include "contact/packed_spheres.hpp"
#include "core/types.hpp"
#include "particles/particles.hpp"

namespace flowarrest::detail {

inline void scatter_results_scalar(const ContactBatch& b, Particles& p,
                                   std::vector<Vec3>& springs) {
  for (std::size_t k = 0; k < b.size; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    const Vec3 f(b.fx[k], b.fy[k], b.fz[k]);
    p.force[i] += f;
    p.force[j] -= f;
    const Vec3 t(b.tx[k], b.ty[k], b.tz[k]);
    p.torque[i] += contact_torque(b.radius_i[k], t);
    p.torque[j] += contact_torque(b.radius_j[k], t);
    springs[b.spring[k]] = Vec3(b.xix[k], b.xiy[k], b.xiz[k]);
  }
}

#ifdef FLOWARREST_AVX512_LANES
FLOWARREST_AVX512_BEGIN
inline void scatter_results_avx512(const ContactBatch& b, PackedSpheres& packed,
                                   std::vector<Vec3>& springs) {
  double* const sums = PackedSpheres::numbers(packed.force_torque);
  double* const spring = springs.data()->data();
  auto add_pair = [&](std::size_t k, __m256d f, __m256d t, __m256d xi) {
    // contact_torque(): the products rounded (the asm keeps them from being fused into the adds).
    __m256d ti = _mm256_mul_pd(_mm256_broadcast_sd(b.radius_i + k), t);
    __m256d tj = _mm256_mul_pd(_mm256_broadcast_sd(b.radius_j + k), t);
    asm("" : "+v"(ti), "+v"(tj));
    // (F, T_i) added to i, (-F, T_j) to j: adding the negated force is the same IEEE operation
    // as subtracting it.
    add_to_sums(sums + 8 * std::size_t(b.i[k]), f, ti);
    add_to_sums(sums + 8 * std::size_t(b.j[k]), negated(f), tj);
    // Three numbers: the masked lane is not written, so the neighbouring spring stays as it is.
    _mm256_mask_storeu_pd(spring + 3 * std::size_t(b.spring[k]), 0x7, xi);
  };
  const __m512d zero = _mm512_setzero_pd();
  std::size_t k = 0;
  for (; k + 8 <= b.size; k += 8) {
    __m256d f[8], t[8], xi[8];
    untranspose_8x4(
        Lanes4{_mm512_load_pd(b.fx + k), _mm512_load_pd(b.fy + k), _mm512_load_pd(b.fz + k), zero},
        f);
    untranspose_8x4(
        Lanes4{_mm512_load_pd(b.tx + k), _mm512_load_pd(b.ty + k), _mm512_load_pd(b.tz + k), zero},
        t);
    untranspose_8x4(Lanes4{_mm512_load_pd(b.xix + k), _mm512_load_pd(b.xiy + k),
                           _mm512_load_pd(b.xiz + k), zero},
                    xi);
    for (int l = 0; l < 8; ++l) add_pair(k + l, f[l], t[l], xi[l]);
  }
  for (; k < b.size; ++k) {  // the last few lanes
    add_pair(k, _mm256_setr_pd(b.fx[k], b.fy[k], b.fz[k], 0.0),
             _mm256_setr_pd(b.tx[k], b.ty[k], b.tz[k], 0.0),
             _mm256_setr_pd(b.xix[k], b.xiy[k], b.xiz[k], 0.0));
  }
}
FLOWARREST_AVX512_END
#endif

// Before the first batch: clears the sums that scatter_results() adds to (the packed ones are
// zero already, PackedSpheres::take_sums()).
inline void clear_force_sums(const PackedSpheres& packed, Particles& p) {
  if (packed.sums) return;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
}

inline void scatter_results(const ContactBatch& b, Particles& p,
                            [[maybe_unused]] PackedSpheres& packed, std::vector<Vec3>& springs) {
#ifdef FLOWARREST_AVX512_LANES
  if (packed.sums) return scatter_results_avx512(b, packed, springs);
#endif
  scatter_results_scalar(b, p, springs);
}

}  // namespace flowarrest::detail
