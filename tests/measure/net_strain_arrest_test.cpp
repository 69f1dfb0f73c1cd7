// The net-strain arrest criterion and the back-dated arrest time on synthetic strain histories
// with known answers (docs/arrest.md), and the run outcome they give.
#include "measure/net_strain_arrest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "core/errors.hpp"
#include "measure/arrest.hpp"
#include "run/run_outcome.hpp"

namespace flowarrest {
namespace {

constexpr double sample_interval = 1.0;  // one time-series row per tau0

// A simple shear whose accumulated strain (the (0,1) entry of int L dt) is s(t); its gamma is
// s / 2 (simple shear at rate g has gamma_dot = g / 2), plus a volumetric strain v(t) on the
// diagonal.
struct History {
  std::vector<double> t;
  std::vector<Mat3> integral;
};

History sample(
    double t_end, const std::function<double(double)>& shear,
    const std::function<double(double)>& volume = [](double) { return 0.0; }) {
  History h;
  for (double t = 0.0; t <= t_end + 1e-9; t += sample_interval) {
    Mat3 m = Mat3::Zero();
    m(0, 1) = shear(t);
    m.diagonal().setConstant(volume(t) / 3.0);
    h.t.push_back(t);
    h.integral.push_back(m);
  }
  return h;
}

NetStrainState feed(const History& h, const NetStrainSpec& spec) {
  NetStrainState state;
  for (std::size_t k = 0; k < h.t.size(); ++k) observe(state, spec, {h.t[k], h.integral[k]});
  return state;
}

// Shear at `rate` until t0, then a plateau with a superposed oscillation of amplitude a, period
// 350 tau0 (the undragged cell's ringing), decaying over `decay` (infinite: steady).
std::function<double(double)> ramp_then_ringing(double rate, double t0, double a, double decay) {
  return [=](double t) {
    if (t < t0) return rate * t;
    const double x = t - t0;
    return rate * t0 + a * std::exp(-x / decay) * std::sin(2.0 * std::numbers::pi * x / 350.0);
  };
}

TEST(NetStrainArrest, RampThenSteadyRingingArrestsOneWindowAfterTheStop) {
  const NetStrainSpec spec;  // window 1000, threshold 1e-8, plateau tolerance 2e-5
  const double t0 = 5000.0;
  const History h = sample(12000.0, ramp_then_ringing(1e-4, t0, 4e-6, INFINITY));
  const NetStrainState s = feed(h, spec);
  ASSERT_TRUE(s.arrested());
  // The first window lying (within the ramp's last 0.2 tau0, whose strain is under the
  // threshold's share) behind the stop: t0 + W, to the sample.
  EXPECT_NEAR(*s.t_arrest, t0 + spec.window, sample_interval);
  ASSERT_TRUE(s.last_window.has_value());
  EXPECT_LT(s.last_window->shear_rate, spec.threshold);
  EXPECT_DOUBLE_EQ(s.last_window->t_end, *s.t_arrest);

  // Back-dated to the stop, not to the detection, through the ringing (amplitude 4e-6, within the
  // tolerance 2e-5).
  std::vector<double> t(h.t.begin(), h.t.begin() + static_cast<std::ptrdiff_t>(*s.t_arrest) + 1);
  std::vector<Mat3> in(h.integral.begin(),
                       h.integral.begin() + static_cast<std::ptrdiff_t>(t.size()));
  const auto t_stop = plateau_start(t, in, spec.plateau_tolerance);
  ASSERT_TRUE(t_stop.has_value());
  EXPECT_NEAR(*t_stop, t0, sample_interval);
}

TEST(NetStrainArrest, RingingThatFoolsTheIntervalCriterionDoesNotFoolTheWindow) {
  // The paper's criterion on the same history: interval means of gamma_dot from the increments.
  // Ringing of amplitude 4e-6 at a period of 350 tau0 has a rate ~ 2 pi a / P / 2 ~ 4e-8 per
  // interval, far above 1e-9, so it never fires; the window does.
  const History h = sample(20000.0, ramp_then_ringing(1e-4, 3000.0, 4e-6, INFINITY));
  ArrestDetector paper(1e-9, 200.0);
  for (std::size_t k = 1; k < h.t.size(); ++k) {
    const Mat3 mean = (h.integral[k] - h.integral[k - 1]) / sample_interval;
    Mat3 sym = 0.5 * (mean + mean.transpose());
    const double gamma = std::sqrt(0.5 * (sym.array() * sym.array()).sum());  // traceless here
    paper.observe({h.t[k - 1], h.t[k], gamma});
  }
  EXPECT_NE(paper.status().outcome, ArrestOutcome::arrested);
  EXPECT_TRUE(feed(h, NetStrainSpec{}).arrested());
}

TEST(NetStrainArrest, DecayingRingingBackDatesToTheStop) {
  const double t0 = 4000.0;
  const History h = sample(15000.0, ramp_then_ringing(2e-5, t0, 3e-5, 800.0));
  const NetStrainSpec spec;
  const NetStrainState s = feed(h, spec);
  ASSERT_TRUE(s.arrested());
  // A window may reach back into the ramp (gamma rate 1e-5) by up to the net strain it allows
  // (threshold * window) / 1e-5 = 1 tau0.
  EXPECT_GE(*s.t_arrest, t0 + spec.window - spec.threshold * spec.window / 1e-5 - sample_interval);
  EXPECT_LE(*s.t_arrest, t0 + spec.window + sample_interval);
  const auto n = static_cast<std::ptrdiff_t>(*s.t_arrest) + 1;
  const std::vector<double> t(h.t.begin(), h.t.begin() + n);
  const std::vector<Mat3> in(h.integral.begin(), h.integral.begin() + n);
  const auto t_stop = plateau_start(t, in, spec.plateau_tolerance);
  ASSERT_TRUE(t_stop.has_value());
  // The ringing starts at 3e-5 (gamma 1.5e-5, within the tolerance 2e-5 of the final strain):
  // the plateau begins where the ramp's strain comes within the tolerance of it, at the stop.
  EXPECT_NEAR(*t_stop, t0, 2.0 * spec.plateau_tolerance / 2e-5 + sample_interval);
  EXPECT_LT(*t_stop, *s.t_arrest - 0.9 * spec.window);
}

TEST(NetStrainArrest, SlowSteadyCreepIsNeverArrestedAndUndecided) {
  // Shear at 4e-8 (gamma_dot 2e-8, twice the threshold) for 3e4 tau0.
  const NetStrainSpec spec;
  const NetStrainState s = feed(sample(30000.0, [](double t) { return 4e-8 * t; }), spec);
  EXPECT_FALSE(s.arrested());
  ASSERT_TRUE(s.last_window.has_value());
  EXPECT_NEAR(s.last_window->shear_rate, 2e-8, 1e-12);

  RunConfig::Arrest a;  // net_strain criterion, flow threshold 1e-6
  const OutcomeVerdict v = classify_run(a, ArrestStatus{}, s);
  EXPECT_EQ(v.outcome, RunOutcome::undecided);
  EXPECT_NE(v.reason.find("flow threshold"), std::string::npos) << v.reason;
}

TEST(NetStrainArrest, SteadyFlowIsFlowing) {
  const NetStrainState s = feed(sample(10000.0, [](double t) { return 2e-4 * t; }), {});
  EXPECT_FALSE(s.arrested());
  const OutcomeVerdict v = classify_run(RunConfig::Arrest{}, ArrestStatus{}, s);
  EXPECT_EQ(v.outcome, RunOutcome::flowing);
  EXPECT_STREQ(to_string(v.outcome), "flowing");
}

TEST(NetStrainArrest, CompactionWithoutShearIsNotArrest) {
  // The gas compacts isotropically (no shear at all) until t = 6000, then stops: the volumetric
  // rate keeps the criterion from firing during the compaction.
  const NetStrainSpec spec;
  const NetStrainState s =
      feed(sample(
               9000.0, [](double) { return 0.0; },
               [](double t) { return -2.0 * (1.0 - std::exp(-std::min(t, 6000.0) / 1500.0)); }),
           spec);
  ASSERT_TRUE(s.arrested());
  EXPECT_GE(*s.t_arrest, 6000.0 + spec.window - sample_interval);
}

TEST(NetStrainArrest, ShorterThanOneWindowIsUndecided) {
  const NetStrainSpec spec;
  const NetStrainState s = feed(sample(0.75 * spec.window, [](double) { return 0.0; }), spec);
  EXPECT_FALSE(s.arrested());
  EXPECT_FALSE(s.last_window.has_value());
  EXPECT_EQ(classify_run(RunConfig::Arrest{}, ArrestStatus{}, s).outcome, RunOutcome::undecided);
}

TEST(NetStrainArrest, TheCriterionChoosesWhichDetectorDecides) {
  const NetStrainState net = feed(sample(6000.0, [](double) { return 0.0; }), {});
  ASSERT_TRUE(net.arrested());
  RunConfig::Arrest paper_criterion;
  paper_criterion.criterion = "gamma_dot";
  ArrestStatus not_yet;  // the paper's detector has not confirmed
  EXPECT_FALSE(arrest_confirmed(paper_criterion, not_yet, net));
  EXPECT_EQ(classify_run(paper_criterion, not_yet, net).outcome, RunOutcome::undecided);
  EXPECT_TRUE(arrest_confirmed(RunConfig::Arrest{}, not_yet, net));
  ArrestStatus confirmed;
  confirmed.outcome = ArrestOutcome::arrested;
  confirmed.t_c = 3000.0;
  EXPECT_TRUE(arrest_confirmed(paper_criterion, confirmed, NetStrainState{}));
  EXPECT_EQ(classify_run(paper_criterion, confirmed, NetStrainState{}).outcome,
            RunOutcome::arrested);
}

TEST(NetStrainArrest, StateCopiedMidwayGoesOnAlike) {
  // A checkpoint holds the state as plain data: a copy taken mid-way and fed the rest gives the
  // same result as the uninterrupted feed.
  const History h = sample(12000.0, ramp_then_ringing(1e-4, 5000.0, 4e-6, INFINITY));
  const NetStrainSpec spec;
  NetStrainState first;
  for (std::size_t k = 0; k < 6500; ++k) observe(first, spec, {h.t[k], h.integral[k]});
  NetStrainState copy = first;
  for (std::size_t k = 6500; k < h.t.size(); ++k) observe(copy, spec, {h.t[k], h.integral[k]});
  const NetStrainState whole = feed(h, spec);
  ASSERT_TRUE(whole.arrested());
  EXPECT_EQ(copy.t_arrest, whole.t_arrest);
  // The window keeps only what it needs: about W / sample_interval samples.
  EXPECT_LE(first.samples.size(), static_cast<std::size_t>(spec.window / sample_interval) + 2);
}

TEST(NetStrainArrest, RejectsBadInput) {
  NetStrainState s;
  observe(s, {}, {1.0, Mat3::Zero()});
  EXPECT_THROW(observe(s, {}, {1.0, Mat3::Zero()}), InputError);
  EXPECT_THROW(validate(NetStrainSpec{0.0, 1e-8, 1e-6}), InputError);
  EXPECT_THROW(validate(NetStrainSpec{2000.0, 1e-6, 1e-8}), InputError);
  EXPECT_THROW(validate(NetStrainSpec{1000.0, 1e-8, 1e-6, 0.0}), InputError);
  EXPECT_THROW(validate(NetStrainSpec{1000.0, 1e-8, 1e-6, INFINITY}), InputError);
  EXPECT_NO_THROW(validate(NetStrainSpec{}));
  EXPECT_FALSE(plateau_start({}, {}, 1e-5).has_value());
  const std::vector<double> t = {0.0, 1.0};
  const std::vector<Mat3> moved = {Mat3::Zero(), Mat3::Identity()};
  EXPECT_DOUBLE_EQ(*plateau_start(t, moved, 1e-5), 1.0);
}

}  // namespace
}  // namespace flowarrest
