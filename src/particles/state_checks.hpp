// Checks of a starting state (a data file, a checkpoint, a generated gas) before a run starts
// from it: a state the dynamics cannot start from blows up in its first steps (NaN everywhere,
// or a packing flung apart by the springs of two coincident spheres) and would be written up as
// a run. Refused here instead, naming the atoms.
#pragma once

#include <string>

#include "box/box.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// Two spheres overlapping by more than this fraction of the smaller diameter are refused: a
// dense packing under the paper's pressures overlaps by ~1e-4 d, a compressed one by a few
// percent; more is two spheres put in one place.
inline constexpr double default_max_overlap_fraction = 0.1;

// Throws InputError (field: source and what is wrong; value: the atom ids, the first few if there
// are many) unless
//   - every position, velocity and angular velocity is finite, and every diameter and density
//     positive and finite;
//   - every sphere lies within one cell length of the cell: fractional coordinates in [-1, 2)
//     (coordinates a step past the faces, as LAMMPS writes them before wrapping, are fine; a
//     sphere further away is a unit or box mistake);
//   - no two spheres, at their nearest images, overlap by more than max_overlap_fraction of the
//     smaller diameter (coincident spheres included).
// O(N): the overlap search bins the wrapped positions in cells at least one diameter wide.
void check_starting_state(const Box& box, const Particles& particles, const std::string& source,
                          double max_overlap_fraction = default_max_overlap_fraction);

}  // namespace flowarrest
