// Hookean spring-dashpot contact with Coulomb friction and a tangential spring (Silbert et al.
// 2001), with the semantics of LAMMPS pair gran/hooke/history: the law of
// contact/spring_dashpot.hpp with s = 1. The paper's model and the engine's default
// (contact.model = "hooke_history"); contact/contact_model.hpp has the contract it keeps.
#pragma once

#include "contact/contact_model.hpp"
#include "contact/spring_dashpot.hpp"

namespace flowarrest {

struct HookeHistory : SpringDashpotParameters {
  using History = TangentialSpring;
  // With update_history false the spring xi is read but not advanced (LAMMPS' setup force
  // evaluation at step 0 works so).
  [[gnu::always_inline]] ContactForce evaluate(const ContactGeometry& g, Vec3& xi,
                                               bool update_history, double dt) const {
    return detail::spring_dashpot(*this, g, xi, update_history, dt, [](double, double, double) {
      return detail::LawScale{1.0, 1.0};
    });
  }
};

static_assert(ContactModel<HookeHistory>);

}  // namespace flowarrest
