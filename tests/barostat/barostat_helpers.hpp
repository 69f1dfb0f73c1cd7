// Shared setups of the stress-controlled cell tests: the paper's contact model, the LAMMPS
// `fix nph/sphere` cell of physics.md, FCC crystals, and time series of the cell.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "measure/stress.hpp"
#include "particles/particles.hpp"
#include "run/compaction.hpp"
#include "run/simulation.hpp"

namespace flowarrest::test {

// physics.md: kn = kt = 1, gamma_n = 0.5, gamma_t = 0.25, dt = 0.02, skin 0.3.
inline SimulationSpec paper_contacts(double mu_s) {
  SimulationSpec spec;
  spec.contact.kn = 1.0;
  spec.contact.kt = 1.0;
  spec.contact.gamma_n = 0.5;
  spec.contact.gamma_t = 0.25;
  spec.contact.mu_s = mu_s;
  spec.dt = 0.02;
  spec.skin = 0.3;
  return spec;
}

// Frictionless, undamped Hookean spheres (an elastic solid).
inline SimulationSpec elastic_contacts() {
  SimulationSpec spec = paper_contacts(0.0);
  spec.contact.gamma_n = 0.0;
  spec.contact.gamma_t = 0.0;
  return spec;
}

// An FCC crystal of cells x cells x cells cubic unit cells of side a (4 spheres each), all of
// diameter d and density 6/pi, at rest, in a cube. Touching neighbours overlap when a < sqrt(2) d.
inline State fcc_crystal(int cells, double a, double d = 1.0) {
  State s{Box::cube(cells * a), Particles{}, 0};
  const Vec3 basis[4] = {Vec3(0.25, 0.25, 0.25), Vec3(0.75, 0.75, 0.25), Vec3(0.75, 0.25, 0.75),
                         Vec3(0.25, 0.75, 0.75)};
  std::int64_t id = 1;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Vec3& b : basis) {
          s.particles.add(id++, d, unit_mass_density, a * (Vec3(i, j, k) + b));
        }
  return s;
}

// Contact plus kinetic stress (with the rotational terms, as LAMMPS' temp/sphere), upper
// triangle mirrored, as LAMMPS' pressure tensor of the fix.
inline Mat3 full_pressure(const Simulation& sim) {
  const Particles& p = sim.state().particles;
  Mat3 k = Mat3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    k += p.mass[i] * p.velocity[i] * p.velocity[i].transpose() +
         p.inertia[i] * p.omega[i] * p.omega[i].transpose();
  }
  Mat3 t = (sim.contact_sums().virial + k) / sim.state().box.volume();
  t(1, 0) = t(0, 1);
  t(2, 0) = t(0, 2);
  t(2, 1) = t(1, 2);
  return t;
}

inline Mat3 contact_pressure(const Simulation& sim) {
  Mat3 t = sim.contact_sums().virial / sim.state().box.volume();
  t(1, 0) = t(0, 1);
  t(2, 0) = t(0, 2);
  t(2, 1) = t(1, 2);
  return t;
}

// One sample of the cell's time series.
struct CellSample {
  std::int64_t step = 0;
  Mat3 h = Mat3::Zero();
  Mat3 pressure = Mat3::Zero();          // contact + kinetic, symmetric
  Mat3 contact_pressure = Mat3::Zero();  // symmetric
  double volume_fraction = 0.0;
  double contacts = 0.0;
};

inline CellSample sample_of(const Simulation& sim) {
  CellSample c;
  c.step = static_cast<std::int64_t>(sim.state().step);
  c.h = sim.state().box.h();
  c.pressure = full_pressure(sim);
  c.contact_pressure = contact_pressure(sim);
  c.volume_fraction = volume_fraction(sim.state().box, sim.state().particles);
  c.contacts = static_cast<double>(sim.contact_sums().contacts);
  return c;
}

// Runs steps steps, sampling every `every` steps (and at the start).
inline std::vector<CellSample> run_sampled(Simulation& sim, std::uint64_t steps,
                                           std::uint64_t every) {
  std::vector<CellSample> out;
  sim.setup();
  out.push_back(sample_of(sim));
  for (std::uint64_t s = 1; s <= steps; ++s) {
    sim.step();
    if (s % every == 0) out.push_back(sample_of(sim));
  }
  return out;
}

inline double deviatoric_norm(const Mat3& p) {
  const Mat3 s = p - p.trace() / 3.0 * Mat3::Identity();
  return std::sqrt(0.5 * s.cwiseProduct(s).sum());
}

}  // namespace flowarrest::test
