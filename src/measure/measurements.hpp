// Everything the time series records about the state at one output, from one contact network
// (physics.md "Measurements"): phi, Nc, z and rattlers, the contact stress and its invariants,
// the kinetic stress apart, the fabric and the stress-force-fabric relation.
//
// Typical use at an output interval (one network object reused, so that nothing is allocated
// once the contact count has reached its largest value):
//   build_contact_network(network, sim.spec().contact, sim.state().box, sim.state().particles,
//                         sim.neighbors().pairs(), sim.history());
//   const Measurements m = measure(network, sim.state().box, sim.state().particles);
#pragma once

#include "box/box.hpp"
#include "measure/contact_network.hpp"
#include "measure/fabric.hpp"
#include "measure/packing.hpp"
#include "measure/stress_invariants.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct MeasureOptions {
  int rattler_min_contacts = 4;  // k of the iterative rattler removal
  FabricOptions fabric;
};

struct Measurements {
  double volume_fraction = 0.0;
  Coordination coordination;
  Mat3 contact_stress = Mat3::Zero();  // (1/V) sum r (x) F, compressive positive
  StressInvariants stress;             // p, tau, mu of the contact stress (as the paper)
  Mat3 kinetic_stress = Mat3::Zero();  // (1/V) sum m v (x) v of the peculiar velocities
  double kinetic_pressure = 0.0;       // tr / 3; the paper leaves it out of p, tau and mu
  StressInvariants total_stress;       // of contact + kinetic (what the barostat controls)
  Fabric fabric;
  StressForceFabric stress_force_fabric;
};

Measurements measure(const ContactNetwork& network, const Box& box, const Particles& particles,
                     const MeasureOptions& options = {});

}  // namespace flowarrest
