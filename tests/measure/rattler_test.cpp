// Rattler removal on a hand-built cluster in which the removal cascades four levels deep.
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "measure/packing.hpp"

namespace flowarrest {
namespace {

// Only who touches whom matters here; every contact gets the same geometry.
ContactNetwork graph(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
  ContactNetwork n;
  for (const auto& [a, b] : edges) n.add(a, b, Vec3(1, 0, 0), Vec3(1, 0, 0));
  return n;
}

// Particles:
//   0-4   a core in which everyone touches everyone (4 contacts each from the core alone);
//   5-8   a chain c1..c4: c_k touches two core particles and its chain neighbours, so c1..c3
//         have 4 contacts and the end c4 has 3; c1 has a third core contact. Removing c4 drops
//         c3 to 3 contacts, then c2, then c1: four rounds of a level-by-level removal.
//   9     touches nothing;
//   10-11 touch only each other.
// With k = 4 the rattlers are 5-11 and the core keeps its 10 contacts: z' = 2 * 10 / 5 = 4.
std::vector<std::pair<std::uint32_t, std::uint32_t>> cascade_cluster() {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> e;
  for (std::uint32_t a = 0; a < 5; ++a)
    for (std::uint32_t b = a + 1; b < 5; ++b) e.emplace_back(a, b);
  const std::uint32_t chain[4] = {5, 6, 7, 8};
  for (int k = 0; k < 4; ++k) {
    e.emplace_back(chain[k], static_cast<std::uint32_t>(k % 5));
    e.emplace_back(static_cast<std::uint32_t>((k + 1) % 5), chain[k]);  // either order
    if (k + 1 < 4) e.emplace_back(chain[k], chain[k + 1]);
  }
  e.emplace_back(5, 4);  // c1's third core contact
  e.emplace_back(11, 10);
  return e;
}

TEST(Rattlers, RemovalCascades) {
  const ContactNetwork n = graph(cascade_cluster());
  const std::size_t particles = 12;
  // Before removal, c1..c3 have 4 contacts: a single pass would keep them.
  std::vector<int> count(particles, 0);
  for (std::size_t c = 0; c < n.size(); ++c) {
    ++count[n.i[c]];
    ++count[n.j[c]];
  }
  ASSERT_EQ(count[5], 4);
  ASSERT_EQ(count[6], 4);
  ASSERT_EQ(count[7], 4);
  ASSERT_EQ(count[8], 3);

  const std::vector<std::uint8_t> r = rattlers(n, particles, 4);
  const std::vector<std::uint8_t> expected = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(r, expected);

  const Coordination c = coordination(n, particles, 4);
  EXPECT_EQ(c.contacts, n.size());
  EXPECT_EQ(c.contacts, 10u + 4u * 2u + 3u + 1u + 1u);
  EXPECT_DOUBLE_EQ(c.z, 2.0 * 23.0 / 12.0);
  EXPECT_EQ(c.rattlers, 7u);
  EXPECT_DOUBLE_EQ(c.rattler_fraction, 7.0 / 12.0);
  EXPECT_EQ(c.contacts_without_rattlers, 10u);
  EXPECT_DOUBLE_EQ(c.z_without_rattlers, 4.0);
}

TEST(Rattlers, ThresholdIsConfigurable) {
  const ContactNetwork n = graph(cascade_cluster());
  // k = 2: only the isolated sphere and the pair go (each of the pair has one contact).
  const Coordination two = coordination(n, 12, 2);
  EXPECT_EQ(two.rattlers, 3u);
  EXPECT_EQ(two.contacts_without_rattlers, n.size() - 1);
  EXPECT_DOUBLE_EQ(two.z_without_rattlers, 2.0 * (n.size() - 1) / 9.0);
  // k = 5: the core particles have 4 core contacts plus 1-3 chain contacts; once the chain is
  // gone, the whole cluster falls.
  const Coordination five = coordination(n, 12, 5);
  EXPECT_EQ(five.rattlers, 12u);
  EXPECT_EQ(five.contacts_without_rattlers, 0u);
  EXPECT_DOUBLE_EQ(five.z_without_rattlers, 0.0);
  EXPECT_DOUBLE_EQ(five.rattler_fraction, 1.0);
  // k = 1: only the isolated sphere.
  EXPECT_EQ(coordination(n, 12, 1).rattlers, 1u);
}

TEST(Rattlers, OrderOfContactsDoesNotMatter) {
  auto edges = cascade_cluster();
  const std::vector<std::uint8_t> forward = rattlers(graph(edges), 12, 4);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reversed(edges.rbegin(), edges.rend());
  for (auto& [a, b] : reversed) std::swap(a, b);
  EXPECT_EQ(rattlers(graph(reversed), 12, 4), forward);
}

TEST(Rattlers, BadInput) {
  const ContactNetwork n = graph(cascade_cluster());
  EXPECT_THROW(rattlers(n, 12, 0), InputError);
  EXPECT_THROW(rattlers(n, 11, 4), InputError);  // particle 11 is not below 11
  const Coordination empty = coordination(ContactNetwork{}, 0, 4);
  EXPECT_EQ(empty.contacts, 0u);
  EXPECT_DOUBLE_EQ(empty.z, 0.0);
}

}  // namespace
}  // namespace flowarrest
