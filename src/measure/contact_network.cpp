#include "measure/contact_network.hpp"

#include <string>

namespace flowarrest {

void ContactNetwork::clear() {
  i.clear();
  j.clear();
  normal.clear();
  branch.clear();
  normal_force.clear();
  tangential_force.clear();
}

void ContactNetwork::reserve(std::size_t contacts) {
  i.reserve(contacts);
  j.reserve(contacts);
  normal.reserve(contacts);
  branch.reserve(contacts);
  normal_force.reserve(contacts);
  tangential_force.reserve(contacts);
}

ContactNetwork contact_network_from(std::span<const PlainContact> contacts) {
  ContactNetwork out;
  out.reserve(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const PlainContact& c = contacts[k];
    if (!(c.branch.squaredNorm() > 0.0)) {
      throw InputError("contacts[" + std::to_string(k) + "].branch",
                       std::to_string(c.branch.norm()), "a contact needs a nonzero branch vector");
    }
    out.add(c.i, c.j, c.branch, c.force_on_i);
  }
  return out;
}

}  // namespace flowarrest
