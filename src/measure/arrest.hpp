// The shear rate averaged over intervals, and the arrest detector (physics.md "Measurements",
// "The protocol").
//
// Intervals: consecutive, of a fixed nominal length, on the grid t_start + k * interval. An
// interval closes at the first input time at or past its nominal end (within 1e-9 of the
// length, so that accumulated round-off in the times does not shift the grid), and its actual
// bounds are reported. Input at a time past several nominal ends closes one interval only (the
// grid then restarts from that time), so no interval is ever empty.
//
// Arrest: t_c is the end of the first interval whose mean gamma_dot is below the threshold
// (strictly), provided the rate stays below it in every following interval until
// t_c + hold_time; an interval at or above the threshold during the hold rejects that
// crossing, and the search goes on from the next interval. With hold_time = 0 the first crossing
// is final. The interval that gave t_c is reported with it: near arrest gamma_dot hovers around
// the threshold, so t_c depends on the averaging interval.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "core/types.hpp"

namespace flowarrest {

struct IntervalMean {
  double t_start = 0.0;
  double t_end = 0.0;
  double shear_rate = 0.0;  // mean gamma_dot over [t_start, t_end]
};

// Averages a stream of shear rates: add(t, g) means that gamma_dot = g over (t_previous, t]
// (e.g. one step's rate, or a time series row that already holds the mean since the previous
// row), so the mean of an interval is sum g dt / (t_end - t_start).
class ShearRateAverager {
 public:
  // Throws InputError unless interval > 0.
  ShearRateAverager(double interval, double t_start);
  // Throws InputError unless t increases. Returns the mean of the interval that t closes.
  std::optional<IntervalMean> add(double t, double shear_rate);
  double interval() const { return interval_; }

 private:
  double interval_;
  double grid_start_;  // where the nominal grid of the current interval began
  std::int64_t k_ = 1;
  double t_start_;
  double t_last_;
  double integral_ = 0.0;
};

// Averages from the integral of the velocity gradient, int L dt (as the stress-controlled
// integrator accumulates it): the mean over an interval is gamma_dot of the mean L,
// mean_strain_rate() of measure/strain_rate.hpp, as physics.md asks. It is not the mean of the
// instantaneous gamma_dot (a nonlinear function of L): a cell that shears back and forth has a
// small mean rate by this definition.
class StrainAverager {
 public:
  // Throws InputError unless interval > 0.
  StrainAverager(double interval, double t_start, const Mat3& integral_at_start);
  // Throws InputError unless t increases.
  std::optional<IntervalMean> add(double t, const Mat3& integral);
  double interval() const { return interval_; }

 private:
  double interval_;
  double grid_start_;
  std::int64_t k_ = 1;
  double t_start_;
  double t_last_;
  Mat3 integral_start_;
};

enum class ArrestOutcome {
  flowing,       // the last interval was at or above the threshold: not arrested (yet)
  undetermined,  // below the threshold since t_c, but the hold time has not passed
  arrested,      // below the threshold from t_c for at least the hold time
};
const char* to_string(ArrestOutcome outcome);

struct ArrestStatus {
  ArrestOutcome outcome = ArrestOutcome::flowing;
  // The crossing: set when arrested, and while undetermined (a candidate).
  std::optional<double> t_c;
  std::optional<IntervalMean> crossing;  // the interval whose mean gave t_c
  std::size_t rejected_crossings = 0;    // crossings undone by a rise during their hold
  std::size_t intervals = 0;             // intervals observed
  double observed_until = 0.0;           // end of the last interval observed
  // At the end of a run: an arrested run gives an event at t_c; a flowing or undetermined run is
  // right-censored at observed_until (for the statistics of t_c).
  bool censored() const { return outcome != ArrestOutcome::arrested; }
};

class ArrestDetector {
 public:
  // Throws InputError unless threshold > 0 and hold_time >= 0.
  explicit ArrestDetector(double threshold = 1e-9, double hold_time = 0.0);
  // A detector that goes on from `status` (e.g. read from a checkpoint): observe() then behaves
  // as the detector that reached that status. Throws InputError as above.
  ArrestDetector(double threshold, double hold_time, const ArrestStatus& status);
  // The next interval, in time order. Once arrested, the status no longer changes.
  const ArrestStatus& observe(const IntervalMean& interval);
  const ArrestStatus& status() const { return status_; }
  bool arrested() const { return status_.outcome == ArrestOutcome::arrested; }
  double threshold() const { return threshold_; }
  double hold_time() const { return hold_time_; }

 private:
  double threshold_;
  double hold_time_;
  ArrestStatus status_;
};

struct ArrestSpec {
  double threshold = 1e-9;  // on gamma_dot, kn-units 1/tau0
  double interval = 1.0;    // averaging interval, tau0
  double hold_time = 0.0;   // tau0
};

// A whole series at once: (t[k], gamma_dot[k]) for k >= 1 holds over (t[k-1], t[k]]; t[0] marks
// the start. Throws InputError for series of different lengths or with fewer than 2 samples.
ArrestStatus detect_arrest(std::span<const double> t, std::span<const double> shear_rate,
                           const ArrestSpec& spec);

}  // namespace flowarrest
