// Displacements measured by the drift itself. Whether the neighbour list and the contact
// candidates are out of date is decided from each sphere's non-affine displacement since their
// build and choice (neighbor/neighbor_list.hpp, Staleness): u_i = r_i - (o + H s_i), with (o, H)
// the cell after the drift and s_i the sphere's fractional position at the build (choice). A
// separate pass over the spheres after the drift cost 6% of a step at N = 10^4 (it reads the
// positions again, docs/performance.md); a drift given a probe computes the same numbers, the
// same way, while the new positions are in registers.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "core/types.hpp"

namespace flowarrest {

// The cell's origin and upper-triangular H as plain numbers, for vectorised loops.
struct CellFrame {
  double ox, oy, oz, h00, h01, h02, h11, h12, h22;
  explicit CellFrame(const Box& box)
      : ox(box.origin().x()),
        oy(box.origin().y()),
        oz(box.origin().z()),
        h00(box.h()(0, 0)),
        h01(box.h()(0, 1)),
        h02(box.h()(0, 2)),
        h11(box.h()(1, 1)),
        h12(box.h()(1, 2)),
        h22(box.h()(2, 2)) {}
};

// |u|^2 for a sphere at r = (x, y, z) whose fractional position in the reference was s (three
// numbers). The one formula of both the probe and NeighborList's own pass, so that they agree to
// the last bit.
[[gnu::always_inline]] inline double squared_displacement(const CellFrame& c, double x, double y,
                                                          double z, const double* s) {
  const double ux = (x - c.ox) - (c.h00 * s[0] + c.h01 * s[1] + c.h02 * s[2]);
  const double uy = (y - c.oy) - (c.h11 * s[1] + c.h12 * s[2]);
  const double uz = (z - c.oz) - c.h22 * s[2];
  return ux * ux + uy * uy + uz * uz;
}

// A drift's running maxima of the squared displacements of its spheres at (x, y, z), sphere i,
// from the probe's two references (`built`, `chosen`: the references' numbers). Kept as the bits
// of the (non-negative) doubles, whose order as integers is theirs as numbers: an integer
// maximum is one vector instruction, and the drifts' loops vectorise with it under
// FLOWARREST_IVDEP, where a floating-point maximum (or `omp simd`) kept them scalar.
[[gnu::always_inline]] inline void take_displacements(const CellFrame& c, double x, double y,
                                                      double z, const double* built,
                                                      const double* chosen, std::size_t i,
                                                      std::uint64_t& list_bits,
                                                      std::uint64_t& candidate_bits) {
  list_bits = std::max(
      list_bits, std::bit_cast<std::uint64_t>(squared_displacement(c, x, y, z, built + 3 * i)));
  candidate_bits =
      std::max(candidate_bits,
               std::bit_cast<std::uint64_t>(squared_displacement(c, x, y, z, chosen + 3 * i)));
}

// A drift's running maximum of its spheres' squared speeds |v|^2 (the velocity it moves them
// with), kept as bits as take_displacements() keeps its maxima.
[[gnu::always_inline]] inline void take_speed(double vx, double vy, double vz,
                                              std::uint64_t& speed_bits) {
  speed_bits = std::max(speed_bits, std::bit_cast<std::uint64_t>(vx * vx + vy * vy + vz * vz));
}

struct DisplacementProbe {
  // The two reference configurations, fractional, one position per sphere: the list's build and
  // the candidates' choice. Null: the drift does not measure the displacements.
  const Vec3* built = nullptr;
  const Vec3* chosen = nullptr;
  // Filled by the drift, one entry per chunk of spheres (core/chunks.hpp): the largest |u|^2
  // from each reference (when the references are given).
  std::vector<std::array<double, 2>>* chunk_max = nullptr;
  // Filled by the drift, one entry per chunk: the largest squared speed of the drift (required
  // without references, optional with them). A bound on the displacements follows from it
  // (neighbor/displacement_bounds.hpp) for a fraction of the cost of measuring them.
  std::vector<double>* chunk_speed = nullptr;
  bool measures_displacements() const { return built != nullptr; }
};

// What a drift measures: nothing (no probe), its speeds, or its speeds and displacements.
enum class DriftMeasure { nothing, speeds, displacements };

// What a drift with a probe returns for its chunk of spheres: the largest |u|^2 from the two
// references (zero when not measured) and the largest |v|^2.
struct DriftMaxima {
  double list_sq = 0.0, candidate_sq = 0.0, speed_sq = 0.0;
};

}  // namespace flowarrest
