// Stress tensors in the compressive-positive convention of LAMMPS' pressure tensor.
#pragma once

#include "box/box.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

// Contact stress P = (1/V) sum_c r_c (x) f_c (physics.md "Measurements") from the contact virial.
inline Mat3 contact_stress(const Mat3& virial, const Box& box) {
  return virial / box.volume();
}

// Kinetic stress (1/V) sum_i m_i v_i (x) v_i of the peculiar velocities.
Mat3 kinetic_stress(const Particles& p, const Box& box);

// Pressure p = tr(P)/3.
inline double pressure(const Mat3& stress) {
  return stress.trace() / 3.0;
}

}  // namespace flowarrest
