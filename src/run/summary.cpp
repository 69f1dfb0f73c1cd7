#include "run/summary.hpp"

#include <cmath>

#include "measure/strain_rate.hpp"
#include "run/checkpoint.hpp"

#ifndef FLOWARREST_VERSION
#define FLOWARREST_VERSION "unknown"
#endif

namespace flowarrest {
namespace {

// The time-series quantities a summary reports.
const char* const summary_columns[] = {
    "gamma_dot",  "phi",       "z",      "z_nr",   "rattlers", "p",        "tau",
    "mu",         "a_c",       "a_n",    "a_t",    "a_c_star", "a_n_star", "a_t_star",
    "a_star_sum", "mu_fabric", "coax_c", "coax_n", "coax_t"};

nlohmann::json row_json(const TimeSeries& ts, std::size_t k) {
  nlohmann::json j;
  j["t"] = ts.rows[k][ts.column("t")];
  j["step"] = static_cast<std::uint64_t>(ts.rows[k][ts.column("step")]);
  for (const char* c : summary_columns) j[c] = ts.rows[k][ts.column(c)];
  return j;
}

// Means over the rows with t >= t_from (NaN values skipped), with their count.
nlohmann::json late_means(const TimeSeries& ts, double t_from) {
  nlohmann::json j;
  const std::size_t t = ts.column("t");
  std::size_t first = ts.rows.size();
  for (std::size_t k = 0; k < ts.rows.size(); ++k) {
    if (ts.rows[k][t] >= t_from && ts.rows[k][t] > 0.0) {
      first = k;
      break;
    }
  }
  j["t_from"] = t_from;
  j["t_to"] = ts.rows.empty() ? 0.0 : ts.rows.back()[t];
  j["rows"] = ts.rows.size() - first;
  for (const char* c : summary_columns) {
    const std::size_t col = ts.column(c);
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t k = first; k < ts.rows.size(); ++k) {
      if (std::isfinite(ts.rows[k][col])) {
        sum += ts.rows[k][col];
        ++count;
      }
    }
    j[c] = count > 0 ? nlohmann::json(sum / static_cast<double>(count)) : nlohmann::json(nullptr);
  }
  // gamma_dot of the window's mean velocity gradient (each row's interval mean weighted by its
  // length): the net shear rate. Unlike the mean of gamma_dot, a norm, it does not count an
  // elastic oscillation of the cell, so it tells an arrested but ringing packing (net ~ 0) from a
  // flowing one.
  const char* const l_names[6] = {"l_xx", "l_yy", "l_zz", "l_xy", "l_xz", "l_yz"};
  const int l_index[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  Mat3 integral = Mat3::Zero();
  double duration = 0.0;
  for (std::size_t k = std::max<std::size_t>(first, 1); k < ts.rows.size(); ++k) {
    const double dt = ts.rows[k][t] - ts.rows[k - 1][t];
    if (!(dt > 0.0) || !std::isfinite(ts.rows[k][ts.column("l_xy")])) continue;
    for (int c = 0; c < 6; ++c) {
      integral(l_index[c][0], l_index[c][1]) += dt * ts.rows[k][ts.column(l_names[c])];
    }
    duration += dt;
  }
  j["net_gamma_dot"] =
      duration > 0.0 ? nlohmann::json(shear_rate(integral / duration)) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

const char* flowarrest_version() {
  return FLOWARREST_VERSION;
}

const char* outcome_name(const ArrestStatus& status) {
  switch (status.outcome) {
    case ArrestOutcome::arrested:
      return "arrested";
    case ArrestOutcome::undetermined:
      return "censored";
    case ArrestOutcome::flowing:
      return "flowing";
  }
  return "unknown";
}

nlohmann::json run_summary(const Protocol& protocol, StopReason reason, const TimeSeries& ts) {
  const RunConfig& c = protocol.config();
  const ArrestStatus& a = protocol.state().arrest;
  const Simulation& sim = protocol.simulation();
  nlohmann::json j;
  j["program"] = "flowarrest";
  j["version"] = flowarrest_version();
  j["checkpoint_format"] = checkpoint_format_version;
  j["status"] = reason == StopReason::interrupted ? "interrupted" : "finished";
  j["stop_reason"] = to_string(reason);
  j["outcome"] = outcome_name(a);
  j["censored"] = a.censored();
  j["particles"] = sim.state().particles.size();
  j["t"] = protocol.time();
  j["step"] = protocol.step();

  nlohmann::json arrest;
  arrest["threshold"] = c.arrest.threshold;
  arrest["hold_time"] = c.arrest.hold_time;
  arrest["averaging_interval"] = c.run.output_interval;
  arrest["t_c"] = a.t_c ? nlohmann::json(*a.t_c) : nlohmann::json(nullptr);
  if (a.crossing) {
    arrest["crossing_interval"] = {a.crossing->t_start, a.crossing->t_end};
    arrest["gamma_dot_at_crossing"] = a.crossing->shear_rate;
  } else {
    arrest["crossing_interval"] = nullptr;
    arrest["gamma_dot_at_crossing"] = nullptr;
  }
  arrest["rejected_crossings"] = a.rejected_crossings;
  arrest["intervals"] = a.intervals;
  arrest["observed_until"] = a.observed_until;
  j["arrest"] = arrest;

  j["state_at_arrest"] = nullptr;
  if (a.t_c) {
    const std::size_t t = ts.column("t");
    for (std::size_t k = 0; k < ts.rows.size(); ++k) {
      if (std::abs(ts.rows[k][t] - *a.t_c) < 0.5 * c.integration.dt) {
        j["state_at_arrest"] = row_json(ts, k);
        break;
      }
    }
  }
  const double t_end = ts.rows.empty() ? 0.0 : ts.rows.back()[ts.column("t")];
  j["late_time_means"] = late_means(ts, (1.0 - c.run.late_fraction) * t_end);
  j["final"] = ts.rows.empty() ? nlohmann::json(nullptr) : row_json(ts, ts.rows.size() - 1);

  const RunStats s = protocol.stats();
  nlohmann::json perf;
  perf["wall_seconds"] = s.wall_seconds;
  perf["step_seconds"] = s.step_seconds;
  perf["steps"] = s.steps;
  perf["invocations"] = s.invocations;
  const double particle_steps =
      static_cast<double>(s.steps) * static_cast<double>(sim.state().particles.size());
  perf["ns_per_particle_step"] = particle_steps > 0 ? 1e9 * s.step_seconds / particle_steps : 0.0;
  perf["ns_per_particle_step_with_outputs"] =
      particle_steps > 0 ? 1e9 * s.wall_seconds / particle_steps : 0.0;
  perf["neighbor_builds"] = sim.neighbors().builds();
  perf["flips"] = sim.flips();
  j["performance"] = perf;
  j["config"] = to_json(c);
  return j;
}

}  // namespace flowarrest
