// Memory order that follows space: particles close in the cell are close in the arrays, so the
// force loop finds a particle's neighbours in cache. LAMMPS sorts its atoms likewise.
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// The order (old index of each new position) that sorts the particles by the cell of a grid of
// spacing about bin_size in fractional coordinates; stable within a cell.
std::vector<std::uint32_t> spatial_order(const Box& box, const Particles& particles,
                                         double bin_size);

// The inverse permutation: new index of each old index.
std::vector<std::uint32_t> inverse_permutation(const std::vector<std::uint32_t>& order);

}  // namespace flowarrest
