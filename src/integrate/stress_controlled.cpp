#include "integrate/stress_controlled.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/chunks.hpp"
#include "core/errors.hpp"
#include "core/independent_iterations.hpp"
#include "neighbor/displacement_bounds.hpp"

namespace flowarrest {
namespace {

// The upper triangle of m, mirrored: the six components that the dynamics uses (LAMMPS' pressure
// tensor has only these; the contact virial of frictional spheres is not symmetric).
Mat3 upper_symmetric(const Mat3& m) {
  Mat3 s = m;
  s(1, 0) = m(0, 1);
  s(2, 0) = m(0, 2);
  s(2, 1) = m(1, 2);
  return s;
}

constexpr int off_diagonal[3][2] = {{1, 2}, {0, 2}, {0, 1}};  // yz, xz, xy (LAMMPS' Voigt order)

}  // namespace

Mat3 StressControlSpec::paper_stress(double pressure, double shear_stress) {
  Mat3 p = pressure * Mat3::Identity();
  p(0, 1) = p(1, 0) = -shear_stress;
  return p;
}

double StressControlSpec::paper_cell_mass(std::size_t n, double omega_g, double kn, double d) {
  if (!(omega_g > 0.0)) throw InputError("omega_g", std::to_string(omega_g), "must be positive");
  return static_cast<double>(n) * kn * d * d / (omega_g * omega_g);
}

StressControlSpec StressControlSpec::lammps_nph_sphere(const Mat3& applied_stress, std::size_t n,
                                                       double pdamp, double ptemp, double drag) {
  if (!(pdamp > 0.0)) throw InputError("Pdamp", std::to_string(pdamp), "must be positive");
  StressControlSpec spec;
  spec.applied_stress = applied_stress;
  spec.cell_mass = (static_cast<double>(n) + 1.0) * ptemp * pdamp * pdamp;
  spec.volumetric_drag = spec.shear_drag = 2.0 * drag / pdamp;
  spec.reference_reset_interval = 1;
  spec.flip_tilt = 0.6;
  return spec;
}

void StressControlSpec::validate(double dt) const {
  if (!applied_stress.allFinite()) {
    throw InputError("stress_control.applied_stress", "non-finite", "must be finite");
  }
  const double asymmetry = (applied_stress - applied_stress.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-12 * applied_stress.cwiseAbs().maxCoeff()) {
    throw InputError("stress_control.applied_stress", "asymmetric", "must be a symmetric tensor");
  }
  if (!(cell_mass > 0.0) || !std::isfinite(cell_mass)) {
    throw InputError("stress_control.cell_mass", std::to_string(cell_mass),
                     "must be positive and finite");
  }
  for (const auto& [name, gamma] : {std::pair{"stress_control.volumetric_drag", volumetric_drag},
                                    std::pair{"stress_control.shear_drag", shear_drag}}) {
    if (!(gamma >= 0.0) || !(gamma * dt < 2.0)) {
      throw InputError(name, std::to_string(gamma), "must be non-negative and below 2/dt");
    }
  }
  if (!(flip_tilt >= 0.5)) {
    throw InputError("stress_control.flip_tilt", std::to_string(flip_tilt),
                     "must be at least 0.5 (or infinity: never flip)");
  }
  const Vec3 diagonal = applied_stress.diagonal();
  if (couple_diagonal &&
      (diagonal.maxCoeff() - diagonal.minCoeff() > 1e-12 * applied_stress.cwiseAbs().maxCoeff())) {
    throw InputError("stress_control.couple_diagonal", "true",
                     "needs equal diagonal applied stresses (xx = yy = zz)");
  }
}

StressControlledIntegrator::StressControlledIntegrator(const StressControlSpec& spec, double dt)
    : spec_(spec), dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw InputError("dt", std::to_string(dt), "must be positive and finite");
  }
  spec_.validate(dt);
  // LAMMPS: pdrag_factor = 1 - dt Pdamp^-1 D at each half step, i.e. 1 - gamma dt / 2.
  drag_factor_diagonal_ = 1.0 - 0.5 * dt * spec_.volumetric_drag;
  drag_factor_shear_ = 1.0 - 0.5 * dt * spec_.shear_drag;
  target_pressure_ = spec_.applied_stress.trace() / 3.0;
}

void StressControlledIntegrator::set_cell_velocity(const Mat3& velocity) {
  if (velocity(1, 0) != 0.0 || velocity(2, 0) != 0.0 || velocity(2, 1) != 0.0) {
    throw InputError("cell velocity", "lower triangle non-zero", "must be upper triangular");
  }
  state_.cell_velocity = velocity;
  state_.mtk_rate =
      velocity.trace() / (3.0 * static_cast<double>(state_.particles > 0 ? state_.particles : 1));
}

namespace {

// The six sums of the kinetic tensor over the spheres [begin, end): xx, yy, zz, xy, xz, yz.
// Plain doubles, so that the loop vectorises (Eigen's 3x3 outer products and Vec3 locals would
// keep it scalar).
std::array<double, 6> kinetic_sums(const Particles& p, double rotation, std::size_t begin,
                                   std::size_t end) {
  const double* const v = p.velocity.data()->data();
  const double* const w = p.omega.data()->data();
  const double* const mass = p.mass.data();
  const double* const inertia = p.inertia.data();
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
#pragma omp simd reduction(+ : xx, yy, zz, xy, xz, yz)
  for (std::size_t i = begin; i < end; ++i) {
    const double m = mass[i], in = rotation * inertia[i];
    const double vx = v[3 * i], vy = v[3 * i + 1], vz = v[3 * i + 2];
    const double wx = w[3 * i], wy = w[3 * i + 1], wz = w[3 * i + 2];
    xx += m * vx * vx + in * wx * wx;
    yy += m * vy * vy + in * wy * wy;
    zz += m * vz * vz + in * wz * wz;
    xy += m * vx * vy + in * wx * wy;
    xz += m * vx * vz + in * wx * wz;
    yz += m * vy * vz + in * wy * wz;
  }
  return {xx, yy, zz, xy, xz, yz};
}

// The kinetic tensor from the sums of the chunks, added in chunk order.
Mat3 kinetic_tensor_of(const std::vector<std::array<double, 6>>& partial) {
  std::array<double, 6> sum{};
  for (const auto& q : partial) {
    for (int k = 0; k < 6; ++k) sum[k] += q[k];
  }
  Mat3 k;
  k << sum[0], sum[3], sum[4], sum[3], sum[1], sum[5], sum[4], sum[5], sum[2];
  return k;
}

// The chunks' sums, one array per thread that asks: the threads of a loop must write into the
// asking thread's vector (taken by reference), not their own.
std::vector<std::array<double, 6>>& chunk_sums_for(std::size_t particles) {
  thread_local std::vector<std::array<double, 6>> partial_sums;
  partial_sums.assign(std::max<std::size_t>(1, chunk_count(particles)), {});
  return partial_sums;
}

}  // namespace

Mat3 StressControlledIntegrator::kinetic_of(const Particles& p) const {
  // Summed by chunks (core/chunks.hpp), so that the tensor does not depend on the threads.
  const double rotation = spec_.rotational_kinetic_stress ? 1.0 : 0.0;
  std::vector<std::array<double, 6>>& partial = chunk_sums_for(p.size());
  for_each_chunk(p.size(), threads_, [&](std::size_t c, std::size_t begin, std::size_t end) {
    partial[c] = kinetic_sums(p, rotation, begin, end);
  });
  return kinetic_tensor_of(partial);
}

void StressControlledIntegrator::reset_reference(const Box& box) {
  state_.reference_h = box.h();
  state_.reference_volume = box.volume();
  update_reference_stress(box.h_inv());
}

void StressControlledIntegrator::update_reference_stress(const Mat3& h0_inv) {
  // Eq. 8: Sigma = V0 H0^-1 (sigma_a - p_a I) H0^-T.
  state_.reference_stress = state_.reference_volume * h0_inv *
                            (spec_.applied_stress - target_pressure_ * Mat3::Identity()) *
                            h0_inv.transpose();
}

void StressControlledIntegrator::setup(const Box& box, const Particles& p, const Mat3& virial) {
  state_.particles = p.size();
  if (state_.particles == 0)
    throw InputError("particles", "0", "the stress-controlled cell needs particles");
  state_.fixed_point = box.origin() + 0.5 * box.h().diagonal();
  state_.steps = 0;
  state_.elapsed_time = 0.0;
  state_.velocity_gradient_integral.setZero();
  state_.mtk_rate = state_.cell_velocity.trace() / (3.0 * static_cast<double>(state_.particles));
  reset_reference(box);
  state_.kinetic_tensor = kinetic_of(p);
  state_.internal_stress = upper_symmetric(virial + state_.kinetic_tensor) / box.volume();
  state_.ready = true;
}

void StressControlledIntegrator::kick_cell(const Box& box, const Mat3& virial,
                                           const Mat3& kinetic) {
  const Mat3& h = box.h();
  const double volume = box.volume();
  state_.internal_stress = upper_symmetric(virial + kinetic) * (1.0 / volume);
  const Mat3 deviatoric_force = h * state_.reference_stress * h.transpose();  // H Sigma H^T
  const double w = spec_.cell_mass;
  const double third_n = 3.0 * static_cast<double>(state_.particles);
  // MTK term: tr(K) / (3N) on the diagonal (Eq. 7's (1/3N) sum p^2/m).
  const double mtk_force = kinetic.trace() / third_n;
  const double half = 0.5 * dt_;
  Vec3 force;
  for (int k = 0; k < 3; ++k) {
    force[k] = (state_.internal_stress(k, k) - target_pressure_) * volume / w + mtk_force / w;
    force[k] -= deviatoric_force(k, k) / w;
  }
  if (spec_.couple_diagonal) force.setConstant(force.sum() / 3.0);
  for (int k = 0; k < 3; ++k) {
    state_.cell_velocity(k, k) += force[k] * half;
    state_.cell_velocity(k, k) *= drag_factor_diagonal_;
  }
  state_.mtk_rate = state_.cell_velocity.trace() / third_n;
  for (const auto& ab : off_diagonal) {
    const int a = ab[0], b = ab[1];
    double f = state_.internal_stress(a, b) * volume / w;
    f -= deviatoric_force(a, b) / w;
    state_.cell_velocity(a, b) += f * half;
    state_.cell_velocity(a, b) *= drag_factor_shear_;
  }
}

Box StressControlledIntegrator::moved_half(const Box& box) const {
  // LAMMPS FixNH::remap with dto = dt/2: the tilts by a quarter of dto on each side of the
  // dilation of the lengths about the fixed point. As in LAMMPS, the tilt updates use the
  // lengths from before the call (its h[0..2] are refreshed only at the end).
  const Mat3& e = state_.cell_velocity;
  const Mat3& h = box.h();
  const double dto = 0.5 * dt_;
  const double dto2 = dto / 2.0, dto4 = dto / 4.0, dto8 = dto / 8.0;
  const double ly = h(1, 1), lz = h(2, 2);
  double xy = h(0, 1), xz = h(0, 2), yz = h(1, 2);
  auto move_tilts = [&] {
    double f = std::exp(dto8 * e(0, 0));
    xz *= f;
    xz += dto4 * (e(0, 1) * yz + e(0, 2) * lz);
    xz *= f;
    f = std::exp(dto4 * e(1, 1));
    yz *= f;
    yz += dto2 * (e(1, 2) * lz);
    yz *= f;
    f = std::exp(dto4 * e(0, 0));
    xy *= f;
    xy += dto2 * (e(0, 1) * ly);
    xy *= f;
    f = std::exp(dto8 * e(0, 0));
    xz *= f;
    xz += dto4 * (e(0, 1) * yz + e(0, 2) * lz);
    xz *= f;
  };
  move_tilts();
  Vec3 lo = box.origin();
  Vec3 hi;
  for (int k = 0; k < 3; ++k) {
    const double f = std::exp(dto * e(k, k));
    hi[k] = (lo[k] + h(k, k) - state_.fixed_point[k]) * f + state_.fixed_point[k];
    lo[k] = (lo[k] - state_.fixed_point[k]) * f + state_.fixed_point[k];
  }
  move_tilts();
  Mat3 moved;
  moved << hi[0] - lo[0], xy, xz, 0.0, hi[1] - lo[1], yz, 0.0, 0.0, hi[2] - lo[2];
  return Box(moved, lo);
}

namespace {

// The map x -> a x + b that takes Cartesian positions in `from` to the same fractional
// coordinates in `to` (a = H_to H_from^-1, upper triangular).
struct AffineMap {
  double a00, a01, a02, a11, a12, a22;
  Vec3 b;
  AffineMap(const Box& from, const Box& to) {
    const Mat3 a = to.h() * from.h_inv();
    a00 = a(0, 0), a01 = a(0, 1), a02 = a(0, 2), a11 = a(1, 1), a12 = a(1, 2), a22 = a(2, 2);
    b = to.origin() - apply_linear(from.origin());
  }
  Vec3 apply_linear(const Vec3& x) const {
    return Vec3(a00 * x.x() + a01 * x.y() + a02 * x.z(), a11 * x.y() + a12 * x.z(), a22 * x.z());
  }
  Vec3 operator()(const Vec3& x) const { return apply_linear(x) + b; }
};

// LAMMPS nh_v_press: v scaled by exp(-(omega_dot_kk + tr/3N) dt/4), the off-diagonal coupling
// -omega_dot v dt/2 (upper triangle, x first), and the scaling again.
struct VelocityScaling {
  Vec3 scale;
  double exy, exz, eyz, half;
  VelocityScaling(const Mat3& e, double mtk_rate, double dt)
      : scale(std::exp(-0.25 * dt * (e(0, 0) + mtk_rate)),
              std::exp(-0.25 * dt * (e(1, 1) + mtk_rate)),
              std::exp(-0.25 * dt * (e(2, 2) + mtk_rate))),
        exy(e(0, 1)),
        exz(e(0, 2)),
        eyz(e(1, 2)),
        half(0.5 * dt) {}
  void operator()(Vec3& v) const {
    v = v.cwiseProduct(scale);
    v.x() += -half * (v.y() * exy + v.z() * exz);
    v.y() += -half * v.z() * eyz;
    v = v.cwiseProduct(scale);
  }
};

// The spheres' half kick and drift, [begin, end). With Measure, also the largest squared speed
// of the drift and (DriftMeasure::displacements) the largest squared displacements from the
// probe's references in the cell `after` the drift. A function of its own, with everything as
// arguments, so that the loop vectorises (neighbor/displacement_probe.hpp).
template <DriftMeasure Measure>
DriftMaxima kick_and_drift(const IntegrationArrays& a, const VelocityScaling& scale,
                           const AffineMap& to_middle, const AffineMap& to_end, double dt,
                           const DisplacementProbe& probe, const CellFrame& after,
                           std::size_t begin, std::size_t end) {
  const double half = 0.5 * dt;
  const double* const built = probe.built ? probe.built->data() : nullptr;
  const double* const chosen = probe.chosen ? probe.chosen->data() : nullptr;
  std::uint64_t list_bits = 0, candidate_bits = 0, speed_bits = 0;
  FLOWARREST_IVDEP
  for (std::size_t i = begin; i < end; ++i) {
    Vec3 v = a.velocity[i];
    scale(v);
    v += (half / a.mass[i]) * a.force[i];
    a.velocity[i] = v;
    a.omega[i] += (half / a.inertia[i]) * a.torque[i];
    // The probe takes the new position from r, not from the array: Clang 16 left a loop that
    // read back what it had stored scalar.
    const Vec3 r = to_end(to_middle(a.position[i]) + dt * v);
    a.position[i] = r;
    if constexpr (Measure != DriftMeasure::nothing) take_speed(v.x(), v.y(), v.z(), speed_bits);
    if constexpr (Measure == DriftMeasure::displacements) {
      take_displacements(after, r.x(), r.y(), r.z(), built, chosen, i, list_bits, candidate_bits);
    }
  }
  return {std::bit_cast<double>(list_bits), std::bit_cast<double>(candidate_bits),
          std::bit_cast<double>(speed_bits)};
}

// The second half kick and velocity scaling of the spheres [begin, end) (a function of its own, as
// kick_and_drift()).
void second_kick(const IntegrationArrays& a, const VelocityScaling& scale, double half,
                 std::size_t begin, std::size_t end) {
  FLOWARREST_IVDEP
  for (std::size_t i = begin; i < end; ++i) {
    Vec3 v = a.velocity[i] + (half / a.mass[i]) * a.force[i];
    scale(v);
    a.velocity[i] = v;
    a.omega[i] += (half / a.inertia[i]) * a.torque[i];
  }
}

}  // namespace

void StressControlledIntegrator::first_half(Box& box, Particles& p, const Mat3& virial,
                                            const DisplacementProbe* probe) {
  if (!state_.ready) throw SimulationError("stress-controlled integrator: first_half before setup");
  ++state_.steps;
  // LAMMPS recomputes the kinetic tensor here; the velocities are those the last second_half()
  // (or setup(), or the restored state) left, whose tensor state_.kinetic_tensor already holds, so
  // the pass over the spheres is saved (it was a third of the cell's cost per step).
  if (spec_.reference_reset_interval > 0 && state_.steps % spec_.reference_reset_interval == 0) {
    reset_reference(box);
  }
  kick_cell(box, virial, state_.kinetic_tensor);

  // The cell moves by half a step, the spheres drift, the cell moves by the other half (LAMMPS:
  // remap, nve_x, remap), the spheres carried in fractional coordinates by each half.
  const Box middle = moved_half(box);
  const Box end = moved_half(middle);
  const AffineMap to_middle(box, middle), to_end(middle, end);
  const VelocityScaling scale(state_.cell_velocity, state_.mtk_rate, dt_);
  const double dt = dt_;
  const IntegrationArrays a(p);
  const CellFrame after(end);
  // The drift's displacements dt v, added in the middle cell, are stretched by the second half
  // of the cell's move by at most this (neighbor/displacement_bounds.hpp).
  drift_stretch_ = spectral_norm_bound(end.h() * middle.h_inv());
  if (probe && probe->measures_displacements()) {
    for_each_chunk(a.size, threads_, [&](std::size_t c, std::size_t begin, std::size_t end) {
      const DriftMaxima m = kick_and_drift<DriftMeasure::displacements>(
          a, scale, to_middle, to_end, dt, *probe, after, begin, end);
      (*probe->chunk_max)[c] = {m.list_sq, m.candidate_sq};
      if (probe->chunk_speed) (*probe->chunk_speed)[c] = m.speed_sq;
    });
  } else if (probe) {
    for_each_chunk(a.size, threads_, [&](std::size_t c, std::size_t begin, std::size_t end) {
      (*probe->chunk_speed)[c] = kick_and_drift<DriftMeasure::speeds>(a, scale, to_middle, to_end,
                                                                      dt, *probe, after, begin, end)
                                     .speed_sq;
    });
  } else {
    for_each_chunk(a.size, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
      kick_and_drift<DriftMeasure::nothing>(a, scale, to_middle, to_end, dt, DisplacementProbe{},
                                            after, begin, end);
    });
  }
  box = end;
  state_.velocity_gradient_integral += dt_ * state_.cell_velocity;
  state_.elapsed_time += dt_;
}

void StressControlledIntegrator::second_half(const Box& box, Particles& p, const Mat3& virial) {
  for_each_chunk(p.size(), threads_, second_half_kicks(p));
  finish_second_half(box, virial);
}

ChunkWork StressControlledIntegrator::second_half_kicks(Particles& p) {
  // As LAMMPS' final_integrate: kick, scaling, then the kinetic tensor of the scaled velocities,
  // each chunk's sums right after its kick (kinetic_of()'s sums, in the same pass over the chunk:
  // on two threads each parallel loop's start and end cost some 3 us, docs/performance.md).
  kick_sums_.assign(std::max<std::size_t>(1, chunk_count(p.size())), {});
  return [scale = VelocityScaling(state_.cell_velocity, state_.mtk_rate, dt_), half = 0.5 * dt_,
          rotation = spec_.rotational_kinetic_stress ? 1.0 : 0.0, a = IntegrationArrays(p), &p,
          sums = kick_sums_.data()](std::size_t c, std::size_t begin, std::size_t end) {
    second_kick(a, scale, half, begin, end);
    sums[c] = kinetic_sums(p, rotation, begin, end);
  };
}

void StressControlledIntegrator::finish_second_half(const Box& box, const Mat3& virial) {
  state_.kinetic_tensor = kinetic_tensor_of(kick_sums_);
  kick_cell(box, virial, state_.kinetic_tensor);
}

void StressControlledIntegrator::on_flip(const CellFlip& flip) {
  state_.reference_h = state_.reference_h * flip.basis.cast<double>();
  update_reference_stress(state_.reference_h.inverse());
}

Mat3 StressControlledIntegrator::drag_stress(const Box& box) const {
  const double scale = spec_.cell_mass / box.volume();
  Mat3 d = Mat3::Zero();
  for (int k = 0; k < 3; ++k) d(k, k) = spec_.volumetric_drag * scale * state_.cell_velocity(k, k);
  for (const auto& ab : off_diagonal) {
    d(ab[0], ab[1]) = d(ab[1], ab[0]) =
        spec_.shear_drag * scale * state_.cell_velocity(ab[0], ab[1]);
  }
  return d;
}

double StressControlledIntegrator::cell_energy(const Box& box) const {
  const double kinetic =
      0.5 * spec_.cell_mass * state_.cell_velocity.cwiseProduct(state_.cell_velocity).sum();
  const Mat3& h = box.h();
  const double strain =
      0.5 * (state_.reference_stress *
             (h.transpose() * h - state_.reference_h.transpose() * state_.reference_h))
                .trace();
  return kinetic + target_pressure_ * (box.volume() - state_.reference_volume) + strain;
}

double StressControlledIntegrator::conserved_quantity(const Box& box, const Particles& p,
                                                      double potential_energy) const {
  double kinetic = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    kinetic += p.mass[i] * p.velocity[i].squaredNorm() + p.inertia[i] * p.omega[i].squaredNorm();
  }
  return 0.5 * kinetic + potential_energy + cell_energy(box);
}

StressControlledIntegrator::Snapshot StressControlledIntegrator::snapshot() const {
  return state_;
}

void StressControlledIntegrator::restore(const Snapshot& s) {
  state_ = s;
}

}  // namespace flowarrest
