// The health check on hand-made states: each kind of numerical failure is named, a healthy
// state passes.
#include "run/health_check.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "particles/initial_state.hpp"

namespace flowarrest {
namespace {

State gas() {
  GasSpec spec;
  spec.n = 50;
  spec.volume_fraction = 0.05;
  spec.seed = 3;
  InitialState s = random_gas(spec);
  return State{s.box, std::move(s.particles), 0};
}

TEST(HealthCheck, NamesEachProblem) {
  const SimulationSpec spec;
  const ContactNetwork none;
  State s = gas();
  const double v0 = s.box.volume();
  EXPECT_FALSE(health_problem(s, spec, none, v0).has_value());

  State nan = s;
  nan.particles.velocity[7].x() = std::numeric_limits<double>::quiet_NaN();
  const auto a = health_problem(nan, spec, none, v0);
  ASSERT_TRUE(a.has_value());
  EXPECT_NE(a->find("sphere " + std::to_string(nan.particles.id[7])), std::string::npos) << *a;
  EXPECT_NE(a->find("non-finite"), std::string::npos) << *a;

  State fast = s;
  fast.particles.velocity[3] = Vec3(0.5 * spec.skin / spec.dt * 1.01, 0, 0);
  const auto b = health_problem(fast, spec, none, v0);
  ASSERT_TRUE(b.has_value());
  EXPECT_NE(b->find("per step"), std::string::npos) << *b;

  EXPECT_TRUE(health_problem(s, spec, none, 1001.0 * v0).has_value());  // collapsed 1000-fold
  EXPECT_TRUE(health_problem(s, spec, none, v0 / 1001.0).has_value());  // exploded

  ContactNetwork deep;
  const double r = s.particles.radius[0] + s.particles.radius[1];
  deep.add(0, 1, Vec3(0.7 * r, 0, 0), Vec3(1, 0, 0));  // overlap 0.3 (R_i + R_j) ~ 0.3 d
  const auto c = health_problem(s, spec, deep, v0);
  ASSERT_TRUE(c.has_value());
  EXPECT_NE(c->find("overlap"), std::string::npos) << *c;
  ContactNetwork shallow;
  shallow.add(0, 1, Vec3(0.99 * r, 0, 0), Vec3(1, 0, 0));
  EXPECT_FALSE(health_problem(s, spec, shallow, v0).has_value());
}

}  // namespace
}  // namespace flowarrest
