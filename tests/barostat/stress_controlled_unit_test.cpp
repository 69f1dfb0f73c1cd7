// The stress-controlled integrator on analytic cases: the cell under a constant cell velocity
// moves as exp(L t) H, free spheres slow down as exp(-(L + tr(L)/3N) t) v, the drag decays the
// cell velocity, the cell is pushed the right way, and a flip changes nothing of the dynamics.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "core/errors.hpp"
#include "integrate/stress_controlled.hpp"
#include "run/simulation.hpp"

namespace flowarrest {
namespace {

// exp(m) by scaling and squaring of a Taylor series (m is small here).
Mat3 expm(const Mat3& m) {
  const Mat3 a = m / 1024.0;
  Mat3 sum = Mat3::Identity(), term = Mat3::Identity();
  for (int k = 1; k < 20; ++k) {
    term = term * a / k;
    sum += term;
  }
  for (int k = 0; k < 10; ++k) sum = sum * sum;
  return sum;
}

Particles one_sphere(const Vec3& r, const Vec3& v) {
  Particles p;
  p.add(1, 1.0, 6.0 / 3.14159265358979323846, r);
  p.velocity[0] = v;
  return p;
}

StressControlSpec free_cell(double mass) {
  StressControlSpec spec;
  spec.cell_mass = mass;
  spec.reference_reset_interval = 1;
  return spec;
}

Mat3 test_velocity() {
  Mat3 e;
  e << 2e-2, -1.5e-2, 8e-3, 0.0, -1e-2, 1.2e-2, 0.0, 0.0, 5e-3;
  return e;
}

TEST(StressControlledIntegrator, CellFollowsExponentialOfConstantVelocity) {
  const double dt = 0.02;
  StressControlledIntegrator cell(free_cell(1.0), dt);
  Box box = Box::from_lammps(Vec3(-1, 2, 0.5), Vec3(10, 11, 12), 1.0, -2.0, 3.0);
  const Box start = box;
  const Vec3 s0(0.3, 0.6, 0.9);
  Particles p = one_sphere(box.cartesian(s0), Vec3::Zero());
  const Mat3 e = test_velocity();
  cell.set_cell_velocity(e);
  cell.setup(box, p, Mat3::Zero());
  const int steps = 200;
  for (int s = 0; s < steps; ++s) {
    cell.first_half(box, p, Mat3::Zero());
    cell.second_half(box, p, Mat3::Zero());
  }
  const double t = steps * dt;
  // No stress anywhere: the cell velocity stays as it was.
  EXPECT_EQ(cell.cell_velocity(), e);
  const Mat3 expected = expm(e * t) * start.h();
  const double error = (box.h() - expected).cwiseAbs().maxCoeff() / start.h().cwiseAbs().maxCoeff();
  std::cout << "cell after " << steps << " steps of constant L: relative error " << error << "\n";
  // LAMMPS' remap updates the tilts with the lengths from before each half-step, which makes it
  // first-order accurate in products of L's components: 2.8e-6 here (|L t| ~ 0.1), halving with
  // dt; with the strain rates of a packing (|L| ~ 1e-4) it is far below round-off per step.
  EXPECT_LT(error, 5e-6);
  // The lengths scale about the centre of the starting cell.
  const Vec3 centre = start.origin() + 0.5 * start.h().diagonal();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(box.origin()[k] + 0.5 * box.h()(k, k), centre[k], 1e-12 * box.h()(k, k));
  }
  // A sphere at rest is carried in fractional coordinates.
  EXPECT_LT((box.fractional(p.position[0]) - s0).norm(), 1e-13);
  EXPECT_EQ(p.velocity[0], Vec3::Zero());
  EXPECT_LT((cell.velocity_gradient_integral() - t * e).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(cell.elapsed_time(), t, 1e-12);
}

TEST(StressControlledIntegrator, FreeSphereSlowsDownWithTheCell) {
  const double dt = 0.02;
  // A cell so heavy that the sphere's kinetic stress does not move it.
  StressControlledIntegrator cell(free_cell(1e40), dt);
  Box box = Box::cube(20.0);
  const Vec3 v0(0.1, -0.2, 0.3);
  Particles p = one_sphere(Vec3(1, 2, 3), v0);
  const Mat3 e = test_velocity();
  cell.set_cell_velocity(e);
  cell.setup(box, p, Mat3::Zero());
  const int steps = 300;
  for (int s = 0; s < steps; ++s) {
    cell.first_half(box, p, Mat3::Zero());
    cell.second_half(box, p, Mat3::Zero());
  }
  // dv/dt = -(L + tr(L)/(3N) I) v with N = 1.
  const double t = steps * dt;
  const Mat3 rate = e + e.trace() / 3.0 * Mat3::Identity();
  const Vec3 expected = expm(-rate * t) * v0;
  const double error = (p.velocity[0] - expected).norm() / v0.norm();
  std::cout << "free sphere velocity after " << steps << " steps: relative error " << error << "\n";
  // First order too (3.9e-6 here, halving with dt): LAMMPS' off-diagonal coupling drops the
  // dt^2 L_xy L_yz term of exp(-L dt/2).
  EXPECT_LT(error, 5e-6);
  EXPECT_LT((cell.cell_velocity() - e).cwiseAbs().maxCoeff(), 1e-30);
}

TEST(StressControlledIntegrator, DragDecaysTheCellVelocity) {
  const double dt = 0.02;
  StressControlSpec spec = free_cell(1.0);
  spec.volumetric_drag = 0.3;
  spec.shear_drag = 0.05;
  StressControlledIntegrator cell(spec, dt);
  Box box = Box::cube(20.0);
  Particles p = one_sphere(Vec3(1, 2, 3), Vec3::Zero());
  const Mat3 e = test_velocity();
  cell.set_cell_velocity(e);
  cell.setup(box, p, Mat3::Zero());
  const int steps = 100;
  for (int s = 0; s < steps; ++s) {
    cell.first_half(box, p, Mat3::Zero());
    cell.second_half(box, p, Mat3::Zero());
  }
  const double diagonal = std::pow(1.0 - 0.5 * dt * 0.3, 2 * steps);
  const double shear = std::pow(1.0 - 0.5 * dt * 0.05, 2 * steps);
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      EXPECT_NEAR(cell.cell_velocity()(a, b), e(a, b) * (a == b ? diagonal : shear), 1e-15);
    }
  }
  // The drag's stress: gamma W L / V.
  const Mat3 drag = cell.drag_stress(box);
  EXPECT_DOUBLE_EQ(drag(0, 0), 0.3 * cell.cell_velocity()(0, 0) / box.volume());
  EXPECT_DOUBLE_EQ(drag(0, 1), 0.05 * cell.cell_velocity()(0, 1) / box.volume());
  EXPECT_DOUBLE_EQ(drag(1, 0), drag(0, 1));
}

TEST(StressControlledIntegrator, StressImbalancePushesTheCell) {
  const double dt = 0.02;
  StressControlSpec spec = free_cell(100.0);
  spec.applied_stress = StressControlSpec::paper_stress(1e-3, 2e-4);
  StressControlledIntegrator cell(spec, dt);
  Box box = Box::cube(10.0);
  Particles p = one_sphere(Vec3(1, 2, 3), Vec3::Zero());
  // An internal pressure above the applied one and no internal shear stress.
  const Mat3 virial = 2e-3 * box.volume() * Mat3::Identity();
  cell.setup(box, p, virial);
  cell.first_half(box, p, virial);
  cell.second_half(box, p, virial);
  const Mat3& l = cell.cell_velocity();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(l(k, k), 2 * 0.5 * dt * (2e-3 - 1e-3) * 1000.0 / 100.0, 1e-8);
  }
  // Applied P_xy = -tau (a positive Cauchy shear stress): the cell tilts towards +xy.
  EXPECT_GT(l(0, 1), 0.0);
  EXPECT_NEAR(l(0, 1), dt * 2e-4 * 1000.0 / 100.0, 1e-8);
  EXPECT_NEAR(l(0, 2), 0.0, 1e-15);
  EXPECT_NEAR(l(1, 2), 0.0, 1e-15);
  EXPECT_GT(box.xy(), 0.0);
  EXPECT_GT(box.volume(), 1000.0);
  EXPECT_LT((cell.internal_stress() - virial / box.volume()).cwiseAbs().maxCoeff(), 1e-18);
}

TEST(StressControlledIntegrator, FlipLeavesDeviatoricForceAndEnergyUnchanged) {
  StressControlSpec spec = free_cell(50.0);
  spec.applied_stress = StressControlSpec::paper_stress(1e-3, 3e-4);
  spec.applied_stress(1, 2) = spec.applied_stress(2, 1) = 1e-4;
  spec.applied_stress(0, 0) += 2e-4;
  spec.reference_reset_interval = 0;
  StressControlledIntegrator cell(spec, 0.02);
  Box box = Box::from_lammps(Vec3::Zero(), Vec3(10, 9, 8), 6.5, 1.0, -2.0);
  Particles p = one_sphere(Vec3(1, 2, 3), Vec3(0.01, 0.02, -0.01));
  cell.set_cell_velocity(test_velocity() * 0.1);
  cell.setup(box, p, Mat3::Zero());
  for (int s = 0; s < 50; ++s) {
    cell.first_half(box, p, Mat3::Zero());
    cell.second_half(box, p, Mat3::Zero());
  }
  ASSERT_GE(box.xy(), 0.6 * box.lx());
  const auto flip = box.flipped(0.6);
  ASSERT_TRUE(flip.has_value());
  const Mat3 force_before = box.h() * cell.reference_stress() * box.h().transpose();
  const double energy_before = cell.cell_energy(box);
  cell.on_flip(*flip);
  const Mat3 force_after = flip->box.h() * cell.reference_stress() * flip->box.h().transpose();
  EXPECT_LT((force_after - force_before).cwiseAbs().maxCoeff(),
            1e-12 * force_before.cwiseAbs().maxCoeff());
  EXPECT_NEAR(cell.cell_energy(flip->box), energy_before, 1e-12 * std::abs(energy_before));
  EXPECT_NE(energy_before, 0.0);
}

TEST(StressControlledIntegrator, CellEnergyVanishesAtSetup) {
  StressControlSpec spec = free_cell(50.0);
  spec.applied_stress = StressControlSpec::paper_stress(1e-3, 3e-4);
  StressControlledIntegrator cell(spec, 0.02);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(10, 9, 8), 2.0, 1.0, -2.0);
  Particles p = one_sphere(Vec3(1, 2, 3), Vec3(0.1, 0.0, 0.0));
  cell.setup(box, p, Mat3::Zero());
  EXPECT_NEAR(cell.cell_energy(box), 0.0, 1e-18);
  EXPECT_DOUBLE_EQ(cell.conserved_quantity(box, p, 0.25), 0.5 * p.mass[0] * 0.01 + 0.25);
  EXPECT_DOUBLE_EQ(cell.target_pressure(), 1e-3);
}

TEST(StressControlSpec, FactoriesAndConventions) {
  const Mat3 a = StressControlSpec::paper_stress(1e-4, 3e-5);
  EXPECT_EQ(a(0, 0), 1e-4);
  EXPECT_EQ(a(2, 2), 1e-4);
  EXPECT_EQ(a(0, 1), -3e-5);
  EXPECT_EQ(a(1, 0), -3e-5);
  EXPECT_EQ(a(0, 2), 0.0);
  EXPECT_DOUBLE_EQ(StressControlSpec::paper_cell_mass(1000, 0.1), 1e5);
  const StressControlSpec l = StressControlSpec::lammps_nph_sphere(a, 1000, 10.0, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(l.cell_mass, 1001.0 * 100.0);
  EXPECT_DOUBLE_EQ(l.volumetric_drag, 2e-3);
  EXPECT_DOUBLE_EQ(l.shear_drag, 2e-3);
  EXPECT_EQ(l.reference_reset_interval, 1u);
  EXPECT_EQ(l.flip_tilt, 0.6);
  EXPECT_EQ(l.applied_stress, a);
}

// LAMMPS `couple xyz`: the diagonal of the cell moves as one, driven by the mean of the three
// diagonal forces, so that an anisotropic internal stress changes the volume but not the cell's
// aspect ratios; uncoupled, the same stress stretches one side and shrinks another.
TEST(StressControlledIntegrator, CoupledDiagonalKeepsTheAspectRatios) {
  const double dt = 0.02;
  Mat3 h;
  h << 10.0, 1.0, 0.0, 0.0, 12.0, 0.5, 0.0, 0.0, 8.0;
  Mat3 virial = Mat3::Zero();
  virial.diagonal() << 3e-3, 1e-3, 0.5e-3;
  virial *= 960.0;  // the volume
  auto run = [&](bool couple) {
    StressControlSpec spec = free_cell(100.0);
    spec.applied_stress = StressControlSpec::paper_stress(1e-3, 2e-4);
    spec.couple_diagonal = couple;
    StressControlledIntegrator cell(spec, dt);
    Box box(h, Vec3::Zero());
    Particles p = one_sphere(Vec3(1, 2, 3), Vec3::Zero());
    cell.setup(box, p, virial);
    for (int step = 0; step < 50; ++step) {
      cell.first_half(box, p, virial);
      cell.second_half(box, p, virial);
    }
    return std::pair{box, Mat3(cell.cell_velocity())};
  };
  const auto [coupled, l_coupled] = run(true);
  const auto [free, l_free] = run(false);
  EXPECT_EQ(l_coupled(0, 0), l_coupled(1, 1));
  EXPECT_EQ(l_coupled(1, 1), l_coupled(2, 2));
  EXPECT_GT(l_coupled(0, 0), 0.0);  // the mean internal pressure is above p_a: it dilates
  EXPECT_GT(coupled.volume(), 960.0 * 1.0001);
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      EXPECT_NEAR(coupled.h()(a, a) / coupled.h()(b, b), h(a, a) / h(b, b), 1e-13) << a << b;
    }
  }
  // Uncoupled, xx (pushed hardest) grows faster than zz (pulled in: below p_a).
  EXPECT_GT(l_free(0, 0), l_free(1, 1));
  EXPECT_LT(l_free(2, 2), 0.0);
  EXPECT_GT(std::abs(free.h()(0, 0) / free.h()(2, 2) - h(0, 0) / h(2, 2)), 1e-3);
  // The applied shear stress tilts both cells the same way.
  EXPECT_GT(l_coupled(0, 1), 0.0);
  EXPECT_GT(l_free(0, 1), 0.0);
}

TEST(StressControlSpec, ValidationNamesTheField) {
  StressControlSpec good = free_cell(1.0);
  EXPECT_NO_THROW(good.validate(0.02));
  auto expect_field = [](const StressControlSpec& s, const std::string& field) {
    try {
      s.validate(0.02);
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field);
    }
  };
  StressControlSpec s = good;
  s.cell_mass = 0.0;
  expect_field(s, "stress_control.cell_mass");
  s = good;
  s.applied_stress(0, 1) = 1e-4;
  expect_field(s, "stress_control.applied_stress");
  s = good;
  s.shear_drag = -1.0;
  expect_field(s, "stress_control.shear_drag");
  s = good;
  s.volumetric_drag = 200.0;
  expect_field(s, "stress_control.volumetric_drag");
  s = good;
  s.flip_tilt = 0.4;
  expect_field(s, "stress_control.flip_tilt");
  s = good;
  s.flip_tilt = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(s.validate(0.02));
  s = good;
  s.couple_diagonal = true;
  s.applied_stress = StressControlSpec::paper_stress(1e-4, 3e-5);
  EXPECT_NO_THROW(s.validate(0.02));
  s.applied_stress(2, 2) = 2e-4;
  expect_field(s, "stress_control.couple_diagonal");
  EXPECT_THROW(StressControlledIntegrator(good, 0.0), InputError);
  StressControlledIntegrator cell(good, 0.02);
  Mat3 lower = Mat3::Zero();
  lower(1, 0) = 1.0;
  EXPECT_THROW(cell.set_cell_velocity(lower), InputError);
}

// first_half() reuses the kinetic tensor of the last second_half(); one restored from a snapshot
// written under another spec (a checkpoint as a new run's start) must be recomputed.
TEST(StressControlledIntegrator, RestoredKineticTensorFollowsTheNewSpec) {
  const double dt = 0.02;
  const Box box = Box::cube(10.0);
  Particles p = one_sphere(Vec3(1.0, 2.0, 3.0), Vec3(1e-2, -2e-2, 3e-2));
  p.omega[0] = Vec3(0.5, -0.4, 0.3);
  StressControlSpec with_spin = free_cell(1.0);
  with_spin.rotational_kinetic_stress = true;
  StressControlledIntegrator writer(with_spin, dt);
  writer.setup(box, p, Mat3::Zero());

  StressControlSpec without_spin = with_spin;
  without_spin.rotational_kinetic_stress = false;
  StressControlledIntegrator reader(without_spin, dt);
  reader.setup(box, p, Mat3::Zero());
  const Mat3 expected = reader.kinetic_tensor();  // translation only
  reader.restore(writer.snapshot());
  EXPECT_NE(reader.kinetic_tensor(), expected) << "the snapshot carries the spin's part";
  reader.refresh_kinetic_tensor(p);
  EXPECT_EQ(reader.kinetic_tensor(), expected);
  const Mat3 m = p.mass[0] * p.velocity[0] * p.velocity[0].transpose();
  EXPECT_NEAR((expected - m).norm(), 0.0, 1e-18);
}

TEST(StressControlledIntegrator, SimulationRestoreRecomputesTheKineticTensor) {
  Particles p = one_sphere(Vec3(1.0, 2.0, 3.0), Vec3(1e-2, -2e-2, 3e-2));
  p.omega[0] = Vec3(0.5, -0.4, 0.3);
  SimulationSpec spec;
  spec.stress_control = free_cell(1.0);
  spec.stress_control->rotational_kinetic_stress = true;
  Simulation writer(State{Box::cube(10.0), p, 0}, spec);
  writer.run(3);
  spec.stress_control->rotational_kinetic_stress = false;
  Simulation reader(writer.state(), spec);
  reader.restore(writer.internals());
  const Particles& q = reader.state().particles;
  const Mat3 translational = q.mass[0] * q.velocity[0] * q.velocity[0].transpose();
  EXPECT_NEAR((reader.stress_control()->kinetic_tensor() - translational).norm(), 0.0, 1e-18);
}

}  // namespace
}  // namespace flowarrest
