// Stage 2a of the force loop (contact/pair_forces.hpp): copies the touching pairs' inputs of the
// contact model into the batch's lanes: radii, relative velocity, the spins' sum
// R_i omega_i + R_j omega_j and the spring.
//
// Three versions with the same results, bit for bit (tests/unit/pair_forces_test.cpp): scalar,
// and AVX-512 (when the compiler targets it), which loads each sphere's velocity and spin as one
// vector each, computes a pair's inputs as two four-number records (the radii in the fourth
// numbers), and stores eight lanes of a field at once after a transpose; and AVX2 (with FMA,
// without AVX-512), the same four lanes at a time. A non-null `affine` (the
// cell's velocity gradient L: contacts then see the affine flow L r_ij on top of the peculiar
// velocities, see SimulationSpec) takes the scalar version.
#pragma once

#include <cstddef>
#include <vector>

#include "contact/avx2_lanes.hpp"
#include "contact/avx512_lanes.hpp"
#include "contact/contact_batch.hpp"
#include "contact/contact_geometry.hpp"
#include "core/types.hpp"
#include "particles/particles.hpp"

namespace flowarrest::detail {

// The lanes [start, b.size).
inline void gather_inputs_scalar(ContactBatch& b, const Particles& p,
                                 const std::vector<Vec3>& springs, const Mat3* affine,
                                 std::size_t start = 0) {
  for (std::size_t k = start; k < b.size; ++k) {
    const std::uint32_t i = b.i[k], j = b.j[k];
    const double radius_i = p.radius[i], radius_j = p.radius[j];
    b.radius_i[k] = radius_i, b.radius_j[k] = radius_j;
    Vec3 v = p.velocity[i] - p.velocity[j];
    if (affine) v += *affine * Vec3(b.rx[k], b.ry[k], b.rz[k]);
    b.vx[k] = v.x(), b.vy[k] = v.y(), b.vz[k] = v.z();
    const Vec3 spin = spin_sum(radius_i, p.omega[i], radius_j, p.omega[j]);
    b.spin_x[k] = spin.x(), b.spin_y[k] = spin.y(), b.spin_z[k] = spin.z();
    const Vec3& spring = springs[b.spring[k]];
    b.xix[k] = spring.x(), b.xiy[k] = spring.y(), b.xiz[k] = spring.z();
  }
}

#ifdef FLOWARREST_AVX512_LANES
FLOWARREST_AVX512_BEGIN
inline void gather_inputs_avx512(ContactBatch& b, const Particles& p,
                                 const std::vector<Vec3>& springs) {
  const double* const velocity = p.velocity.data()->data();
  const double* const omega = p.omega.data()->data();
  const double* const radius = p.radius.data();
  const double* const spring = springs.data()->data();
  std::size_t k = 0;
  for (; k + 8 <= b.size; k += 8) {
    __m256d relative[8], spin[8], xi[8];
    for (int l = 0; l < 8; ++l) {
      const std::size_t i = b.i[k + l], j = b.j[k + l];
      // Vectors of three numbers: the masked fourth is not read, so the last sphere's load stays
      // in bounds.
      const __m256d vi = _mm256_maskz_loadu_pd(0x7, velocity + 3 * i);
      const __m256d vj = _mm256_maskz_loadu_pd(0x7, velocity + 3 * j);
      const __m256d wi = _mm256_maskz_loadu_pd(0x7, omega + 3 * i);
      const __m256d wj = _mm256_maskz_loadu_pd(0x7, omega + 3 * j);
      const __m256d radius_i = _mm256_broadcast_sd(radius + i);
      const __m256d radius_j = _mm256_broadcast_sd(radius + j);
      // (v_i - v_j, R_i) and (spin_sum(), R_j).
      relative[l] = _mm256_mask_blend_pd(0x8, _mm256_sub_pd(vi, vj), radius_i);
      spin[l] = _mm256_mask_blend_pd(
          0x8, _mm256_fmadd_pd(radius_j, wj, _mm256_mul_pd(radius_i, wi)), radius_j);
      xi[l] = _mm256_maskz_loadu_pd(0x7, spring + 3 * std::size_t(b.spring[k + l]));
    }
    const Lanes4 v = transpose_8x4(relative), s = transpose_8x4(spin), x = transpose_8x4(xi);
    _mm512_store_pd(b.vx + k, v.a), _mm512_store_pd(b.vy + k, v.b);
    _mm512_store_pd(b.vz + k, v.c), _mm512_store_pd(b.radius_i + k, v.d);
    _mm512_store_pd(b.spin_x + k, s.a), _mm512_store_pd(b.spin_y + k, s.b);
    _mm512_store_pd(b.spin_z + k, s.c), _mm512_store_pd(b.radius_j + k, s.d);
    _mm512_store_pd(b.xix + k, x.a), _mm512_store_pd(b.xiy + k, x.b);
    _mm512_store_pd(b.xiz + k, x.c);
  }
  gather_inputs_scalar(b, p, springs, nullptr, k);  // the last few lanes
}
FLOWARREST_AVX512_END
#endif

#ifdef FLOWARREST_AVX2_LANES
inline void gather_inputs_avx2(ContactBatch& b, const Particles& p,
                               const std::vector<Vec3>& springs) {
  const double* const velocity = p.velocity.data()->data();
  const double* const omega = p.omega.data()->data();
  const double* const radius = p.radius.data();
  const double* const spring = springs.data()->data();
  // Vectors of three numbers: the masked fourth is not read, so the last sphere's load stays in
  // bounds.
  const __m256i three = _mm256_setr_epi64x(-1, -1, -1, 0);
  std::size_t k = 0;
  for (; k + 4 <= b.size; k += 4) {
    __m256d relative[4], spin[4], xi[4];
    for (int l = 0; l < 4; ++l) {
      const std::size_t i = b.i[k + l], j = b.j[k + l];
      const __m256d vi = _mm256_maskload_pd(velocity + 3 * i, three);
      const __m256d vj = _mm256_maskload_pd(velocity + 3 * j, three);
      const __m256d wi = _mm256_maskload_pd(omega + 3 * i, three);
      const __m256d wj = _mm256_maskload_pd(omega + 3 * j, three);
      const __m256d radius_i = _mm256_broadcast_sd(radius + i);
      const __m256d radius_j = _mm256_broadcast_sd(radius + j);
      // (v_i - v_j, R_i) and (spin_sum(), R_j).
      relative[l] = _mm256_blend_pd(_mm256_sub_pd(vi, vj), radius_i, 0x8);
      spin[l] = _mm256_blend_pd(_mm256_fmadd_pd(radius_j, wj, _mm256_mul_pd(radius_i, wi)),
                                radius_j, 0x8);
      xi[l] = _mm256_maskload_pd(spring + 3 * std::size_t(b.spring[k + l]), three);
    }
    store_transposed(relative, b.vx + k, b.vy + k, b.vz + k, b.radius_i + k);
    store_transposed(spin, b.spin_x + k, b.spin_y + k, b.spin_z + k, b.radius_j + k);
    store_transposed(xi, b.xix + k, b.xiy + k, b.xiz + k, nullptr);
  }
  gather_inputs_scalar(b, p, springs, nullptr, k);  // the last few lanes
}
#endif

inline void gather_inputs(ContactBatch& b, const Particles& p, const std::vector<Vec3>& springs,
                          const Mat3* affine) {
#if defined(FLOWARREST_AVX512_LANES)
  if (!affine) return gather_inputs_avx512(b, p, springs);
#elif defined(FLOWARREST_AVX2_LANES)
  if (!affine) return gather_inputs_avx2(b, p, springs);
#endif
  gather_inputs_scalar(b, p, springs, affine);
}

}  // namespace flowarrest::detail
