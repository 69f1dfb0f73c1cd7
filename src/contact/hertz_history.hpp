// Hertz-Mindlin contact with tangential history, with the semantics of LAMMPS pair
// gran/hertz/history: the law of contact/spring_dashpot.hpp with every stiffness and damping
// multiplied by s = sqrt(delta R_i R_j / (R_i + R_j)), so that the normal spring force grows as
// delta^(3/2) (kn is then a modulus, force per area, as in LAMMPS). contact.model =
// "hertz_history".
//
// Elastic energy: the normal spring's kn sqrt(R_eff) (2/5) delta^(5/2) = (4 s / 5) kn delta^2 / 2,
// exact; the tangential s kt |xi|^2 / 2 at the present overlap (the tangential stiffness changes
// with the overlap, so this is the energy the spring would return at fixed overlap).
#pragma once

#include <cmath>

#include "contact/contact_model.hpp"
#include "contact/spring_dashpot.hpp"

namespace flowarrest {

struct HertzHistory : SpringDashpotParameters {
  using History = TangentialSpring;
  [[gnu::always_inline]] ContactForce evaluate(const ContactGeometry& g, Vec3& xi,
                                               bool update_history, double dt) const {
    return detail::spring_dashpot(
        *this, g, xi, update_history, dt, [](double overlap, double radius_i, double radius_j) {
          const double s = std::sqrt(overlap * radius_i * radius_j / (radius_i + radius_j));
          return detail::LawScale{s, 0.8 * s};
        });
  }
};

static_assert(ContactModel<HertzHistory>);

}  // namespace flowarrest
