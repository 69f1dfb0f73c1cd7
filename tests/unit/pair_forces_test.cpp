// The batched contact-force loop (contact/pair_forces.hpp) against a plain pair-by-pair loop over
// the same list with the same model: forces, torques, springs, virial, energy and contact count,
// over steps in which contacts form and break, with more listed pairs than one batch holds.
#include "contact/pair_forces.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "contact/contact_history.hpp"
#include "contact/hertz_history.hpp"
#include "contact/hooke_history.hpp"
#include "neighbor/neighbor_list.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

// What the batched loop must reproduce: every listed pair in list order, the model called on it
// directly, the spring of a pair that does not touch erased.
template <class Model>
ContactSums reference_forces(const Model& model, const Box& box, Particles& p, const PairList& list,
                             std::vector<Vec3>& xi, bool update, double dt) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  const auto shifts = image_shifts(box);
  ContactSums sums;
  for (std::size_t i = 0; i < list.rows(); ++i) {
    for (std::uint32_t s = list.row_start[i]; s < list.row_start[i + 1]; ++s) {
      const std::uint32_t j = list.partner[s];
      const Vec3 r_ij = p.position[i] - p.position[j] - shifts[list.image[s]];
      if (!spheres_overlap(squared_length(r_ij), p.radius[i], p.radius[j])) {
        xi[s].setZero();
        continue;
      }
      const ContactGeometry g = contact_geometry(p, i, j, r_ij);
      const ContactForce c = model.evaluate(g, xi[s], update, dt);
      p.force[i] += c.force_on_i;
      p.force[j] -= c.force_on_i;
      p.torque[i] += contact_torque(p.radius[i], c.torque_per_radius);
      p.torque[j] += contact_torque(p.radius[j], c.torque_per_radius);
      sums.virial += r_ij * c.force_on_i.transpose();
      sums.elastic_energy += c.elastic_energy;
      ++sums.contacts;
    }
  }
  return sums;
}

// Largest componentwise difference relative to the largest component of b.
double relative_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    d = std::max(d, (a[k] - b[k]).cwiseAbs().maxCoeff());
    scale = std::max(scale, b[k].cwiseAbs().maxCoeff());
  }
  return scale > 0.0 ? d / scale : d;
}

// A random, strongly overlapping packing (phi ~ 0.65) in a tilted cell, moving and spinning.
Particles random_packing(const Box& box, std::size_t n, test::Random& random) {
  Particles p;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 fractional(random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1));
    const std::size_t i = p.add(static_cast<std::int64_t>(k + 1), random.uniform(0.95, 1.05),
                                unit_mass_density, box.cartesian(fractional));
    p.velocity[i] = random.vector(-0.05, 0.05);
    p.omega[i] = random.vector(-0.05, 0.05);
  }
  return p;
}

// The batched loop is a template on the model: it is tested with each (typed tests).
template <class Model>
class PairForcesOfEveryModel : public ::testing::Test {};
class ModelNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return std::is_same_v<T, HookeHistory> ? "HookeHistory" : "HertzHistory";
  }
};
using Models = ::testing::Types<HookeHistory, HertzHistory>;
TYPED_TEST_SUITE(PairForcesOfEveryModel, Models, ModelNames);

TYPED_TEST(PairForcesOfEveryModel, BatchedLoopEqualsPairByPairLoopWhileContactsFormAndBreak) {
  test::Random random(7);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  const std::size_t n = 1300;  // phi ~ 0.66
  Particles batched = random_packing(box, n, random);
  NeighborList neighbors(0.3);
  neighbors.build(box, batched);
  const PairList& list = neighbors.pairs();
  ASSERT_GT(list.pairs(), 4 * detail::ContactBatch::capacity) << "several chunks";

  TypeParam model;
  model.mu_s = 0.3;  // many sliding contacts too
  ContactHistory history;
  history.slots().assign(list.pairs(), Vec3::Zero());
  std::vector<Vec3> reference_springs = history.slots();
  Particles reference = batched;

  const ContactHistory& springs = history;
  std::size_t formed = 0, broken = 0;
  std::vector<std::uint8_t> touched(list.pairs(), 0);
  for (int step = 0; step < 40; ++step) {
    const bool update = step > 0;  // the first evaluation as LAMMPS' setup
    const ContactSums a = compute_pair_forces(model, box, batched, list, history, update, 0.02);
    const ContactSums b =
        reference_forces(model, box, reference, list, reference_springs, update, 0.02);
    ASSERT_EQ(a.contacts, b.contacts) << "step " << step;
    EXPECT_LT(relative_difference(batched.force, reference.force), 1e-12) << "step " << step;
    EXPECT_LT(relative_difference(batched.torque, reference.torque), 1e-12) << "step " << step;
    EXPECT_LT(relative_difference(springs.slots(), reference_springs), 1e-12) << "step " << step;
    EXPECT_LT((a.virial - b.virial).cwiseAbs().maxCoeff(), 1e-12 * b.virial.norm());
    EXPECT_NEAR(a.elastic_energy, b.elastic_energy, 1e-12 * b.elastic_energy);
    for (std::size_t s = 0; s < list.pairs(); ++s) {
      const bool now = !springs.slots()[s].isZero(0.0);
      formed += now && !touched[s];
      broken += !now && touched[s];
      touched[s] = now;
    }
    // Move both copies alike (not by their forces: the test is of the loop, not of dynamics), so
    // that pairs separate and meet again.
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 kick = random.vector(-0.02, 0.02);
      batched.position[i] += kick;
      reference.position[i] += kick;
    }
  }
  EXPECT_GT(formed, 100u);
  EXPECT_GT(broken, 100u) << "contacts must break for the erasure to be tested";
}

// Above PackedSpheres::packed_sums_max_particles the scatter adds into the particles' forces
// instead of packed sums (contact/scatter_results.hpp): the same forces, evaluation after
// evaluation (the second fails if the forces are not cleared in between).
TEST(PairForces, LargeSystemsAddIntoTheParticlesForces) {
  test::Random random(19);
  const std::size_t n = detail::PackedSpheres::packed_sums_max_particles + 5000;
  const double side = std::cbrt(static_cast<double>(n) * 0.5236 / 0.62);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(side, side, side), 0.3 * side, 0.0, 0.0);
  Particles batched = random_packing(box, n, random);
  NeighborList neighbors(0.3);
  neighbors.build(box, batched);
  const PairList& list = neighbors.pairs();
  HookeHistory model;
  ContactHistory history;
  history.slots().assign(list.pairs(), Vec3::Zero());
  std::vector<Vec3> reference_springs = history.slots();
  Particles reference = batched;
  for (int step = 0; step < 2; ++step) {
    const ContactSums a = compute_pair_forces(model, box, batched, list, history, true, 0.02);
    const ContactSums b =
        reference_forces(model, box, reference, list, reference_springs, true, 0.02);
    ASSERT_EQ(a.contacts, b.contacts);
    ASSERT_GT(a.contacts, n);
    EXPECT_LT(relative_difference(batched.force, reference.force), 1e-12) << "step " << step;
    EXPECT_LT(relative_difference(batched.torque, reference.torque), 1e-12) << "step " << step;
    EXPECT_LT(relative_difference(history.slots(), reference_springs), 1e-12) << "step " << step;
  }
}

// With few candidates (a gas) the loop neither packs the spheres nor sums into packed sums: the
// scalar selection and scatter work on the particles' arrays. Its forces, torques, springs and
// sums are those of the packed stages, bit for bit, on one thread and on two.
TEST(PairForces, AGasIsEvaluatedUnpackedWithThePackedStagesNumbers) {
  test::Random random(23);
  const std::size_t n = 12000;
  const double side = std::cbrt(static_cast<double>(n) * 0.5236 / 0.03);  // phi = 0.03
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(side, side, side), 0.2 * side, 0.0, 0.0);
  Particles start = random_packing(box, n, random);
  NeighborList neighbors(1.0, /*candidate_gap=*/0.005);
  neighbors.build(box, start);
  const PairList& list = neighbors.pairs();
  const CandidatePairs& few = neighbors.candidates();
  const CandidatePairs all = all_listed_pairs(box, start, list);
  ASSERT_FALSE(detail::PackedSpheres::worth_packing(few.size(), n)) << few.size() << " candidates";
  ASSERT_TRUE(detail::PackedSpheres::worth_packing(all.size(), n)) << all.size() << " pairs";
  ASSERT_TRUE(force_loop_is_split(list.pairs())) << "two threads need several blocks";
  HookeHistory model;
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    Particles unpacked = start, packed = start;
    ContactHistory unpacked_history, packed_history;
    unpacked_history.slots().assign(list.pairs(), Vec3::Zero());
    packed_history.slots().assign(list.pairs(), Vec3::Zero());
    ThreadedForces threaded(threads);
    for (int step = 0; step < 3; ++step) {
      const ContactSums a = compute_pair_forces(model, box, unpacked, list, few, unpacked_history,
                                                true, 0.02, nullptr, &threaded);
      const ContactSums b =
          compute_pair_forces(model, box, packed, list, all, packed_history, true, 0.02);
      ASSERT_GT(a.contacts, 100u);
      EXPECT_EQ(a.contacts, b.contacts);
      EXPECT_EQ(a.virial, b.virial);
      EXPECT_EQ(a.elastic_energy, b.elastic_energy);
      EXPECT_EQ(unpacked.force, packed.force) << "step " << step;
      EXPECT_EQ(unpacked.torque, packed.torque) << "step " << step;
      EXPECT_EQ(unpacked_history.slots(), packed_history.slots()) << "step " << step;
      for (Particles* p : {&unpacked, &packed}) {
        for (std::size_t i = 0; i < n; ++i) p->position[i] += 0.02 * p->velocity[i];
      }
    }
  }
}

// Testing only the candidates must give the forces of testing every listed pair, bitwise, also
// when touching pairs jump out of the candidates in one step (their springs are then erased by
// ContactHistory::erase_non_candidates, as the force loop would have).
TEST(PairForces, CandidatesGiveTheForcesOfAllListedPairsBitwise) {
  test::Random random(13);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  Particles candidate_copy = random_packing(box, 1300, random);
  const double gap = 0.02;
  NeighborList neighbors(0.3, gap);
  neighbors.build(box, candidate_copy);
  const PairList& list = neighbors.pairs();
  const CandidatePairs all = all_listed_pairs(box, candidate_copy, list);
  HookeHistory model;
  model.mu_s = 0.3;
  ContactHistory candidate_history, all_history;
  candidate_history.slots().assign(list.pairs(), Vec3::Zero());
  all_history.slots().assign(list.pairs(), Vec3::Zero());
  Particles all_copy = candidate_copy;
  const std::vector<Vec3> home = candidate_copy.position;
  const ContactHistory& springs = candidate_history;
  std::size_t choices = 0, jumped_out = 0;
  for (int step = 0; step < 30; ++step) {
    const ContactSums a = compute_pair_forces(
        model, box, candidate_copy, list, neighbors.candidates(), candidate_history, true, 0.02);
    const ContactSums b =
        compute_pair_forces(model, box, all_copy, list, all, all_history, true, 0.02);
    ASSERT_EQ(a.contacts, b.contacts) << "step " << step;
    ASSERT_EQ(candidate_copy.force, all_copy.force) << "step " << step;
    ASSERT_EQ(candidate_copy.torque, all_copy.torque) << "step " << step;
    ASSERT_EQ(springs.slots(), all_history.slots()) << "step " << step;
    ASSERT_EQ(a.virial, b.virial) << "step " << step;
    ASSERT_EQ(a.elastic_energy, b.elastic_energy) << "step " << step;
    // Each sphere jumps to a random point within 0.015 (per coordinate) of its home: up to 2.6
    // gaps per step, so pairs leave the candidates while touching, while the list (skin 0.3)
    // stays valid.
    for (std::size_t i = 0; i < candidate_copy.size(); ++i) {
      candidate_copy.position[i] = home[i] + random.vector(-0.015, 0.015);
      all_copy.position[i] = candidate_copy.position[i];
    }
    ASSERT_FALSE(neighbors.staleness(box, candidate_copy).list);
    if (neighbors.staleness(box, candidate_copy).candidates) {
      const std::size_t before = springs.nonzero();
      neighbors.choose_candidates(box, candidate_copy);
      candidate_history.erase_non_candidates(neighbors.candidates());
      jumped_out += before - springs.nonzero();
      ++choices;
    }
  }
  EXPECT_GT(choices, 10u);
  EXPECT_GT(jumped_out, 20u) << "touching pairs must leave the candidates for the erasure to count";
}

// A force evaluation leaves nothing behind for the next: the vectorised scatter's packed sums are
// cleared as they are taken (PackedSpheres::take_sums()), so two evaluations of one state, with
// another system's in between, give the same forces bit for bit.
TEST(PairForces, AnEvaluationDoesNotDependOnTheOneBefore) {
  test::Random random(17);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  Particles p = random_packing(box, 1300, random);
  Particles other = random_packing(box, 1200, random);
  NeighborList neighbors(0.3), other_neighbors(0.3);
  neighbors.build(box, p);
  other_neighbors.build(box, other);
  HookeHistory model;
  ContactHistory history, other_history;
  history.slots().assign(neighbors.pairs().pairs(), Vec3::Zero());
  other_history.slots().assign(other_neighbors.pairs().pairs(), Vec3::Zero());
  const ContactSums first =
      compute_pair_forces(model, box, p, neighbors.pairs(), history, false, 0.02);
  ASSERT_GT(first.contacts, p.size() / 2);
  const std::vector<Vec3> force = p.force, torque = p.torque;
  compute_pair_forces(model, box, other, other_neighbors.pairs(), other_history, false, 0.02);
  const ContactSums again =
      compute_pair_forces(model, box, p, neighbors.pairs(), history, false, 0.02);
  EXPECT_EQ(force, p.force);
  EXPECT_EQ(torque, p.torque);
  EXPECT_EQ(first.virial, again.virial);
}

#if defined(FLOWARREST_AVX512_LANES) || defined(FLOWARREST_AVX2_LANES)
// A vectorised selection and gather, and scatter if not null, against the scalar stages, lane by
// lane and bit for bit, over chunks of 0 to 40 candidates (every length modulo the vector width:
// the vectorised stages take the last few candidates one at a time) that start anywhere in a
// batch, on a packing whose listed pairs about half touch.
template <class Select, class Gather, class Scatter>
void expect_stages_equal_the_scalar_ones(std::uint64_t seed, Select select, Gather gather,
                                         Scatter scatter) {
  constexpr bool scatters = !std::is_same_v<Scatter, std::nullptr_t>;
  test::Random random(seed);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(9.0, 10.0, 11.0), 3.5, -2.0, 4.0);
  Particles p = random_packing(box, 1300, random);
  NeighborList neighbors(0.3);
  neighbors.build(box, p);
  const CandidatePairs candidates = all_listed_pairs(box, p, neighbors.pairs());
  const auto shifts = image_shifts(box);
  detail::PackedSpheres packed;
  packed.pack(p, shifts);
  std::vector<Vec3> springs(candidates.size());  // in candidate order, as the force loop has them
  for (Vec3& xi : springs) xi = random.vector(-1e-3, 1e-3);

  using Batch = detail::ContactBatch;
  auto scalar = std::make_unique<Batch>(), vectorised = std::make_unique<Batch>();
  std::vector<Vec3> scalar_springs = springs, vectorised_springs = springs;
  Particles scalar_sums = p;  // forces and torques zero, as the packed sums
  ASSERT_TRUE(scalar_sums.force[0].isZero(0.0));
  std::size_t next = 0, chunks = 0, touching = 0;
  while (next < candidates.size()) {
    const auto size = static_cast<std::size_t>(random.integer(0, Batch::capacity - 41));
    const std::size_t end =
        std::min(candidates.size(), next + static_cast<std::size_t>(random.integer(0, 40)));
    scalar->size = vectorised->size = size;
    // The lanes before `size` are what the last chunks left, and the gather below works on them
    // too: the same in both.
    std::copy_n(scalar->i, size, vectorised->i);
    std::copy_n(scalar->j, size, vectorised->j);
    std::copy_n(scalar->spring, size, vectorised->spring);
    detail::select_touching_scalar(p, candidates, shifts, next, end, scalar_springs, *scalar);
    select(p, candidates, shifts, packed, next, end, vectorised_springs, *vectorised);
    ASSERT_EQ(scalar->size, vectorised->size) << "candidates " << next << " to " << end;
    for (std::size_t k = size; k < scalar->size; ++k) {
      for (auto [a, b] : {std::pair{scalar->i, vectorised->i},
                          {scalar->j, vectorised->j},
                          {scalar->spring, vectorised->spring}}) {
        ASSERT_EQ(a[k], b[k]) << "lane " << k;
      }
      for (auto [a, b] : {std::pair{scalar->m_eff, vectorised->m_eff},
                          {scalar->rx, vectorised->rx},
                          {scalar->ry, vectorised->ry},
                          {scalar->rz, vectorised->rz},
                          {scalar->r, vectorised->r},
                          {scalar->nx, vectorised->nx},
                          {scalar->ny, vectorised->ny},
                          {scalar->nz, vectorised->nz}}) {
        ASSERT_EQ(a[k], b[k]) << "lane " << k;
      }
    }
    // The springs of the candidates that do not touch erased, the others as they were.
    for (std::size_t c = next; c < end; ++c) {
      for (int d = 0; d < 3; ++d) {
        ASSERT_EQ(scalar_springs[c][d], vectorised_springs[c][d]) << "candidate " << c;
      }
    }
    detail::gather_inputs_scalar(*scalar, p, scalar_springs, nullptr);
    gather(*vectorised, p, vectorised_springs);
    for (std::size_t k = 0; k < scalar->size; ++k) {
      for (auto [a, b] : {std::pair{scalar->radius_i, vectorised->radius_i},
                          {scalar->radius_j, vectorised->radius_j},
                          {scalar->vx, vectorised->vx},
                          {scalar->vy, vectorised->vy},
                          {scalar->vz, vectorised->vz},
                          {scalar->spin_x, vectorised->spin_x},
                          {scalar->spin_y, vectorised->spin_y},
                          {scalar->spin_z, vectorised->spin_z},
                          {scalar->xix, vectorised->xix},
                          {scalar->xiy, vectorised->xiy},
                          {scalar->xiz, vectorised->xiz}}) {
        ASSERT_EQ(a[k], b[k]) << "lane " << k;
      }
    }
    if constexpr (scatters) {
      // Results for the scatter: random, the same in both.
      for (std::size_t k = 0; k < scalar->size; ++k) {
        for (auto [a, b] : {std::pair{scalar->fx, vectorised->fx},
                            {scalar->fy, vectorised->fy},
                            {scalar->fz, vectorised->fz},
                            {scalar->tx, vectorised->tx},
                            {scalar->ty, vectorised->ty},
                            {scalar->tz, vectorised->tz}}) {
          a[k] = b[k] = random.uniform(-1.0, 1.0);
        }
      }
      detail::scatter_results_scalar(*scalar, scalar_sums, scalar_springs);
      scatter(*vectorised, packed, vectorised_springs);
    }
    touching += scalar->size - size;
    next = end;
    ++chunks;
  }
  EXPECT_EQ(scalar_springs, vectorised_springs) << "the same springs erased and stored";
  if constexpr (scatters) {
    Particles vectorised_sums = p;
    packed.take_sums(vectorised_sums, 0, vectorised_sums.size());
    EXPECT_EQ(scalar_sums.force, vectorised_sums.force);
    EXPECT_EQ(scalar_sums.torque, vectorised_sums.torque);
  }
  EXPECT_GT(touching, candidates.size() / 4);
  EXPECT_LT(touching, 3 * candidates.size() / 4);
  EXPECT_GT(chunks, 300u);
}
#endif

// The AVX-512 selection, gather and scatter (contact/select_touching.hpp,
// contact/gather_inputs.hpp, contact/scatter_results.hpp) against the scalar ones.
TEST(PairForces, VectorisedStagesEqualTheScalarOnesBitwise) {
#ifndef FLOWARREST_AVX512_LANES
  GTEST_SKIP() << "built without AVX-512: the force loop has only its scalar stages";
#else
  expect_stages_equal_the_scalar_ones(
      17, [](auto&&... a) { detail::select_touching_avx512(a...); },
      [](auto&&... a) { detail::gather_inputs_avx512(a...); },
      [](auto&&... a) { detail::scatter_results_avx512(a...); });
#endif
}

// The AVX2 selection and gather (machines with AVX2 and FMA, without AVX-512) against the scalar
// ones (the scatter is scalar there).
TEST(PairForces, Avx2StagesEqualTheScalarOnesBitwise) {
#ifndef FLOWARREST_AVX2_LANES
  GTEST_SKIP() << "built without the AVX2 stages (no AVX2, or AVX-512 preferred)";
#else
  expect_stages_equal_the_scalar_ones(
      23, [](auto&&... a) { detail::select_touching_avx2(a...); },
      [](auto&&... a) { detail::gather_inputs_avx2(a...); }, nullptr);
#endif
}

TEST(PairForces, SpringWrittenFromOutsideIsErasedWhenItsPairIsApart) {
  test::Random random(11);
  const Box box = Box::cube(10.0);
  Particles p = random_packing(box, 900, random);
  NeighborList neighbors(0.3);
  neighbors.build(box, p);
  const PairList& list = neighbors.pairs();
  HookeHistory model;
  ContactHistory history;
  history.slots().assign(list.pairs(), Vec3::Zero());
  compute_pair_forces(model, box, p, list, history, true, 0.02);
  // A spring set by hand (as restore() does) on a pair that is apart at the last evaluation.
  std::size_t apart = list.pairs();
  for (std::size_t s = 0; s < list.pairs() && apart == list.pairs(); ++s) {
    if (history.slots()[s].isZero(0.0)) apart = s;
  }
  ASSERT_LT(apart, list.pairs());
  history.slots()[apart] = Vec3(1e-3, 0.0, 0.0);
  compute_pair_forces(model, box, p, list, history, true, 0.02);
  EXPECT_TRUE(history.slots()[apart].isZero(0.0));
}

TEST(PairForces, AffineFlowEntersTheRelativeVelocityWhenAsked) {
  // The same packing twice: at rest in a cell deforming with gradient L (affine flow given to the
  // loop), and with peculiar velocities v_i = L r_i in a cell at rest: pairs see the same relative
  // velocities in both.
  test::Random random(5);
  const Box box = Box::from_lammps(Vec3::Zero(), Vec3(8.0, 9.0, 8.5), 2.0, 0.0, -1.0);
  Particles at_rest = random_packing(box, 600, random);
  for (std::size_t i = 0; i < at_rest.size(); ++i) at_rest.velocity[i].setZero();
  Mat3 gradient;
  gradient << 1e-3, 4e-3, -2e-3, 0.0, -5e-4, 3e-3, 0.0, 0.0, 2e-4;
  NeighborList neighbors(0.3);
  neighbors.build(box, at_rest);
  const PairList& list = neighbors.pairs();
  HookeHistory model;
  ContactHistory affine, peculiar, none;
  for (ContactHistory* h : {&affine, &peculiar, &none})
    h->slots().assign(list.pairs(), Vec3::Zero());

  Particles streaming = at_rest;
  for (std::size_t i = 0; i < streaming.size(); ++i) {
    streaming.velocity[i] = gradient * streaming.position[i];
  }
  // Pairs across the boundary have r_ij = r_i - r_j - H n, and v_i - v_j misses the L H n there:
  // the springs are compared for the pairs inside the cell.
  Particles plain = at_rest;
  for (int step = 0; step < 3; ++step) {
    compute_pair_forces(model, box, at_rest, list, affine, true, 0.02, &gradient);
    compute_pair_forces(model, box, streaming, list, peculiar, true, 0.02);
    compute_pair_forces(model, box, plain, list, none, true, 0.02);
  }
  std::size_t compared = 0, differing = 0;
  for (std::size_t s = 0; s < list.pairs(); ++s) {
    if (affine.slots()[s].isZero(0.0)) continue;
    if (list.image[s] == self_image_code) {
      EXPECT_LT((affine.slots()[s] - peculiar.slots()[s]).norm(), 1e-12 * affine.slots()[s].norm());
      ++compared;
    }
    differing += (affine.slots()[s] - none.slots()[s]).norm() > 1e-3 * affine.slots()[s].norm();
  }
  EXPECT_GT(compared, 500u);
  EXPECT_GT(differing, compared / 2) << "without the flow, the springs do not see the shear";
}

}  // namespace
}  // namespace flowarrest
