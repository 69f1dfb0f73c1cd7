#include "integrate/velocity_verlet.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/chunks.hpp"
#include "core/errors.hpp"
#include "core/independent_iterations.hpp"

namespace flowarrest {

VelocityVerlet::VelocityVerlet(double dt) : dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw InputError("dt", std::to_string(dt), "must be positive and finite");
  }
}

namespace {

// The half kick and drift of the spheres [begin, end); with Measure, also the largest squared
// speed and (DriftMeasure::displacements) the largest squared displacements from the probe's
// references (a function of its own, as in stress_controlled.cpp).
template <DriftMeasure Measure>
DriftMaxima kick_and_drift(const IntegrationArrays& a, double dt, const DisplacementProbe& probe,
                           const CellFrame& cell, std::size_t begin, std::size_t end) {
  const double half = 0.5 * dt;
  const double* const built = probe.built ? probe.built->data() : nullptr;
  const double* const chosen = probe.chosen ? probe.chosen->data() : nullptr;
  std::uint64_t list_bits = 0, candidate_bits = 0, speed_bits = 0;
  FLOWARREST_IVDEP
  for (std::size_t i = begin; i < end; ++i) {
    const Vec3 v = a.velocity[i] + (half / a.mass[i]) * a.force[i];
    a.velocity[i] = v;
    // The probe takes the new position from r, not from the array: Clang 16 left a loop that
    // read back what it had stored scalar.
    const Vec3 r = a.position[i] + dt * v;
    a.position[i] = r;
    a.omega[i] += (half / a.inertia[i]) * a.torque[i];
    if constexpr (Measure != DriftMeasure::nothing) take_speed(v.x(), v.y(), v.z(), speed_bits);
    if constexpr (Measure == DriftMeasure::displacements) {
      take_displacements(cell, r.x(), r.y(), r.z(), built, chosen, i, list_bits, candidate_bits);
    }
  }
  return {std::bit_cast<double>(list_bits), std::bit_cast<double>(candidate_bits),
          std::bit_cast<double>(speed_bits)};
}

// The second half kick of the spheres [begin, end) (a function of its own, as kick_and_drift()).
void second_kick(const IntegrationArrays& a, double half, std::size_t begin, std::size_t end) {
  FLOWARREST_IVDEP
  for (std::size_t i = begin; i < end; ++i) {
    a.velocity[i] += (half / a.mass[i]) * a.force[i];
    a.omega[i] += (half / a.inertia[i]) * a.torque[i];
  }
}

}  // namespace

void VelocityVerlet::first_half(const Box& box, Particles& p,
                                const DisplacementProbe* probe) const {
  const double dt = dt_;
  const IntegrationArrays a(p);
  const CellFrame cell(box);
  if (probe && probe->measures_displacements()) {
    for_each_chunk(a.size, threads_, [&](std::size_t c, std::size_t begin, std::size_t end) {
      const DriftMaxima m =
          kick_and_drift<DriftMeasure::displacements>(a, dt, *probe, cell, begin, end);
      (*probe->chunk_max)[c] = {m.list_sq, m.candidate_sq};
      if (probe->chunk_speed) (*probe->chunk_speed)[c] = m.speed_sq;
    });
  } else if (probe) {
    for_each_chunk(a.size, threads_, [&](std::size_t c, std::size_t begin, std::size_t end) {
      (*probe->chunk_speed)[c] =
          kick_and_drift<DriftMeasure::speeds>(a, dt, *probe, cell, begin, end).speed_sq;
    });
  } else {
    for_each_chunk(a.size, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
      kick_and_drift<DriftMeasure::nothing>(a, dt, DisplacementProbe{}, cell, begin, end);
    });
  }
}

void VelocityVerlet::second_half(Particles& p) const {
  for_each_chunk(p.size(), threads_, second_half_kicks(p));
}

ChunkWork VelocityVerlet::second_half_kicks(Particles& p) const {
  return [half = 0.5 * dt_, a = IntegrationArrays(p)](
             std::size_t, std::size_t begin, std::size_t end) { second_kick(a, half, begin, end); };
}

}  // namespace flowarrest
