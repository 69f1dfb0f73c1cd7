// Energies of the state, as pure functions of a read-only view.
#pragma once

#include "box/box.hpp"
#include "contact/contact_history.hpp"
#include "neighbor/pair_list.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

double translational_kinetic_energy(const Particles& p);  // sum m v^2 / 2
double rotational_kinetic_energy(const Particles& p);     // sum I omega^2 / 2

// Energy stored in the contact springs: sum over touching pairs of kn delta^2/2 + kt |xi|^2/2.
double elastic_energy(double kn, double kt, const Box& box, const Particles& p,
                      const PairList& list, const ContactHistory& history);

}  // namespace flowarrest
