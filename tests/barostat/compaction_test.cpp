// The paper's protocol from the dilute gas: N = 1000 frictional spheres (mu_s = 1) at rest at
// phi = 0.05 under p_a = 1e-4 and tau_a / p_a = 0.3, with the cell of physics.md in LAMMPS' form
// (Pdamp 10, ptemp 1, drag 0.01, i.e. gamma_box = 2e-3). The gas compacts to phi > 0.55, and the
// packing's contact pressure, averaged over the last 2000 time units of a 4000-unit run, is within
// 5% of p_a. The drag's and the kinetic shares of the stress are reported.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "barostat_helpers.hpp"
#include "measure/strain_rate.hpp"
#include "particles/initial_state.hpp"

namespace flowarrest {
namespace {

void report(const std::string& line) {
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

TEST(Compaction, ReachesDensePackingAtAppliedPressure) {
  const double p_a = 1e-4, tau_a = 0.3 * p_a;
  GasSpec gas;
  gas.n = 1000;
  gas.volume_fraction = 0.05;
  gas.seed = 7;
  const InitialState initial = random_gas(gas);
  SimulationSpec spec = test::paper_contacts(1.0);
  spec.stress_control = StressControlSpec::lammps_nph_sphere(
      StressControlSpec::paper_stress(p_a, tau_a), gas.n, 10.0, 1.0, 0.01);
  Simulation sim(State{initial.box, initial.particles, 0}, spec);
  sim.setup();
  const std::uint64_t steps = 200000, window = 100000, every = 10000;  // t = 4000, last 2000
  Mat3 contact_sum = Mat3::Zero(), drag_sum = Mat3::Zero(), kinetic_sum = Mat3::Zero();
  Mat3 integral_at = Mat3::Zero();
  double phi_max = 0.0, phi_at_max_pressure = 0.0, p_max = 0.0;
  Mat3 window_start_integral = Mat3::Zero();
  for (std::uint64_t s = 1; s <= steps; ++s) {
    sim.step();
    const Box& box = sim.state().box;
    const Mat3 contact = test::contact_pressure(sim);
    const double phi = volume_fraction(box, sim.state().particles);
    phi_max = std::max(phi_max, phi);
    if (contact.trace() / 3 > p_max) {
      p_max = contact.trace() / 3;
      phi_at_max_pressure = phi;
    }
    if (s == steps - window)
      window_start_integral = sim.stress_control()->velocity_gradient_integral();
    if (s > steps - window) {
      contact_sum += contact;
      drag_sum += sim.stress_control()->drag_stress(box);
      kinetic_sum += test::full_pressure(sim) - contact;
    }
    if (s % every == 0) {
      const auto rate = mean_strain_rate(
          integral_at, sim.stress_control()->velocity_gradient_integral(), every * spec.dt);
      integral_at = sim.stress_control()->velocity_gradient_integral();
      std::cout << fmt::format(
          "t {:6.0f} phi {:.4f} p_contact {:.3e} gamma_dot {:.2e} tr(D) {:.2e} "
          "xy/lx {:.3f} flips {} contacts {}\n",
          s * spec.dt, phi, contact.trace() / 3, rate.shear_rate, rate.volumetric_rate,
          box.xy() / box.lx(), sim.flips(), sim.contact_sums().contacts);
    }
  }
  const Mat3 contact = contact_sum / window, drag = drag_sum / window,
             kinetic = kinetic_sum / window;
  const double p = contact.trace() / 3.0;
  const double phi = volume_fraction(sim.state().box, sim.state().particles);
  const auto rate = mean_strain_rate(
      window_start_integral, sim.stress_control()->velocity_gradient_integral(), window * spec.dt);
  report(fmt::format(
      "compaction to t = 4000: phi {:.4f} (max {:.4f}); mean over the last 2000: contact pressure "
      "{:.4e} ({:+.2f}% of p_a), kinetic pressure {:.2e}, drag pressure {:.2e}, contact mu {:.3f}, "
      "contact P_xy {:.3e}, drag P_xy {:.3e}, gamma_dot {:.2e}; peak contact pressure {:.2e} at "
      "phi {:.3f}",
      phi, phi_max, p, 100.0 * (p - p_a) / p_a, kinetic.trace() / 3, drag.trace() / 3,
      test::deviatoric_norm(contact) / p, contact(0, 1), drag(0, 1), rate.shear_rate, p_max,
      phi_at_max_pressure));
  EXPECT_GT(phi, 0.55);
  EXPECT_LT(std::abs(p - p_a), 0.05 * p_a);
}

}  // namespace
}  // namespace flowarrest
