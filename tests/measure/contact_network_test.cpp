// The contact network from a state (read-only, forces as the force loop gives them), lattices of
// touching spheres (R = I/3, a_c = 0, z = 6 and 12), and the stress invariants.
#include "measure/contact_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "contact/hooke_history.hpp"
#include "contact/pair_forces.hpp"
#include "measure/fabric.hpp"
#include "measure/measurements.hpp"
#include "measure/packing.hpp"
#include "measure/stress_invariants.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/initial_state.hpp"

namespace flowarrest {
namespace {

constexpr double pi = 3.14159265358979323846;

struct Lattice {
  Box box;
  Particles particles;
};

// The network of a lattice, through the engine's neighbour list.
ContactNetwork lattice_network(Lattice& lattice) {
  NeighborList list(0.3);
  list.build(lattice.box, lattice.particles);
  ContactHistory history;
  history.slots().assign(list.pairs().pairs(), Vec3::Zero());
  return contact_network(HookeHistory{}, lattice.box, lattice.particles, list.pairs(), history);
}

// Simple cubic, spacing 1, diameter 1 + overlap, in the cell H (columns: lattice vectors that
// are integer vectors, so that the cell holds the lattice), one sphere per integer point of
// [0, m)^3.
Lattice simple_cubic(int m, const Box& box, double overlap) {
  Lattice l{box, {}};
  std::int64_t id = 1;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      for (int c = 0; c < m; ++c)
        l.particles.add(id++, 1.0 + overlap, unit_mass_density, Vec3(a, b, c));
  return l;
}

// Face-centred cubic with nearest-neighbour distance 1: cubic cell sqrt(2), m^3 cells.
Lattice fcc(int m, double overlap) {
  const double a = std::sqrt(2.0);
  Lattice l{Box::cube(m * a), {}};
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  std::int64_t id = 1;
  for (int x = 0; x < m; ++x)
    for (int y = 0; y < m; ++y)
      for (int z = 0; z < m; ++z)
        for (const Vec3& b : basis) {
          l.particles.add(id++, 1.0 + overlap, unit_mass_density, a * (Vec3(x, y, z) + b));
        }
  return l;
}

void expect_isotropic_lattice(Lattice lattice, std::size_t contacts_per_particle) {
  const ContactNetwork network = lattice_network(lattice);
  const std::size_t n = lattice.particles.size();
  const Coordination c = coordination(network, n);
  EXPECT_EQ(c.contacts, contacts_per_particle * n / 2);
  EXPECT_DOUBLE_EQ(c.z, static_cast<double>(contacts_per_particle));
  EXPECT_EQ(c.rattlers, 0u);
  EXPECT_DOUBLE_EQ(c.z_without_rattlers, static_cast<double>(contacts_per_particle));

  const StressInvariants stress = stress_invariants(contact_stress(network, lattice.box));
  const Fabric f = fabric(network, stress);
  EXPECT_LT((f.contact_tensor - Mat3::Identity() / 3.0).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(std::abs(f.contact.magnitude), 1e-14);
  EXPECT_LT(f.contact.tensor.cwiseAbs().maxCoeff(), 1e-14);
  // Equal overlaps, no motion: isotropic normal forces, none tangential, no shear stress.
  EXPECT_LT(f.normal.tensor.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(f.tangential.tensor.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(stress.pressure, 0.0);
  EXPECT_LT(stress.shear, 1e-12 * stress.pressure);
  // Degenerate tensors have no major direction.
  EXPECT_TRUE(std::isnan(f.contact.coaxiality));
  // f0 = kn * overlap for every contact.
  EXPECT_NEAR(f.mean_normal_force, 1e-3, 1e-15);
}

TEST(Lattice, SimpleCubicInCubicCell) {
  expect_isotropic_lattice(simple_cubic(4, Box::cube(4.0), 1e-3), 6);
}

TEST(Lattice, SimpleCubicInTiltedCell) {
  // The same lattice described by a tilted cell: a = (4,0,0), b = (1,4,0), c = (1,-1,4).
  const Box tilted = Box::from_lammps(Vec3::Zero(), Vec3(4, 4, 4), 1.0, 1.0, -1.0);
  expect_isotropic_lattice(simple_cubic(4, tilted, 1e-3), 6);
}

TEST(Lattice, FaceCentredCubic) {
  expect_isotropic_lattice(fcc(3, 1e-3), 12);
}

TEST(Lattice, NoOverlapNoContacts) {
  Lattice l = simple_cubic(4, Box::cube(4.0), -1e-3);
  const ContactNetwork network = lattice_network(l);
  EXPECT_EQ(network.size(), 0u);
  const Fabric f = fabric(network, stress_invariants(contact_stress(network, l.box)));
  EXPECT_EQ(f.contacts, 0u);
  EXPECT_TRUE(std::isnan(f.contact.magnitude));
  EXPECT_TRUE(std::isnan(f.mean_normal_force));
}

// A random overlapping packing with random velocities, angular velocities and springs.
struct DenseState {
  Box box;
  Particles particles;
  NeighborList list{0.3};
  ContactHistory history;
};

DenseState dense_state() {
  GasSpec gas;
  gas.n = 400;
  gas.volume_fraction = 0.3;
  gas.seed = 5;
  InitialState s = random_gas(gas);
  // Shrink everything by 0.8: phi = 0.3 / 0.512 = 0.59, many overlaps.
  DenseState d{Box(0.8 * s.box.h(), 0.8 * s.box.origin()), s.particles, NeighborList(0.3), {}};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < d.particles.size(); ++i) {
    d.particles.position[i] *= 0.8;
    d.particles.velocity[i] = 0.05 * Vec3(u(rng), u(rng), u(rng));
    d.particles.omega[i] = 0.05 * Vec3(u(rng), u(rng), u(rng));
  }
  d.list.build(d.box, d.particles);
  d.history.slots().resize(d.list.pairs().pairs());
  for (Vec3& xi : d.history.slots()) xi = 0.02 * Vec3(u(rng), u(rng), u(rng));
  return d;
}

TEST(ContactNetwork, ForcesAreThoseOfTheForceLoopAndTheStateIsUntouched) {
  const DenseState d = dense_state();
  HookeHistory model;
  model.mu_s = 0.5;  // with springs of 0.02 some contacts slide: the Coulomb branch is exercised
  const std::vector<Vec3> springs_before = d.history.slots();

  const ContactNetwork network =
      contact_network(model, d.box, d.particles, d.list.pairs(), d.history);
  EXPECT_EQ(d.history.slots(), springs_before);  // springs copied, never changed

  // The force loop on copies, without history update (as the network evaluates).
  Particles p = d.particles;
  ContactHistory h = d.history;
  const ContactSums sums = compute_pair_forces(model, d.box, p, d.list.pairs(), h, false, 0.02);
  ASSERT_GT(sums.contacts, 500u);
  EXPECT_EQ(network.size(), sums.contacts);
  EXPECT_NE(h.slots(), springs_before) << "no contact reached the Coulomb limit";

  std::vector<Vec3> force(p.size(), Vec3::Zero());
  double largest = 0.0;
  for (std::size_t c = 0; c < network.size(); ++c) {
    const Vec3 f = network.force(c);
    force[network.i[c]] += f;
    force[network.j[c]] -= f;
    largest = std::max(largest, f.norm());
    // The split: unit normal along r_ij, tangential part normal to it.
    EXPECT_NEAR(network.normal[c].norm(), 1.0, 1e-15);
    EXPECT_LT((network.normal[c] - network.branch[c].normalized()).norm(), 1e-15);
    EXPECT_LT(std::abs(network.tangential_force[c].dot(network.normal[c])),
              1e-15 * f.norm() + 1e-300);
  }
  double diff = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) diff = std::max(diff, (force[i] - p.force[i]).norm());
  EXPECT_LT(diff, 1e-13 * largest);
  const Mat3 stress = contact_stress(network, d.box);
  EXPECT_LT((stress * d.box.volume() - sums.virial).cwiseAbs().maxCoeff(),
            1e-13 * sums.virial.cwiseAbs().maxCoeff());
}

TEST(ContactNetwork, RefusesAHistoryOfTheWrongSize) {
  DenseState d = dense_state();
  d.history.slots().pop_back();
  ContactNetwork network;
  EXPECT_THROW(
      build_contact_network(network, HookeHistory{}, d.box, d.particles, d.list.pairs(), d.history),
      SimulationError);
}

TEST(ContactNetwork, FromPlainContacts) {
  const std::vector<PlainContact> plain = {
      {0, 1, Vec3(0, 0, 2), Vec3(0.5, 0, 3)},  // normal (0,0,1): f^n = 3, f^t = (0.5,0,0)
      {1, 2, Vec3(1, 1, 0), Vec3(1, 1, 0)},    // f^n = sqrt 2, f^t = 0
  };
  const ContactNetwork n = contact_network_from(plain);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n.i[1], 1u);
  EXPECT_EQ(n.j[1], 2u);
  EXPECT_DOUBLE_EQ(n.normal_force[0], 3.0);
  EXPECT_LT((n.tangential_force[0] - Vec3(0.5, 0, 0)).norm(), 1e-16);
  EXPECT_NEAR(n.normal_force[1], std::sqrt(2.0), 1e-15);
  EXPECT_LT(n.tangential_force[1].norm(), 1e-15);
  EXPECT_THROW(contact_network_from(std::vector<PlainContact>{{0, 1, Vec3::Zero(), Vec3::Ones()}}),
               InputError);
}

TEST(StressInvariants, PressureShearRatioAndAntisymmetricPart) {
  // P = p I + tau (e1 e2 + e2 e1) + w (e1 e2 - e2 e1).
  Mat3 s = 2.0 * Mat3::Identity();
  s(0, 1) = 0.5 + 0.1;
  s(1, 0) = 0.5 - 0.1;
  const StressInvariants inv = stress_invariants(s);
  EXPECT_DOUBLE_EQ(inv.pressure, 2.0);
  EXPECT_DOUBLE_EQ(inv.shear, 0.5);
  EXPECT_DOUBLE_EQ(inv.ratio, 0.25);
  EXPECT_NEAR(inv.antisymmetric, 0.1, 1e-16);
  EXPECT_DOUBLE_EQ(inv.deviator(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(inv.deviator(0, 0), 0.0);
  // Uniaxial: P = diag(3, 0, 0): p = 1, s = diag(2, -1, -1), tau = sqrt(3).
  const StressInvariants u = stress_invariants(Vec3(3, 0, 0).asDiagonal());
  EXPECT_DOUBLE_EQ(u.pressure, 1.0);
  EXPECT_NEAR(u.shear, std::sqrt(3.0), 1e-15);
}

TEST(Fabric, InvariantsSignsAndCoaxiality) {
  Mat3 shear = Mat3::Zero();
  shear(0, 1) = shear(1, 0) = 1.0;
  const StressInvariants stress = stress_invariants(Mat3::Identity() + 0.3 * shear);
  // Along s: positive, projection = norm. Against s: negative.
  const Anisotropy along = anisotropy(0.2 * shear, stress);
  EXPECT_NEAR(along.magnitude, 0.2, 1e-15);
  EXPECT_NEAR(along.projection, 0.2, 1e-15);
  EXPECT_NEAR(along.coaxiality, 0.0, 1e-7);
  const Anisotropy against = anisotropy(-0.2 * shear, stress);
  EXPECT_NEAR(against.magnitude, -0.2, 1e-15);
  EXPECT_NEAR(against.projection, -0.2, 1e-15);
  EXPECT_NEAR(against.coaxiality, pi / 2.0, 1e-7);
  // Rotated by 25 degrees about z: principal axes rotate by as much; projection cos(50 deg) a.
  const double angle = 25.0 * pi / 180.0;
  const Mat3 r = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  const Anisotropy tilted = anisotropy(0.2 * r * shear * r.transpose(), stress);
  EXPECT_NEAR(tilted.magnitude, 0.2, 1e-15);
  EXPECT_NEAR(tilted.projection, 0.2 * std::cos(2.0 * angle), 1e-15);
  EXPECT_NEAR(tilted.coaxiality, angle, 1e-7);
  // No shear stress: no projection.
  EXPECT_TRUE(std::isnan(anisotropy(0.2 * shear, stress_invariants(Mat3::Identity())).projection));
}

TEST(Fabric, ScaledAnisotropies) {
  Fabric f;
  f.contact.magnitude = 0.2;
  f.normal.magnitude = 0.15;
  f.tangential.magnitude = 0.05;
  f.contact.projection = 0.1;
  f.normal.projection = 0.1;
  f.tangential.projection = 0.1;
  StressInvariants s;
  s.ratio = 0.17;
  const StressForceFabric r = stress_force_fabric(f, s);
  EXPECT_DOUBLE_EQ(r.ratio, 0.17);
  EXPECT_NEAR(r.magnitude.predicted_ratio, 0.4 * (0.2 + 0.15 + 0.075), 1e-16);
  EXPECT_NEAR(r.magnitude.contact, 0.4 * 0.2 / 0.17, 1e-15);
  EXPECT_NEAR(r.magnitude.normal, 0.4 * 0.15 / 0.17, 1e-15);
  EXPECT_NEAR(r.magnitude.tangential, 0.6 * 0.05 / 0.17, 1e-15);
  EXPECT_NEAR(r.magnitude.sum, (0.4 * 0.35 + 0.6 * 0.05) / 0.17, 1e-15);
  EXPECT_NEAR(r.projection.sum, (0.4 * 0.2 + 0.6 * 0.1) / 0.17, 1e-15);
}

TEST(Fabric, LammpsTangentialOption) {
  // Two contacts, normals x and y, equal normal forces; tangential force magnitude 2 on the x
  // contact, 0 on the y contact. A^c = (15/2) dev(diag(1/2, 1/2, 0)).
  const std::vector<PlainContact> plain = {{0, 1, Vec3(1, 0, 0), Vec3(1, 2, 0)},
                                           {1, 2, Vec3(0, 1, 0), Vec3(0, 1, 0)}};
  const ContactNetwork net = contact_network_from(plain);
  const StressInvariants s = stress_invariants(contact_stress(net, Box::cube(10)));
  const Fabric without = fabric(net, s);
  EXPECT_FALSE(without.has_lammps_tangential);
  FabricOptions options;
  options.lammps_tangential = true;
  const Fabric f = fabric(net, s, options);
  ASSERT_TRUE(f.has_lammps_tangential);
  const Mat3 ac = 7.5 * deviatoric_part(Vec3(0.5, 0.5, 0).asDiagonal());
  const double w = 1.0 / (1.0 + ac(0, 0));  // same weight for both contacts
  EXPECT_NEAR(f.lammps_tangential_force_tensor(0, 0), 0.5 * w * 2.0, 1e-15);
  EXPECT_NEAR(f.lammps_tangential_force_tensor(1, 1), 0.0, 1e-15);
  const double f0 = w;  // (1/2)(w + w)
  EXPECT_NEAR(f.mean_normal_force, f0, 1e-15);
  EXPECT_LT(
      (f.lammps_tangential.tensor - 5.0 * deviatoric_part(f.lammps_tangential_force_tensor) / f0)
          .cwiseAbs()
          .maxCoeff(),
      1e-15);
  // The vector form: H^t = (1/2) w (0,2,0) (x) (1,0,0), A^t = 5 sym(H^t) / f0.
  EXPECT_NEAR(f.tangential_force_tensor(1, 0), w, 1e-15);
  EXPECT_NEAR(f.tangential.tensor(0, 1), 2.5, 1e-14);
}

TEST(Measurements, CombinesTheParts) {
  const DenseState d = dense_state();
  const ContactNetwork network =
      contact_network(HookeHistory{}, d.box, d.particles, d.list.pairs(), d.history);
  const Measurements m = measure(network, d.box, d.particles);
  double solid = 0.0;
  for (double dia : d.particles.diameter) solid += pi / 6.0 * dia * dia * dia;
  EXPECT_NEAR(m.volume_fraction, solid / d.box.volume(), 1e-15);
  EXPECT_NEAR(m.volume_fraction, 0.3 / 0.512, 1e-3);
  EXPECT_EQ(m.coordination.contacts, network.size());
  EXPECT_EQ(m.coordination.min_contacts, 4);
  EXPECT_GT(m.kinetic_pressure, 0.0);
  EXPECT_NEAR(m.total_stress.pressure, m.stress.pressure + m.kinetic_pressure,
              1e-15 * m.stress.pressure);
  EXPECT_NEAR(m.stress.ratio, m.stress_force_fabric.ratio, 0.0);
  EXPECT_EQ(m.fabric.contacts, network.size());
  EXPECT_GT(m.fabric.min_weight_denominator, 0.0);
}

}  // namespace
}  // namespace flowarrest
