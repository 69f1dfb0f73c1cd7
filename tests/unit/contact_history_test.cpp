// Contact histories (tangential springs) survive neighbour-list rebuilds and the reordering of
// the particles, attached to the right pair of ids and with the right orientation.
#include "contact/contact_history.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "run/simulation.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

PairList make_list(const std::vector<std::vector<std::uint32_t>>& rows) {
  PairList list;
  list.row_start.push_back(0);
  for (const auto& partners : rows) {
    for (std::uint32_t j : partners) {
      list.partner.push_back(j);
      list.image.push_back(self_image_code);
    }
    list.row_start.push_back(static_cast<std::uint32_t>(list.partner.size()));
  }
  return list;
}

TEST(ContactHistory, CarryOverFollowsPairsThroughANewListOrder) {
  // Old list over 4 particles: (0,1) a, (0,3) b, (1,2) c, (2,3) zero, (1,3) d.
  const PairList old_list = make_list({{1, 3}, {2, 3}, {3}, {}});
  ContactHistory history;
  const Vec3 a(1, 2, 3), b(-4, 5, 0.5), c(0.25, -0.125, 7), d(9, 9, -9);
  history.slots() = {a, b, c, d, Vec3::Zero()};
  // New list, same indices, other order: (0,3) (0,1) (0,2: new) | (1,3) | (2,3); (1,2) left.
  const PairList new_list = make_list({{3, 1, 2}, {3}, {3}, {}});
  history.carry_over(old_list, new_list);
  ASSERT_EQ(history.slots().size(), new_list.pairs());
  EXPECT_EQ(history.slots()[0], b);
  EXPECT_EQ(history.slots()[1], a);
  EXPECT_EQ(history.slots()[2], Vec3::Zero()) << "a pair new to the list starts at zero";
  EXPECT_EQ(history.slots()[3], d);
  EXPECT_EQ(history.slots()[4], Vec3::Zero());
  EXPECT_EQ(history.nonzero(), 3u);
}

TEST(ContactHistory, CarryOverFollowsReorderedParticlesAndFlipsTheSpring) {
  // Old list over 3 particles: (0,1) a, (0,2) b, (1,2) c. Reordering: old 0 -> 2, 1 -> 0, 2 -> 1.
  const PairList old_list = make_list({{1, 2}, {2}, {}});
  ContactHistory history;
  const Vec3 a(1, 2, 3), b(-4, 5, 0.5), c(0.25, -0.125, 7);
  history.slots() = {a, b, c};
  const std::vector<std::uint32_t> new_index_of_old = {2, 0, 1};
  // In new indices: old (0,1) is (2,0), listed as (0,2) with the spring of 0 relative to 2:
  // -a. Old (0,2) is (2,1): -b at (1,2). Old (1,2) is (0,1): c.
  const PairList new_list = make_list({{2, 1}, {2}, {}});
  history.carry_over(old_list, new_list, new_index_of_old);
  ASSERT_EQ(history.slots().size(), 3u);
  EXPECT_EQ(history.slots()[0], -a);
  EXPECT_EQ(history.slots()[1], c);
  EXPECT_EQ(history.slots()[2], -b);
}

// The springs of the current list by ordered pair of ids, oriented as the spring of the lower id
// relative to the higher one; zero springs (no contact) are left out.
std::map<std::pair<std::int64_t, std::int64_t>, Vec3> springs_by_ids(const Simulation& sim) {
  const PairList& list = sim.neighbors().pairs();
  const auto& xi = sim.history().slots();
  const auto& id = sim.state().particles.id;
  EXPECT_EQ(xi.size(), list.pairs()) << "one slot per listed pair";
  std::map<std::pair<std::int64_t, std::int64_t>, Vec3> springs;
  for (std::size_t i = 0; i < list.rows(); ++i) {
    for (std::uint32_t s = list.row_start[i]; s < list.row_start[i + 1]; ++s) {
      if (xi[s].isZero(0.0)) continue;
      const std::int64_t a = id[i], b = id[list.partner[s]];
      const bool inserted = a < b ? springs.emplace(std::pair{a, b}, xi[s]).second
                                  : springs.emplace(std::pair{b, a}, -xi[s]).second;
      EXPECT_TRUE(inserted) << "pair " << a << "-" << b << " listed twice";
    }
  }
  return springs;
}

// Two rows of touching spheres sliding past each other in opposite directions (a shear flow),
// pressed together, with the lower row straddling the periodic boundary in x. Ids are not the
// storage order.
State sheared_rows() {
  test::Random random(31);
  State state{Box::cube(8.0), Particles{}, 0};
  std::int64_t id = 100;
  for (int row = 0; row < 2; ++row) {
    for (int k = 0; k < 5; ++k) {
      const Vec3 r(std::fmod(6.0 + 0.97 * k + 0.5 * row, 8.0), 4.0 + 0.93 * row,
                   4.0 + random.uniform(-0.1, 0.1));
      const std::size_t i =
          state.particles.add(id, random.uniform(0.95, 1.05), unit_mass_density, r);
      id -= 7;
      state.particles.velocity[i] = Vec3(row == 0 ? 0.3 : -0.3, row == 0 ? 0.03 : -0.03, 0.0);
      state.particles.omega[i] = random.vector(-0.2, 0.2);
    }
  }
  return state;
}

SimulationSpec frictional_spec(double skin, std::uint64_t sort_interval, double mu_s) {
  SimulationSpec spec;
  spec.skin = skin;
  spec.sort_interval = sort_interval;
  spec.contact.mu_s = mu_s;
  return spec;
}

// The same run with a skin so large that the list is built once, and with a skin so small that
// it is rebuilt every few steps (and the particles reordered at most rebuilds): the springs must
// agree at every step. A history dropped, reset or attached to another pair at a rebuild would
// show as a difference.
// The force loop's copy of the candidates' springs (in candidate order) and the slots agree
// whenever the slots are read, and a change of either side is seen by the other.
TEST(ContactHistory, TheCandidatesCopyAndTheSlotsAreTheSameSprings) {
  const PairList list = make_list({{1, 2, 3}, {2}, {3}, {}});  // slots 0..4
  ContactHistory history;
  const Vec3 a(1, 2, 3), b(-4, 5, 0.5), c(0.25, -0.125, 7);
  history.slots() = {a, Vec3::Zero(), b, c, Vec3::Zero()};
  CandidatePairs first;
  first.resize(3);
  first.slot = {0, 2, 3};
  first.generation = 1001;
  std::vector<Vec3>& springs = history.candidate_springs(first);
  ASSERT_EQ(springs, (std::vector<Vec3>{a, b, c}));
  const Vec3 changed(0.5, 0.5, -0.5);
  springs[1] = changed;  // as the force loop advances a spring
  springs[2].setZero();  // and erases one
  const ContactHistory& reader = history;
  EXPECT_EQ(reader.slots(),
            (std::vector<Vec3>{a, Vec3::Zero(), changed, Vec3::Zero(), Vec3::Zero()}));
  EXPECT_EQ(history.nonzero(), 2u);
  EXPECT_EQ(&history.candidate_springs(first), &springs) << "the same choice: the same copy";
  EXPECT_EQ(history.candidate_springs(first)[1], changed);

  // A change through the slots reaches the next copy.
  history.slots()[0] = c;
  EXPECT_EQ(history.candidate_springs(first)[0], c);

  // A new choice: the last one's springs are written back before the new ones are copied out.
  history.candidate_springs(first)[0] = b;
  CandidatePairs second = first;
  second.slot = {0, 1, 2};
  second.generation = 1002;
  EXPECT_EQ(history.candidate_springs(second), (std::vector<Vec3>{b, Vec3::Zero(), changed}));

  // The list's carry-over sees the copy's springs: (0,1) a new pair, (0,2) changed.
  history.candidate_springs(second)[1] = a;
  const PairList same = list;
  history.carry_over(list, same);
  EXPECT_EQ(history.slots(), (std::vector<Vec3>{b, a, changed, Vec3::Zero(), Vec3::Zero()}));
}

CandidatePairs candidates_at(std::vector<std::uint32_t> slots, std::uint64_t generation) {
  CandidatePairs c;
  c.resize(slots.size());
  c.slot = std::move(slots);
  c.generation = generation;
  return c;
}

// A new choice of candidates hands the springs over from the last choice's copy: kept candidates
// keep theirs (also when a reader wrote them back in between), new ones start from their slot's
// spring, and every non-candidate slot is erased.
TEST(ContactHistory, ANewChoiceHandsTheSpringsOverAndErasesTheRest) {
  ContactHistory history;
  const Vec3 a(1, 2, 3), b(-4, 5, 0.5), c(0.25, -0.125, 7), d(9, 9, -9);
  history.slots() = {a, b, Vec3::Zero(), c, Vec3::Zero(), d};
  const CandidatePairs first = candidates_at({0, 1, 3}, 2001);
  history.erase_non_candidates(first);
  EXPECT_EQ(history.candidate_springs(first), (std::vector<Vec3>{a, b, c}));
  const Vec3 changed(0.5, 0.5, -0.5);
  history.candidate_springs(first)[1] = changed;
  const ContactHistory& reader = history;
  EXPECT_EQ(reader.slots(),
            (std::vector<Vec3>{a, changed, Vec3::Zero(), c, Vec3::Zero(), Vec3::Zero()}))
      << "d is not a candidate: erased";

  // Slots 0 and 3 leave the candidates, 2 and 5 join, 1 stays.
  const CandidatePairs second = candidates_at({1, 2, 5}, 2002);
  history.erase_non_candidates(second);
  EXPECT_EQ(history.candidate_springs(second),
            (std::vector<Vec3>{changed, Vec3::Zero(), Vec3::Zero()}));
  EXPECT_EQ(reader.slots(), (std::vector<Vec3>{Vec3::Zero(), changed, Vec3::Zero(), Vec3::Zero(),
                                               Vec3::Zero(), Vec3::Zero()}));
  EXPECT_EQ(history.nonzero(), 1u);

  // A copy made without erasing (a choice the history was not told to erase for) leaves the
  // springs of the earlier candidates in their slots: a candidate of the next choice that was
  // not in that copy takes its slot's spring, not zero.
  history.candidate_springs(second)[1] = b;  // slot 2
  const CandidatePairs third = candidates_at({1, 4}, 2003);
  EXPECT_EQ(history.candidate_springs(third), (std::vector<Vec3>{changed, Vec3::Zero()}));
  const CandidatePairs fourth = candidates_at({1, 2}, 2004);
  history.erase_non_candidates(fourth);
  EXPECT_EQ(history.candidate_springs(fourth), (std::vector<Vec3>{changed, b}));
  EXPECT_EQ(reader.slots(), (std::vector<Vec3>{Vec3::Zero(), changed, b, Vec3::Zero(), Vec3::Zero(),
                                               Vec3::Zero()}));
}

// Random slots of `slots`, in order, each taken with probability `fraction`.
std::vector<std::uint32_t> some_slots(test::Random& random, std::uint32_t slots, double fraction) {
  std::vector<std::uint32_t> chosen;
  for (std::uint32_t s = 0; s < slots; ++s) {
    if (random.uniform(0.0, 1.0) < fraction) chosen.push_back(s);
  }
  return chosen;
}

// Springs handed over on several threads (each merging a run of the new candidates) are those of
// one thread: after every choice, the candidates' springs and all slots, through choices that
// keep most candidates, replace them all, or leave none.
TEST(ContactHistory, SpringsHandedOverOnSeveralThreadsAreThoseOfOne) {
  const std::uint32_t slots = 5000;
  for (const int threads : {2, 3, 7}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    test::Random random(41);
    std::vector<Vec3> start(slots);
    for (Vec3& xi : start) xi = random.vector(-1.0, 1.0);
    ContactHistory one, several;
    one.slots() = start, several.slots() = start;
    std::uint64_t generation = 3000;
    for (const double fraction : {0.5, 0.45, 0.9, 0.0, 0.3, 0.31, 1.0, 0.02}) {
      const CandidatePairs chosen =
          candidates_at(some_slots(random, slots, fraction), ++generation);
      one.erase_non_candidates(chosen, 1);
      several.erase_non_candidates(chosen, threads);
      ASSERT_EQ(several.candidate_springs(chosen), one.candidate_springs(chosen));
      // The force loop changes some springs before the next choice.
      std::vector<Vec3>& a = one.candidate_springs(chosen);
      std::vector<Vec3>& b = several.candidate_springs(chosen);
      for (std::size_t c = 0; c < a.size(); c += 3) a[c] = b[c] = random.vector(-1.0, 1.0);
      const ContactHistory &read_one = one, &read_several = several;
      ASSERT_EQ(read_several.slots(), read_one.slots());
    }
  }
}

TEST(ContactHistory, SpringsSurviveRebuildsAndReorderingDuringARun) {
  Simulation once(sheared_rows(), frictional_spec(2.0, 0, 0.5));
  Simulation often(sheared_rows(), frictional_spec(0.05, 3, 0.5));
  once.setup();
  often.setup();
  std::size_t compared = 0, contacts_seen = 0, reorders = 0;
  std::vector<std::int64_t> last_order = often.state().particles.id;
  for (int step = 0; step < 150; ++step) {
    once.step();
    often.step();
    const auto expected = springs_by_ids(once);
    const auto got = springs_by_ids(often);
    ASSERT_EQ(got.size(), expected.size()) << "step " << step;
    for (const auto& [ids, xi] : expected) {
      const auto found = got.find(ids);
      ASSERT_NE(found, got.end()) << "step " << step << ": spring of " << ids.first << "-"
                                  << ids.second << " lost";
      EXPECT_NEAR((found->second - xi).norm(), 0.0, 1e-12 + 1e-9 * xi.norm())
          << "step " << step << ": pair " << ids.first << "-" << ids.second;
      ++compared;
    }
    contacts_seen += once.contact_sums().contacts;
    reorders += often.state().particles.id != last_order;
    last_order = often.state().particles.id;
  }
  EXPECT_EQ(once.neighbors().builds(), 1u) << "the reference must not rebuild";
  EXPECT_GT(often.neighbors().builds(), 20u);
  EXPECT_GT(reorders, 3u);
  EXPECT_GT(compared, 500u);
  EXPECT_GT(contacts_seen, 500u);
}

// A rebuild forced through the public API (setup() rebuilds the list, reorders the particles
// when due, and evaluates the forces without advancing the springs) leaves every spring as it
// was, keyed to the same pair of ids, even when the pair's image, slot or orientation changes:
// the spheres cross the cell's faces between rebuilds. (The force evaluation can still rescale
// a spring to the Coulomb limit, e.g. where the normal force passes zero as a contact opens; the
// expected spring is the model's result for the state before the rebuild.)
TEST(ContactHistory, ForcedRebuildKeepsEverySpring) {
  Simulation sim(sheared_rows(), frictional_spec(0.3, 1, 0.5));
  sim.setup();
  std::size_t exact = 0, capped = 0, image_changes = 0, slot_changes = 0, flips = 0;
  struct Contact {
    Vec3 xi, separation;
    std::uint8_t image;
    std::uint32_t slot;
    std::int64_t row_id;
    bool capped;
  };
  // Spring, separation, image code, slot and row id of each contact, oriented from the lower id.
  auto contacts = [&sim] {
    std::map<std::pair<std::int64_t, std::int64_t>, Contact> by_ids;
    const PairList& list = sim.neighbors().pairs();
    const Particles& p = sim.state().particles;
    const auto shifts = image_shifts(sim.state().box);
    for (std::uint32_t i = 0; i < list.rows(); ++i) {
      for (std::uint32_t s = list.row_start[i]; s < list.row_start[i + 1]; ++s) {
        Vec3 xi = sim.history().slots()[s];
        if (xi.isZero(0.0)) continue;
        const std::uint32_t j = list.partner[s];
        const Vec3 sep = p.position[i] - p.position[j] - shifts[list.image[s]];
        const ContactGeometry g = contact_geometry(p, i, j, sep);
        const Vec3 before_model = xi;
        HookeHistory{sim.spec().contact}.evaluate(g, xi, /*update_history=*/false, sim.spec().dt);
        const bool cap = xi != before_model;
        if (p.id[i] < p.id[j]) {
          by_ids[{p.id[i], p.id[j]}] = {xi, sep, list.image[s], s, p.id[i], cap};
        } else {
          by_ids[{p.id[j], p.id[i]}] = {-xi, -sep, list.image[s], s, p.id[i], cap};
        }
      }
    }
    return by_ids;
  };
  for (int step = 0; step < 200; ++step) {
    sim.step();
    const auto before = contacts();
    const std::uint64_t builds = sim.neighbors().builds();
    sim.setup();
    ASSERT_EQ(sim.neighbors().builds(), builds + 1);
    const auto after = contacts();
    ASSERT_EQ(after.size(), before.size()) << "step " << step;
    for (const auto& [ids, c] : before) {
      const auto found = after.find(ids);
      ASSERT_NE(found, after.end()) << "step " << step << ": " << ids.first << "-" << ids.second;
      const Contact& now = found->second;
      if (c.capped) {
        EXPECT_NEAR((now.xi - c.xi).norm(), 0.0, 1e-12) << "step " << step;
        ++capped;
      } else {
        EXPECT_TRUE(now.xi == c.xi) << "step " << step << ": " << ids.first << "-" << ids.second
                                    << " " << now.xi.transpose() << " was " << c.xi.transpose();
        ++exact;
      }
      // The pair is listed with the image that gives the same separation.
      EXPECT_NEAR((now.separation - c.separation).norm(), 0.0, 1e-12);
      image_changes += now.image != c.image;
      slot_changes += now.slot != c.slot;
      flips += now.row_id != c.row_id;
    }
  }
  // The rebuilds moved contacts to other images, slots and orientations.
  EXPECT_GT(exact, 500u);
  EXPECT_GT(capped, 0u);
  EXPECT_GT(image_changes, 0u);
  EXPECT_GT(slot_changes, 0u);
  EXPECT_GT(flips, 0u);
}

}  // namespace
}  // namespace flowarrest
