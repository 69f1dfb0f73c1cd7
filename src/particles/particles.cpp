#include "particles/particles.hpp"

#include <algorithm>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {

void Particles::reserve(std::size_t n) {
  id.reserve(n);
  diameter.reserve(n);
  radius.reserve(n);
  density.reserve(n);
  mass.reserve(n);
  inertia.reserve(n);
  position.reserve(n);
  image.reserve(n);
  velocity.reserve(n);
  omega.reserve(n);
  force.reserve(n);
  torque.reserve(n);
}

std::size_t Particles::add(std::int64_t new_id, double d, double rho, const Vec3& r) {
  if (!(d > 0.0)) {
    throw InputError("diameter of particle " + std::to_string(new_id), std::to_string(d),
                     "must be positive");
  }
  if (!(rho > 0.0)) {
    throw InputError("density of particle " + std::to_string(new_id), std::to_string(rho),
                     "must be positive");
  }
  const double m = sphere_mass(d, rho);
  id.push_back(new_id);
  diameter.push_back(d);
  radius.push_back(0.5 * d);
  density.push_back(rho);
  mass.push_back(m);
  inertia.push_back(0.4 * m * (0.5 * d) * (0.5 * d));
  position.push_back(r);
  image.push_back(IVec3::Zero());
  velocity.push_back(Vec3::Zero());
  omega.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  return id.size() - 1;
}

namespace {

template <class T>
void permute_array(std::vector<T>& values, const std::vector<std::uint32_t>& order) {
  std::vector<T> reordered(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) reordered[k] = values[order[k]];
  values.swap(reordered);
}

}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  permute_array(id, order);
  permute_array(diameter, order);
  permute_array(radius, order);
  permute_array(density, order);
  permute_array(mass, order);
  permute_array(inertia, order);
  permute_array(position, order);
  permute_array(image, order);
  permute_array(velocity, order);
  permute_array(omega, order);
  permute_array(force, order);
  permute_array(torque, order);
}

double Particles::max_diameter() const {
  return diameter.empty() ? 0.0 : *std::max_element(diameter.begin(), diameter.end());
}

double Particles::min_diameter() const {
  return diameter.empty() ? 0.0 : *std::min_element(diameter.begin(), diameter.end());
}

}  // namespace flowarrest
