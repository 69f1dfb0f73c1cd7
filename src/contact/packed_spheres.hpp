// The particles' state that the force loop's vectorised selection loads, packed four numbers per
// particle so that one 256-bit load brings what a pair needs of a sphere: (x, y, z, R), and the
// image shifts as (x, y, z, 0); and the scatter's force and torque sums, eight numbers per sphere.
// Packed once per force evaluation (a pass over the particles), read some seven times per sphere.
// (The gather loads velocities and spins as they are: packing them cost more than it saved.) Builds
// without those stages leave it empty; the sums are the AVX-512 scatter's and the threaded add's
// (contact/threaded_forces.hpp) only.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "contact/avx2_lanes.hpp"
#include "contact/avx512_lanes.hpp"
#include "core/types.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest::detail {

struct PackedSpheres {
  // Four numbers, 32-byte aligned (std::vector allocates over-aligned types aligned): no
  // particle's numbers straddle two cache lines, and aligned loads and stores may be used.
  struct alignas(32) Quad {
    double v[4];
  };
  using Array = std::vector<Quad>;
  Array position;  // the fourth number is the radius
  // The scatter's sums, used for systems of up to packed_sums_max_particles spheres (`sums`
  // says whether they are in use). Measured on the development machine (Zen 5): 2 ns per
  // particle-step faster than adding into the particles' forces at N = 1e4 (on two threads 2.4%,
  // docs/performance.md), but 10-15% slower at N = 1e5, where clearing and copying them runs out
  // of the caches. The bound lies between.
  static constexpr std::size_t packed_sums_max_particles = 50000;
  bool sums = false;
  // A sphere's force and torque sums in one 64-byte record, (Fx, Fy, Fz, 0, Tx, Ty, Tz, 0), so
  // that a pair adds into each of its spheres with one 512-bit load, add and store
  // (detail::add_to_sums(); two 256-bit ones, for the force and the torque, cost 3% of a step
  // more at N = 10^4, docs/performance.md).
  struct alignas(64) Sums {
    double v[8];
  };
  std::vector<Sums> force_torque;
  // The numbers of an array, four per particle (eight for the sums).
  static const double* numbers(const Array& a) { return a.data()->v; }
  static double* numbers(std::vector<Sums>& a) { return a.data()->v; }
  alignas(32) double shift[4 * image_codes];

  // Whether the positions are packed for this evaluation: the vectorised selection reads them,
  // the scalar one does not.
  bool positions = false;

  // Packs the state and sets whether the sums are used.
  void pack(const Particles& p, const std::array<Vec3, image_codes>& shifts) {
    prepare(p.size(), shifts);
    pack_spheres(p, 0, p.size());
  }
  // For an evaluation without packed positions or sums (few candidates, below).
  void leave_unpacked() { positions = false, sums = false; }
  // Whether a force evaluation of `candidates` candidates among `particles` spheres is worth
  // packing for: the pack and the sums' copy cost some 2.6 ns per sphere at N = 10^4, which the
  // vectorised stages repay only when there are enough candidates (the protocol's gas has one per
  // hundred spheres, a dense packing 2.4 per sphere; docs/performance.md). The stages give the
  // same numbers either way.
  static bool worth_packing(std::size_t candidates, std::size_t particles) {
    return 4 * candidates >= particles;
  }
  // The same in two parts, so that threads can pack their own spheres: the sizes and shifts;
  // then the spheres [begin, end).
  void prepare([[maybe_unused]] std::size_t n,
               [[maybe_unused]] const std::array<Vec3, image_codes>& shifts) {
#if defined(FLOWARREST_AVX512_LANES) || defined(FLOWARREST_AVX2_LANES)
    positions = true;
    position.resize(n);
#ifdef FLOWARREST_AVX512_LANES
    sums = n <= packed_sums_max_particles;
    // Zero when they are new; take_sums() clears them again after each use.
    if (sums) force_torque.resize(n);
#endif
    for (int c = 0; c < image_codes; ++c) {
      shift[4 * c] = shifts[c].x(), shift[4 * c + 1] = shifts[c].y();
      shift[4 * c + 2] = shifts[c].z(), shift[4 * c + 3] = 0.0;
    }
#endif
  }
  void pack_spheres([[maybe_unused]] const Particles& p, [[maybe_unused]] std::size_t begin,
                    [[maybe_unused]] std::size_t end) {
#if defined(FLOWARREST_AVX512_LANES) || defined(FLOWARREST_AVX2_LANES)
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3& r = p.position[i];
      position[i] = Quad{{r.x(), r.y(), r.z(), p.radius[i]}};
    }
#endif
  }

  // Sets the particles' force and torque to the sums, and clears the sums for the next force
  // evaluation while their cache lines are at hand (a pass of their own, after the loop had
  // moved them out of the first-level cache, cost some 2% of a step at N = 10^4).
  // Of the spheres [begin, end): the force loop takes each chunk's sums as soon as they are final.
  // Through local pointers: with the vectors themselves the compiler must assume that a store
  // may change a vector's data pointer, and reloads all three for every sphere.
  void take_sums(Particles& p, std::size_t begin, std::size_t end) {
    Sums* const sums = force_torque.data();
    Vec3* const force = p.force.data();
    Vec3* const torque = p.torque.data();
    for (std::size_t i = begin; i < end; ++i) {
      const double* const s = sums[i].v;
      force[i] = Vec3(s[0], s[1], s[2]);
      torque[i] = Vec3(s[4], s[5], s[6]);
      sums[i] = Sums{};
    }
  }
};

}  // namespace flowarrest::detail
