// The stress-controlled cell (physics.md "Box dynamics", the paper's Appendix Eqs. 7-8): the
// modularly invariant MTK / Parrinello-Rahman equations of Shinoda et al. 2004 for all six
// components of an upper-triangular cell H, with spheres that rotate, integrated as LAMMPS
// `fix nph/sphere ... pchain 0 ptemp T nreset n drag D flip yes` does (fix_nh.cpp), so that the
// same state gives the same trajectory in both programs. docs/stress_control.md has the
// equations, the conventions and the differences with the paper.
//
// State: the cell velocity omega_dot, an upper-triangular matrix with dH/dt = omega_dot H, so
// that it is the cell's velocity gradient L. Equations of motion, with W the cell mass, P the
// internal pressure tensor (contact virial plus kinetic tensor, over V), P_a the applied stress,
// p_a = tr(P_a)/3, Sigma = V0 H0^-1 (P_a - p_a I) H0^-T from the reference cell H0, and
// K = sum m v v (the kinetic tensor):
//   W d(omega_dot)_ab/dt = V (P - p_a I)_ab - (H Sigma H^T)_ab + delta_ab tr(K)/(3N)
//                          - gamma_ab W (omega_dot)_ab                      (a <= b)
//   dv/dt = F/m - omega_dot v - tr(omega_dot)/(3N) v,     d(omega)/dt = T/I
//   dr/dt = v + omega_dot r   (the cell carries the spheres in fractional coordinates)
// with gamma the volumetric drag on the diagonal and the shear drag off it.
//
// Sign convention: every stress here is a pressure tensor, compressive positive (LAMMPS'
// convention). The Cauchy stress is its negative. A positive Cauchy shear stress tau in xy,
// which tilts the cell towards +xy, is the applied P_a,xy = -tau: use paper_stress(p_a, tau_a).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "core/chunks.hpp"
#include "core/types.hpp"
#include "neighbor/displacement_probe.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct StressControlSpec {
  // Applied stress P_a as a pressure tensor (compressive positive), symmetric.
  Mat3 applied_stress = Mat3::Zero();
  // Cell mass W, the same for the six components (physics.md: W_g = N kn d^2 / omega_g^2;
  // LAMMPS: (N + 1) k T_p Pdamp^2).
  double cell_mass = 0.0;
  // Linear drag rates on the cell velocity, 1/tau0: d(omega_dot)/dt gets -gamma omega_dot,
  // applied as LAMMPS does (omega_dot *= 1 - gamma dt/2 after each half-step kick). LAMMPS
  // `drag D` with period Pdamp is gamma = 2 D / Pdamp on all six components.
  double volumetric_drag = 0.0;  // diagonal components (dilation, compaction)
  double shear_drag = 0.0;       // off-diagonal components (shear)
  // The reference cell H0 (and V0) is reset to the current cell every this many steps (LAMMPS
  // `nreset`; the paper and physics.md: every step). 0: the cell at setup stays the reference.
  std::uint64_t reference_reset_interval = 1;
  // The cell is flipped (Box::flipped) at a neighbour-list rebuild when a tilt passes this
  // fraction of its length (LAMMPS: 0.6). Infinity: never.
  double flip_tilt = 0.6;
  // LAMMPS computes the kinetic tensor with compute temp/sphere, which adds the rotational terms
  // sum I omega omega to sum m v v (in the pressure tensor and in the MTK term). Set false for
  // the translational tensor only (then, without torques, the dynamics conserves its energy
  // also for spinning spheres).
  bool rotational_kinetic_stress = true;
  // The three diagonal components move together (LAMMPS `couple xyz`): each is driven by the
  // mean of the three diagonal forces, so the cell dilates isotropically and keeps its aspect
  // ratios, and a long shear flow cannot flatten it. Only the mean diagonal stress is then held
  // at p_a; the normal-stress differences are free. Needs equal diagonal applied stresses.
  bool couple_diagonal = false;

  // P_a = p_a I - tau_a (e1 e2 + e2 e1): pressure p_a and a positive Cauchy shear stress tau_a
  // in xy (the paper's sigma_a = p_a I + tau_a (e1 e2 + e2 e1) with its shear written as Cauchy
  // stress; LAMMPS target xy = -tau_a).
  static Mat3 paper_stress(double pressure, double shear_stress);
  // W_g = N kn d^2 / omega_g^2 (physics.md).
  static double paper_cell_mass(std::size_t n, double omega_g, double kn = 1.0, double d = 1.0);
  // The cell of LAMMPS `fix nph/sphere x Pxx Pxx Pdamp y .. z .. xy Pxy Pxy Pdamp xz .. yz ..
  // ptemp T drag D nreset 1 pchain 0 flip yes`, in LJ units: W = (N + 1) T Pdamp^2, gamma =
  // 2 D / Pdamp for all components.
  static StressControlSpec lammps_nph_sphere(const Mat3& applied_stress, std::size_t n,
                                             double pdamp, double ptemp, double drag);

  // Throws InputError naming the field at fault.
  void validate(double dt) const;
};

class StressControlledIntegrator {
 public:
  StressControlledIntegrator(const StressControlSpec& spec, double dt);

  const StressControlSpec& spec() const { return spec_; }
  double dt() const { return dt_; }
  // Threads of the passes over the spheres (results do not depend on their number).
  void set_threads(int threads) { threads_ = threads; }

  // Takes the cell as the reference cell and its centre as the fixed point of the dilation
  // (LAMMPS: the centre when the fix is defined) and computes the internal stress; forces and
  // the contact virial must be those of the current state. The cell velocity is kept.
  void setup(const Box& box, const Particles& p, const Mat3& virial);
  // Before the new forces (LAMMPS initial_integrate): cell kick, velocity scaling, kick of v and
  // omega, drift of the spheres and of the cell. virial: the contact virial of the current forces.
  // The velocities must be those that setup(), restore() or the last second_half() left: their
  // kinetic tensor is reused, not recomputed. A probe (neighbor/displacement_probe.hpp) gets the
  // drift's largest speed and, when it has references, the spheres' displacements from them.
  void first_half(Box& box, Particles& p, const Mat3& virial,
                  const DisplacementProbe* probe = nullptr);
  // A bound on how much the last first_half()'s second half of the cell's move stretched the
  // drift's displacements dt v (which are added in the cell halfway): the spectral norm of
  // H_end H_middle^-1, bounded (neighbor/displacement_bounds.hpp).
  double drift_stretch() const { return drift_stretch_; }
  // After the new forces (LAMMPS final_integrate): kick, velocity scaling, cell kick.
  void second_half(const Box& box, Particles& p, const Mat3& virial);
  // The same in two parts, for a caller that hands out the chunks of spheres (core/chunks.hpp):
  // the kick and velocity scaling of a chunk's spheres, with the chunk's kinetic sums (the work
  // refers to p's arrays and to this integrator); then, after every chunk's work, the kinetic
  // tensor and the cell kick.
  ChunkWork second_half_kicks(Particles& p);
  void finish_second_half(const Box& box, const Mat3& virial);
  // The cell was flipped (H -> H basis): the reference cell follows, which keeps H Sigma H^T and
  // the strain energy unchanged (LAMMPS keeps its old reference until the next reset; with
  // nreset 1 that changes the deviatoric force of the half-step after a flip).
  void on_flip(const CellFlip& flip);

  // The cell velocity omega_dot = L, upper triangular.
  const Mat3& cell_velocity() const { return state_.cell_velocity; }
  void set_cell_velocity(const Mat3& velocity);
  // The integral of L dt since setup (per step: dt times the omega_dot that moves the cell),
  // and the time since setup; flips leave both unchanged.
  const Mat3& velocity_gradient_integral() const { return state_.velocity_gradient_integral; }
  double elapsed_time() const { return state_.elapsed_time; }
  std::uint64_t steps() const { return state_.steps; }

  // The internal stress of the last cell kick: (contact virial + kinetic tensor) / V, symmetric
  // (its upper triangle is what the dynamics uses).
  const Mat3& internal_stress() const { return state_.internal_stress; }
  const Mat3& kinetic_tensor() const {
    return state_.kinetic_tensor;
  }  // of that kick, unscaled by V
  // The stress carried by the drag at the current cell velocity: gamma_ab W L_ab / V for a <= b
  // (mirrored below the diagonal). At steady cell motion the internal stress is the applied
  // stress plus this (physics.md: the drag acts as a dashpot in parallel with the packing).
  Mat3 drag_stress(const Box& box) const;

  const Mat3& reference_cell() const { return state_.reference_h; }
  double reference_volume() const { return state_.reference_volume; }
  double target_pressure() const { return target_pressure_; }
  // Sigma = V0 H0^-1 (P_a - p_a I) H0^-T.
  const Mat3& reference_stress() const { return state_.reference_stress; }

  // The cell's share of the conserved quantity: sum over the six components of
  // W omega_dot^2 / 2, plus p_a (V - V0), plus the strain energy tr(Sigma (H^T H - H0^T H0)) / 2.
  double cell_energy(const Box& box) const;
  // Particles' kinetic energy (translation and rotation) + potential + cell_energy: constant in
  // time for zero drag and a fixed reference cell (reference_reset_interval 0), when no torques
  // act or the rotational kinetic stress is off, up to the integration error.
  double conserved_quantity(const Box& box, const Particles& p, double potential_energy) const;

  // The integrator's dynamic state, which it keeps in this one record (so that checkpoints,
  // run/checkpoint.hpp, store what the integrator uses, with no second list to keep in step):
  // restore() of a snapshot() on an integrator made with the same spec and dt continues bitwise
  // as the original.
  struct Snapshot {
    std::uint64_t particles = 0;
    Vec3 fixed_point = Vec3::Zero();
    Mat3 cell_velocity = Mat3::Zero();
    double mtk_rate = 0.0;  // tr(omega_dot) / (3N), as set by the last cell kick
    Mat3 reference_h = Mat3::Identity();
    double reference_volume = 0.0;
    Mat3 reference_stress = Mat3::Zero();  // Sigma = V0 H0^-1 (P_a - p_a I) H0^-T
    Mat3 internal_stress = Mat3::Zero();
    Mat3 kinetic_tensor = Mat3::Zero();
    Mat3 velocity_gradient_integral = Mat3::Zero();
    double elapsed_time = 0.0;
    std::uint64_t steps = 0;
    bool ready = false;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& snapshot);
  // Recomputes the kinetic tensor that the next first_half() uses from the current velocities:
  // after restore(), since the stored one was computed under the spec of the run that wrote it
  // (a checkpoint may start a run with, e.g., another rotational_kinetic_stress). For the same
  // spec it gives the stored tensor bit for bit.
  void refresh_kinetic_tensor(const Particles& p) { state_.kinetic_tensor = kinetic_of(p); }

 private:
  Mat3 kinetic_of(const Particles& p) const;
  void reset_reference(const Box& box);
  void update_reference_stress(const Mat3& h0_inv);
  void kick_cell(const Box& box, const Mat3& virial, const Mat3& kinetic);
  // One half-step (dt/2) of dH/dt = omega_dot H in LAMMPS' time-symmetric order.
  Box moved_half(const Box& box) const;

  StressControlSpec spec_;
  double dt_;
  int threads_ = 1;
  double drag_factor_diagonal_;
  double drag_factor_shear_;
  double target_pressure_ = 0.0;
  Snapshot state_;  // everything that evolves, kept in the one record checkpoints store
  std::vector<std::array<double, 6>> kick_sums_;  // the second half's kinetic sums, per chunk
  double drift_stretch_ = 1.0;                    // drift_stretch()
};

}  // namespace flowarrest
