// The engine's contact models by name (config key contact.model), and the one place where a
// model's name becomes its type: with_contact_model() calls a generic function (the force loop,
// the contact network) with the model, so that the hot loops are compiled once per model and
// call no virtual function per pair.
#pragma once

#include <string>

#include "contact/hertz_history.hpp"
#include "contact/hooke_history.hpp"
#include "contact/spring_dashpot.hpp"
#include "core/errors.hpp"

namespace flowarrest {

enum class ContactLaw { hooke_history, hertz_history };

// The law of a config's contact.model; throws InputError naming the key for another name.
inline ContactLaw contact_law_named(const std::string& name) {
  if (name == "hooke_history") return ContactLaw::hooke_history;
  if (name == "hertz_history") return ContactLaw::hertz_history;
  throw InputError("contact.model", name, "must be hooke_history or hertz_history");
}

// Calls f(model) with the model of `law` and the parameters p; returns what f returns.
template <class F>
decltype(auto) with_contact_model(ContactLaw law, const SpringDashpotParameters& p, F&& f) {
  if (law == ContactLaw::hertz_history) return f(HertzHistory{p});
  return f(HookeHistory{p});
}

}  // namespace flowarrest
