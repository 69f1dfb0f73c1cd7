// Velocity Verlet for spheres with rotation in a fixed cell (LAMMPS fix nve/sphere): half kick of
// v and omega, drift of r, new forces, half kick.
#pragma once

#include "particles/particles.hpp"

namespace flowarrest {

class VelocityVerlet {
 public:
  explicit VelocityVerlet(double dt);
  double dt() const { return dt_; }
  // Threads of the passes over the spheres (results do not depend on their number).
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }

  void first_half(Particles& p) const;   // kick by dt/2, drift by dt
  void second_half(Particles& p) const;  // kick by dt/2 with the new forces

 private:
  double dt_;
  int threads_ = 1;
};

}  // namespace flowarrest
