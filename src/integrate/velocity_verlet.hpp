// Velocity Verlet for spheres with rotation in a fixed cell (LAMMPS fix nve/sphere): half kick of
// v and omega, drift of r, new forces, half kick.
#pragma once

#include "box/box.hpp"
#include "core/chunks.hpp"
#include "neighbor/displacement_probe.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

class VelocityVerlet {
 public:
  explicit VelocityVerlet(double dt);
  double dt() const { return dt_; }
  // Threads of the passes over the spheres (results do not depend on their number).
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }

  // Kick by dt/2, drift by dt in the (fixed) cell `box`; a probe (neighbor/displacement_probe.hpp)
  // gets the drift's largest speed and, when it has references, the spheres' displacements from
  // them, measured in the drift.
  void first_half(const Box& box, Particles& p, const DisplacementProbe* probe = nullptr) const;
  void second_half(Particles& p) const;  // kick by dt/2 with the new forces
  // The same kick, chunk by chunk (core/chunks.hpp), for a caller that hands out the chunks; the
  // work refers to p's arrays, valid while they are not resized.
  ChunkWork second_half_kicks(Particles& p) const;

 private:
  double dt_;
  int threads_ = 1;
};

}  // namespace flowarrest
