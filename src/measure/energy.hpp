// Energies of the state, as pure functions of a read-only view.
#pragma once

#include "particles/particles.hpp"

namespace flowarrest {

double translational_kinetic_energy(const Particles& p);  // sum m v^2 / 2
double rotational_kinetic_energy(const Particles& p);     // sum I omega^2 / 2

// The contacts' elastic energy is the contact model's (ContactForce::elastic_energy, summed by
// the force loop into ContactSums): the model that makes the force knows its energy.

}  // namespace flowarrest
