#include "measure/net_strain_arrest.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/errors.hpp"
#include "measure/strain_rate.hpp"

namespace flowarrest {
namespace {

// How far the strain sym(a) is from sym(b), in shear and in volume: the larger of the two.
double strain_distance(const Mat3& a, const Mat3& b) {
  const Mat3 d = a - b;
  return std::max(shear_rate(d), std::abs(d.trace()));
}

}  // namespace

void validate(const NetStrainSpec& s) {
  if (!(s.window > 0.0) || !std::isfinite(s.window)) {
    throw InputError("arrest.window", fmt::format("{}", s.window), "must be positive and finite");
  }
  if (!(s.threshold > 0.0) || !std::isfinite(s.threshold)) {
    throw InputError("arrest.net_threshold", fmt::format("{}", s.threshold),
                     "must be positive and finite");
  }
  if (!(s.flow_threshold >= s.threshold) || !std::isfinite(s.flow_threshold)) {
    throw InputError(
        "arrest.flow_threshold", fmt::format("{}", s.flow_threshold),
        fmt::format("must be finite and at least arrest.net_threshold ({})", s.threshold));
  }
  if (!(s.plateau_tolerance > 0.0) || !std::isfinite(s.plateau_tolerance)) {
    throw InputError("arrest.plateau_tolerance", fmt::format("{}", s.plateau_tolerance),
                     "must be positive and finite");
  }
}

void observe(NetStrainState& state, const NetStrainSpec& spec, const StrainSample& sample) {
  if (!state.samples.empty() && !(sample.t > state.samples.back().t)) {
    throw InputError("t", fmt::format("{}", sample.t),
                     fmt::format("times must increase (previous: {})", state.samples.back().t));
  }
  if (state.arrested()) return;
  state.samples.push_back(sample);
  const double window_start = sample.t - spec.window * (1.0 - relative_time_tolerance);
  // Keep the latest sample at or before the window's start, as its base.
  while (state.samples.size() > 2 && state.samples[1].t <= window_start) {
    state.samples.pop_front();
  }
  const StrainSample& base = state.samples.front();
  if (base.t > window_start) return;  // less than one window observed
  const double duration = sample.t - base.t;
  const Mat3 mean_gradient = (sample.integral - base.integral) / duration;
  state.last_window =
      WindowRate{base.t, sample.t, shear_rate(mean_gradient), mean_gradient.trace()};
  if (state.last_window->shear_rate < spec.threshold &&
      std::abs(state.last_window->volumetric_rate) < spec.threshold) {
    state.t_arrest = sample.t;
  }
}

std::optional<double> plateau_start(std::span<const double> t, std::span<const Mat3> integral,
                                    double tolerance) {
  if (t.size() != integral.size()) {
    throw InputError("integral", fmt::format("{} samples", integral.size()),
                     fmt::format("the times have {}", t.size()));
  }
  if (t.empty()) return std::nullopt;
  const Mat3& last = integral.back();
  std::size_t k = t.size() - 1;
  while (k > 0 && strain_distance(integral[k - 1], last) <= tolerance) --k;
  return t[k];
}

}  // namespace flowarrest
