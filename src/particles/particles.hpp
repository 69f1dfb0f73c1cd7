// Particle storage as a structure of arrays: one contiguous array per quantity, indexed alike.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.hpp"

namespace flowarrest {

// Mass and moment of inertia follow from diameter and density exactly as LAMMPS' atom_style
// sphere computes them, so that a data file gives the same numbers in both programs.
inline double sphere_mass(double diameter, double density) {
  constexpr double pi = 3.14159265358979323846;
  const double radius = 0.5 * diameter;
  return 4.0 * pi / 3.0 * radius * radius * radius * density;
}

// Density at which a sphere of diameter 1 has mass 1 (physics.md "Units").
inline constexpr double unit_mass_density = 6.0 / 3.14159265358979323846;

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<double> diameter;
  std::vector<double> radius;
  std::vector<double> density;  // mass and inertia derive from it (kept for data files)
  std::vector<double> mass;
  std::vector<double> inertia;  // 2/5 m R^2 = m d^2 / 10
  std::vector<Vec3> position;
  std::vector<IVec3> image;  // periodic cells crossed: unwrapped = position + H image
  std::vector<Vec3> velocity;
  std::vector<Vec3> omega;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;

  std::size_t size() const { return id.size(); }
  void reserve(std::size_t n);
  // Adds a sphere at rest; returns its index.
  std::size_t add(std::int64_t id, double diameter, double density, const Vec3& position);
  // Reorders all arrays: the particle at index k afterwards is the one at order[k] before.
  void permute(const std::vector<std::uint32_t>& order);
  double max_diameter() const;
  double min_diameter() const;
};

// Raw pointers to the arrays the integrators update, for their per-sphere loops: through local
// pointers (and FLOWARREST_IVDEP, the arrays being distinct) those loops vectorise, where with
// the vectors themselves the compiler must assume that a store may change a vector's data pointer.
struct IntegrationArrays {
  explicit IntegrationArrays(Particles& p)
      : position(p.position.data()),
        velocity(p.velocity.data()),
        omega(p.omega.data()),
        force(p.force.data()),
        torque(p.torque.data()),
        mass(p.mass.data()),
        inertia(p.inertia.data()),
        size(p.size()) {}
  Vec3* const position;
  Vec3* const velocity;
  Vec3* const omega;
  const Vec3* const force;
  const Vec3* const torque;
  const double* const mass;
  const double* const inertia;
  const std::size_t size;
};

}  // namespace flowarrest
