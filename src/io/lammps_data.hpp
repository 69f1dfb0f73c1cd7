// LAMMPS data files (atom_style sphere, triclinic cell), read and written so that identical
// states can run in flowarrest and in LAMMPS.
//
// Atoms lines are "id type diameter density x y z [ix iy iz]"; Velocities lines are
// "id vx vy vz wx wy wz". Numbers are written with 17 significant digits, so a written file
// reads back bit for bit.
#pragma once

#include <string>

#include "box/box.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct DataFileState {
  Box box;
  Particles particles;
};

// Throws InputError naming the file, the line and the field at fault.
DataFileState read_lammps_data(const std::string& path);

// Written atomically (to a temporary file renamed into place), with positions wrapped into the
// cell and their image flags.
void write_lammps_data(const std::string& path, const Box& box, const Particles& particles,
                       const std::string& title = "flowarrest state");

}  // namespace flowarrest
