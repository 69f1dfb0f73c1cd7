// Interval averaging of the shear rate and the arrest detector.
#include "measure/arrest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

constexpr double threshold = 1e-9;
constexpr double dt = 0.02;  // one sample per step, times as a run accumulates them (k * dt)

struct Series {
  std::vector<double> t;
  std::vector<double> rate;
};

// A decaying, noisy shear rate that hovers around the threshold before it arrests, as with
// mu_s = 1 (physics.md: 1-4e-9 around the first crossing): gamma_dot = g(t) * (1 + noise) with
// log-uniform noise of a factor up to 3 either way.
Series noisy_decay(std::size_t samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Series s;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * dt;
    const double trend = 1e-6 * std::exp(-t / 20.0) + 2e-9 * std::exp(-t / 400.0);
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    s.t.push_back(t);
    s.rate.push_back(trend * std::exp((2.0 * u - 1.0) * std::log(3.0)));
  }
  return s;
}

// The reference: index of the first sample (k >= 1) below the threshold.
std::optional<std::size_t> first_below(const Series& s, std::size_t from = 1) {
  for (std::size_t k = std::max<std::size_t>(from, 1); k < s.t.size(); ++k) {
    if (s.rate[k] < threshold) return k;
  }
  return std::nullopt;
}

TEST(ArrestDetector, FirstCrossingOfANoisySeries) {
  const Series s = noisy_decay(200000, 3);
  const auto k = first_below(s);
  ASSERT_TRUE(k.has_value());
  // The series crosses back above the threshold afterwards (it hovers), so a detector that
  // waited for the last crossing, or for a smoothed value, would give another time.
  ASSERT_TRUE(std::any_of(s.rate.begin() + static_cast<std::ptrdiff_t>(*k), s.rate.end(),
                          [](double g) { return g >= threshold; }));
  ArrestSpec spec;
  spec.threshold = threshold;
  spec.interval = dt;  // one sample per interval
  const ArrestStatus status = detect_arrest(s.t, s.rate, spec);
  ASSERT_EQ(status.outcome, ArrestOutcome::arrested);
  ASSERT_TRUE(status.t_c.has_value());
  EXPECT_EQ(*status.t_c, s.t[*k]);
  ASSERT_TRUE(status.crossing.has_value());
  EXPECT_EQ(status.crossing->t_end, s.t[*k]);
  EXPECT_EQ(status.crossing->t_start, s.t[*k - 1]);
  EXPECT_DOUBLE_EQ(status.crossing->shear_rate, s.rate[*k]);
  EXPECT_EQ(status.intervals, *k);
  EXPECT_FALSE(status.censored());
}

TEST(ArrestDetector, LongerIntervalGivesFirstIntervalWhoseMeanIsBelow) {
  const Series s = noisy_decay(200000, 5);
  constexpr std::size_t per_interval = 50;  // interval 1.0 = 50 samples
  // Reference by hand: means over samples (m*50, (m+1)*50].
  std::optional<std::size_t> end;
  for (std::size_t m = 0; (m + 1) * per_interval < s.t.size(); ++m) {
    double sum = 0.0;
    for (std::size_t k = m * per_interval + 1; k <= (m + 1) * per_interval; ++k) sum += s.rate[k];
    if (sum / per_interval < threshold) {
      end = (m + 1) * per_interval;
      break;
    }
  }
  ASSERT_TRUE(end.has_value());
  ArrestSpec spec;
  spec.interval = per_interval * dt;
  const ArrestStatus status = detect_arrest(s.t, s.rate, spec);
  ASSERT_EQ(status.outcome, ArrestOutcome::arrested);
  EXPECT_EQ(*status.t_c, s.t[*end]);
  EXPECT_EQ(status.crossing->t_start, s.t[*end - per_interval]);
  // Averaging delays t_c against the first single-sample crossing.
  EXPECT_GT(*status.t_c, s.t[*first_below(s)]);
}

// Hand-made series (interval = one sample): above, a dip of 3 samples, above, then below.
Series dip_then_arrest() {
  Series s;
  const std::vector<double> rates = {1e-6,   5e-9,   2e-9,   0.5e-9, 0.8e-9, 0.9e-9,
                                     3e-9,   2e-9,   0.9e-9, 0.5e-9, 0.2e-9, 0.1e-9,
                                     0.1e-9, 0.1e-9, 0.1e-9, 0.1e-9, 0.1e-9, 0.1e-9};
  for (std::size_t k = 0; k < rates.size(); ++k) {
    s.t.push_back(static_cast<double>(k) * dt);
    s.rate.push_back(rates[k]);
  }
  return s;
}

TEST(ArrestDetector, HoldTimeRejectsADip) {
  const Series s = dip_then_arrest();
  ArrestSpec spec;
  spec.interval = dt;
  // No hold: the dip at sample 3 is the arrest.
  const ArrestStatus at_once = detect_arrest(s.t, s.rate, spec);
  EXPECT_EQ(at_once.outcome, ArrestOutcome::arrested);
  EXPECT_EQ(*at_once.t_c, s.t[3]);
  EXPECT_EQ(at_once.rejected_crossings, 0u);
  // A hold of 5 samples: the dip (3 samples below) is rejected, the crossing at sample 8 holds
  // through sample 13.
  spec.hold_time = 5 * dt;
  const ArrestStatus held = detect_arrest(s.t, s.rate, spec);
  EXPECT_EQ(held.outcome, ArrestOutcome::arrested);
  EXPECT_EQ(*held.t_c, s.t[8]);
  EXPECT_EQ(held.rejected_crossings, 1u);
  EXPECT_EQ(held.observed_until, s.t[13]);
  // A hold of 2 samples: the dip at 3 already holds (samples 4 and 5 are below).
  spec.hold_time = 2 * dt;
  const ArrestStatus short_hold = detect_arrest(s.t, s.rate, spec);
  EXPECT_EQ(*short_hold.t_c, s.t[3]);
  EXPECT_EQ(short_hold.observed_until, s.t[5]);
}

TEST(ArrestDetector, CensoredRuns) {
  const Series s = dip_then_arrest();
  ArrestSpec spec;
  spec.interval = dt;
  // The hold outlasts the series: a candidate crossing, undetermined (censored).
  spec.hold_time = 100 * dt;
  const ArrestStatus open = detect_arrest(s.t, s.rate, spec);
  EXPECT_EQ(open.outcome, ArrestOutcome::undetermined);
  EXPECT_TRUE(open.censored());
  EXPECT_EQ(*open.t_c, s.t[8]);
  EXPECT_EQ(open.observed_until, s.t.back());
  // Never below: flowing, censored at the end, no t_c.
  Series flowing = s;
  for (double& g : flowing.rate) g = 2e-9;
  spec.hold_time = 0.0;
  const ArrestStatus f = detect_arrest(flowing.t, flowing.rate, spec);
  EXPECT_EQ(f.outcome, ArrestOutcome::flowing);
  EXPECT_TRUE(f.censored());
  EXPECT_FALSE(f.t_c.has_value());
  EXPECT_FALSE(f.crossing.has_value());
  EXPECT_EQ(f.intervals, s.t.size() - 1);
  EXPECT_STREQ(to_string(f.outcome), "flowing");
  // Exactly at the threshold is not below it; NaN never is.
  for (double& g : flowing.rate) g = threshold;
  flowing.rate[4] = std::nan("");
  EXPECT_EQ(detect_arrest(flowing.t, flowing.rate, spec).outcome, ArrestOutcome::flowing);
}

TEST(ArrestDetector, StatusIsFinalOnceArrested) {
  ArrestDetector d(threshold, 0.0);
  d.observe({0.0, 1.0, 1e-6});
  d.observe({1.0, 2.0, 1e-10});
  ASSERT_TRUE(d.arrested());
  d.observe({2.0, 3.0, 1e-6});
  EXPECT_TRUE(d.arrested());
  EXPECT_EQ(*d.status().t_c, 2.0);
  EXPECT_EQ(d.status().intervals, 2u);
}

TEST(ShearRateAverager, TimeWeightedMeansOnTheGrid) {
  ShearRateAverager a(1.0, 10.0);
  EXPECT_FALSE(a.add(10.25, 4.0));
  EXPECT_FALSE(a.add(10.5, 0.0));
  const auto first = a.add(11.0, 2.0);  // (0.25*4 + 0 + 0.5*2) / 1 = 2
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ(first->t_start, 10.0);
  EXPECT_DOUBLE_EQ(first->t_end, 11.0);
  EXPECT_DOUBLE_EQ(first->shear_rate, 2.0);
  // A sample past the end closes the interval at the sample (actual bounds reported) and the
  // next interval still ends on the grid, at 13.
  const auto second = a.add(12.2, 1.0);
  ASSERT_TRUE(second);
  EXPECT_DOUBLE_EQ(second->t_end, 12.2);
  EXPECT_FALSE(a.add(12.9, 3.0));
  const auto third = a.add(13.0, 3.0);
  ASSERT_TRUE(third);
  EXPECT_DOUBLE_EQ(third->t_start, 12.2);
  EXPECT_DOUBLE_EQ(third->shear_rate, 3.0);
  // Accumulated round-off in the times (k * 0.1 is not exact) does not shift the grid.
  ShearRateAverager b(0.5, 0.0);
  int closed = 0;
  double t = 0.0;
  for (int k = 1; k <= 100; ++k) {
    t += 0.1;
    if (const auto m = b.add(t, 1.0)) {
      ++closed;
      EXPECT_NEAR(m->t_end - m->t_start, 0.5, 1e-12);
      EXPECT_NEAR(m->shear_rate, 1.0, 1e-12);
    }
  }
  EXPECT_EQ(closed, 20);
  EXPECT_THROW(b.add(t, 1.0), InputError);
  EXPECT_THROW(ShearRateAverager(0.0, 0.0), InputError);
  EXPECT_THROW(ArrestDetector(0.0), InputError);
  EXPECT_THROW(ArrestDetector(1e-9, -1.0), InputError);
}

TEST(StrainAverager, MeanOfTheVelocityGradient) {
  // Simple shear at rate g(t) = 2 + sin(t) along xy: L = g e1 e2, int L dt = G(t) e1 e2 with
  // G = 2t - cos(t) + 1, and gamma_dot of the mean L = mean(g) / 2 (physics.md).
  auto integral = [](double t) {
    Mat3 m = Mat3::Zero();
    m(0, 1) = 2.0 * t - std::cos(t) + 1.0;
    return m;
  };
  StrainAverager a(2.0, 0.0, integral(0.0));
  std::optional<IntervalMean> mean;
  for (int k = 1; k <= 100 && !mean; ++k) mean = a.add(0.02 * k, integral(0.02 * k));
  ASSERT_TRUE(mean);
  EXPECT_NEAR(mean->t_end, 2.0, 1e-12);
  const double expected = (integral(mean->t_end)(0, 1) - integral(0.0)(0, 1)) / mean->t_end / 2.0;
  EXPECT_NEAR(mean->shear_rate, expected, 1e-14);
  // Shearing forth and back: the mean rate of the interval is zero, although the instantaneous
  // rate never is.
  StrainAverager back(1.0, 0.0, Mat3::Zero());
  Mat3 halfway = Mat3::Zero();
  halfway(0, 1) = 0.5;
  EXPECT_FALSE(back.add(0.5, halfway));
  const auto zero = back.add(1.0, Mat3::Zero());
  ASSERT_TRUE(zero);
  EXPECT_EQ(zero->shear_rate, 0.0);
}

}  // namespace
}  // namespace flowarrest
