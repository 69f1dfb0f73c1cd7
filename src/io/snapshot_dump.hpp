// Snapshots as LAMMPS text dump files, which OVITO, ParaView (LAMMPS dump reader) and LAMMPS'
// read_dump read:
// - particles (`dump custom` layout): ITEM: TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS xy xz yz pp pp
//   pp (the triclinic cell as LAMMPS writes it: bounds of the bounding box and the tilts), and
//   ITEM: ATOMS id type radius diameter mass x y z ix iy iz vx vy vz omegax omegay omegaz fx fy fz
//   tqx tqy tqz (positions wrapped into the cell, image counters, everything in memory order);
// - the contact network (`dump local` layout): NUMBER OF ENTRIES, the same BOX BOUNDS, and
//   ITEM: ENTRIES id1 id2 fn ft fx fy fz bx by bz x1 y1 z1: the ids of the pair, the normal force
//   f^n (positive repulsive) and |f^t|, the force on id1 from id2, the branch vector
//   r1 - r2 at the nearest image, and the position of id1 (a force chain is the segment from
//   x1 to x1 - b).
// Numbers are written in their shortest round-trip form, so that they read back exactly; the cell
// reads back to round-off (the bounds are sums of lengths and tilts). Written atomically.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "box/box.hpp"
#include "measure/contact_network.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

void write_particle_dump(const std::string& path, std::uint64_t step, const Box& box,
                         const Particles& particles);
void write_contact_dump(const std::string& path, std::uint64_t step, const Box& box,
                        const Particles& particles, const ContactNetwork& network);

// One frame of a LAMMPS dump (atoms or local entries).
struct DumpFrame {
  std::uint64_t timestep = 0;
  Box box = Box::cube(1.0);
  bool local = false;  // ITEM: ENTRIES (dump local) rather than ITEM: ATOMS
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // Throws InputError naming the column if there is none.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
};

// All frames of a dump file. Throws InputError naming the file and line for malformed input.
std::vector<DumpFrame> read_lammps_dump(const std::string& path);

// The spheres of a particle frame (id, diameter, positions, images, velocities, angular
// velocities; mass from `mass` and diameter when present, else unit_mass_density), in the frame's
// order. Throws InputError if a needed column is missing.
Particles particles_from_dump(const DumpFrame& frame);

}  // namespace flowarrest
