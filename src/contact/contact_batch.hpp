// The lanes of one batch of touching pairs in the force loop (contact/pair_forces.hpp): one
// array per input and result of the contact model, so that the model runs over them in a loop
// the compiler vectorises.
#pragma once

#include <cstddef>
#include <cstdint>

namespace flowarrest::detail {

struct ContactBatch {
  static constexpr std::size_t capacity = 512;  // touching pairs per batch
  // Each array is padded by a cache line: arrays exactly 4 KiB apart would all map to the same
  // first-level cache sets, and a lane's loads would evict each other. (The vectorised selection
  // stores eight lanes at a time, some past the last one kept, but never past `capacity`: its
  // caller gives it no more candidates than there are free lanes.)
  static constexpr std::size_t stride = capacity + 8;
  std::size_t size = 0;
  // Filled by the selection stage.
  // The pair's particles, and its candidate's index: where its spring is in the candidates'
  // springs (contact/contact_history.hpp).
  alignas(64) std::uint32_t i[stride], j[stride], spring[stride];
  // r_ij (for the virial), its length and the unit normal (contact_normal()).
  alignas(64) double rx[stride], ry[stride], rz[stride], r[stride];
  alignas(64) double nx[stride], ny[stride], nz[stride];
  alignas(64) double m_eff[stride];
  // Filled by the gather stage.
  alignas(64) double radius_i[stride], radius_j[stride];
  alignas(64) double vx[stride], vy[stride], vz[stride];
  alignas(64) double spin_x[stride], spin_y[stride], spin_z[stride];
  // Springs: read by the gather stage, advanced in place by the model.
  alignas(64) double xix[stride], xiy[stride], xiz[stride];
  // Results of the model.
  alignas(64) double fx[stride], fy[stride], fz[stride];
  // The torques over the radii (ContactForce::torque_per_radius): the scatter multiplies by each
  // sphere's radius, so that one vector per pair is moved instead of two.
  alignas(64) double tx[stride], ty[stride], tz[stride];
  alignas(64) double energy[stride];
  // The candidates tested by the last selection call that do not touch (their springs are
  // erased), and how many: recorded by the scalar and AVX2 selections; the AVX-512 one erases
  // the springs as it tests and records none.
  alignas(64) std::uint32_t apart[stride];
  std::size_t apart_size = 0;
};

}  // namespace flowarrest::detail
