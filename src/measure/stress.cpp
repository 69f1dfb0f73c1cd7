#include "measure/stress.hpp"

namespace flowarrest {

Mat3 kinetic_stress(const Particles& p, const Box& box) {
  Mat3 sum = Mat3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += p.mass[i] * p.velocity[i] * p.velocity[i].transpose();
  return sum / box.volume();
}

}  // namespace flowarrest
