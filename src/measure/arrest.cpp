#include "measure/arrest.hpp"

#include <fmt/format.h>

#include <string>

#include "core/errors.hpp"
#include "measure/strain_rate.hpp"

namespace flowarrest {
namespace {

std::string number(double x) {
  return fmt::format("{}", x);
}

void check_interval(double interval) {
  if (!(interval > 0.0)) {
    throw InputError("interval", number(interval), "the averaging interval must be positive");
  }
}

void check_increasing(double t, double t_last) {
  if (!(t > t_last)) {
    throw InputError("t", number(t), "times must increase (previous: " + number(t_last) + ")");
  }
}

// Whether t closes the interval that ends at grid_start + k interval; if so, advances the grid
// (restarting it at t if t is past the next nominal end too).
bool closes(double t, double interval, double& grid_start, std::int64_t& k) {
  const double tolerance = relative_time_tolerance * interval;
  if (t < grid_start + static_cast<double>(k) * interval - tolerance) return false;
  ++k;
  if (t >= grid_start + static_cast<double>(k) * interval - tolerance) {
    grid_start = t;
    k = 1;
  }
  return true;
}

}  // namespace

ShearRateAverager::ShearRateAverager(double interval, double t_start)
    : interval_(interval), grid_start_(t_start), t_start_(t_start), t_last_(t_start) {
  check_interval(interval);
}

std::optional<IntervalMean> ShearRateAverager::add(double t, double shear_rate) {
  check_increasing(t, t_last_);
  integral_ += shear_rate * (t - t_last_);
  t_last_ = t;
  if (!closes(t, interval_, grid_start_, k_)) return std::nullopt;
  const IntervalMean mean{t_start_, t, integral_ / (t - t_start_)};
  t_start_ = t;
  integral_ = 0.0;
  return mean;
}

StrainAverager::StrainAverager(double interval, double t_start, const Mat3& integral_at_start)
    : interval_(interval),
      grid_start_(t_start),
      t_start_(t_start),
      t_last_(t_start),
      integral_start_(integral_at_start) {
  check_interval(interval);
}

std::optional<IntervalMean> StrainAverager::add(double t, const Mat3& integral) {
  check_increasing(t, t_last_);
  t_last_ = t;
  if (!closes(t, interval_, grid_start_, k_)) return std::nullopt;
  const IntervalMean mean{t_start_, t,
                          mean_strain_rate(integral_start_, integral, t - t_start_).shear_rate};
  t_start_ = t;
  integral_start_ = integral;
  return mean;
}

const char* to_string(ArrestOutcome outcome) {
  switch (outcome) {
    case ArrestOutcome::flowing:
      return "flowing";
    case ArrestOutcome::undetermined:
      return "undetermined";
    case ArrestOutcome::arrested:
      return "arrested";
  }
  return "unknown";
}

ArrestDetector::ArrestDetector(double threshold, double hold_time)
    : threshold_(threshold), hold_time_(hold_time) {
  if (!(threshold > 0.0)) {
    throw InputError("threshold", number(threshold), "the arrest threshold must be positive");
  }
  if (!(hold_time >= 0.0)) {
    throw InputError("hold_time", number(hold_time), "the hold time must not be negative");
  }
}

ArrestDetector::ArrestDetector(double threshold, double hold_time, const ArrestStatus& status)
    : ArrestDetector(threshold, hold_time) {
  status_ = status;
}

const ArrestStatus& ArrestDetector::observe(const IntervalMean& interval) {
  if (arrested()) return status_;
  ++status_.intervals;
  status_.observed_until = interval.t_end;
  // NaN compares false: an undefined rate never counts as arrested.
  const bool below = interval.shear_rate < threshold_;
  if (status_.outcome == ArrestOutcome::undetermined) {
    if (!below) {
      ++status_.rejected_crossings;
      status_.outcome = ArrestOutcome::flowing;
      status_.t_c.reset();
      status_.crossing.reset();
    } else {
      const double tolerance =
          relative_time_tolerance * (hold_time_ + (interval.t_end - interval.t_start));
      if (interval.t_end >= *status_.t_c + hold_time_ - tolerance) {
        status_.outcome = ArrestOutcome::arrested;
      }
    }
    return status_;
  }
  if (below) {
    status_.t_c = interval.t_end;
    status_.crossing = interval;
    status_.outcome = hold_time_ > 0.0 ? ArrestOutcome::undetermined : ArrestOutcome::arrested;
  }
  return status_;
}

ArrestStatus detect_arrest(std::span<const double> t, std::span<const double> shear_rate,
                           const ArrestSpec& spec) {
  if (t.size() != shear_rate.size()) {
    throw InputError("shear_rate", std::to_string(shear_rate.size()) + " values",
                     "needs one value per time (" + std::to_string(t.size()) + " times)");
  }
  if (t.size() < 2) {
    throw InputError("t", std::to_string(t.size()) + " values",
                     "a series needs at least 2 samples");
  }
  ShearRateAverager averager(spec.interval, t[0]);
  ArrestDetector detector(spec.threshold, spec.hold_time);
  for (std::size_t k = 1; k < t.size() && !detector.arrested(); ++k) {
    if (const auto mean = averager.add(t[k], shear_rate[k])) detector.observe(*mean);
  }
  return detector.status();
}

}  // namespace flowarrest
