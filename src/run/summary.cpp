#include "run/summary.hpp"

#include <cmath>

#include "contact/avx2_lanes.hpp"
#include "contact/avx512_lanes.hpp"
#include "measure/net_strain_arrest.hpp"
#include "measure/strain_rate.hpp"
#include "run/checkpoint.hpp"
#include "run/run_outcome.hpp"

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

// The integral of L dt at each row up to t_until, from the rows' interval means l_* (L is upper
// triangular: the cell's lattice vectors are the columns of an upper-triangular H).
struct StrainHistory {
  std::vector<double> t;
  std::vector<Mat3> integral;
};

StrainHistory strain_history(const TimeSeries& ts, double t_until) {
  const char* const l_names[6] = {"l_xx", "l_yy", "l_zz", "l_xy", "l_xz", "l_yz"};
  const int l_index[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  std::size_t l_col[6];
  for (int c = 0; c < 6; ++c) l_col[c] = ts.column(l_names[c]);
  const std::size_t t = ts.column("t");
  StrainHistory h;
  Mat3 integral = Mat3::Zero();
  for (std::size_t k = 0; k < ts.rows.size() && ts.rows[k][t] <= t_until; ++k) {
    if (k > 0) {
      const double dt = ts.rows[k][t] - ts.rows[k - 1][t];
      for (int c = 0; c < 6; ++c) {
        integral(l_index[c][0], l_index[c][1]) += dt * ts.rows[k][l_col[c]];
      }
    }
    h.t.push_back(ts.rows[k][t]);
    h.integral.push_back(integral);
  }
  return h;
}

nlohmann::json optional_number(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json(nullptr);
}

}  // namespace

const char* flowarrest_version() {
  return FLOWARREST_VERSION;
}

#if defined(__clang__)
#define FLOWARREST_COMPILER "Clang " __clang_version__
#elif defined(__GNUC__)
#define FLOWARREST_COMPILER "GCC " __VERSION__
#else
#define FLOWARREST_COMPILER "an unknown compiler"
#endif

const char* flowarrest_build() {
#if defined(FLOWARREST_AVX512_LANES)
  return FLOWARREST_COMPILER ", AVX-512 stages";
#elif defined(FLOWARREST_AVX2_LANES)
  return FLOWARREST_COMPILER ", AVX2 stages";
#else
  return FLOWARREST_COMPILER ", scalar stages";
#endif
}

nlohmann::json run_summary(const Protocol& protocol, StopReason reason, const TimeSeries& ts) {
  const RunConfig& c = protocol.config();
  const ArrestStatus& a = protocol.state().arrest;
  const Simulation& sim = protocol.simulation();
  nlohmann::json j;
  j["program"] = "flowarrest";
  j["version"] = flowarrest_version();
  j["build"] = flowarrest_build();
  j["checkpoint_format"] = checkpoint_format_version;
  j["status"] = reason == StopReason::interrupted ? "interrupted"
                : reason == StopReason::failed    ? "failed"
                                                  : "finished";
  j["stop_reason"] = to_string(reason);
  const OutcomeVerdict verdict = reason == StopReason::failed
                                     ? OutcomeVerdict{RunOutcome::failed, protocol.failure()}
                                     : classify_run(c.arrest, a, protocol.state().net_arrest);
  j["outcome"] = to_string(verdict.outcome);
  j["outcome_reason"] = verdict.reason;
  j["censored"] = verdict.outcome != RunOutcome::arrested;
  j["particles"] = sim.state().particles.size();
  j["t"] = protocol.time();
  j["step"] = protocol.step();

  const NetStrainState& net = protocol.state().net_arrest;
  const NetStrainSpec net_spec = net_strain_spec(c.arrest);
  // When the deciding criterion confirmed arrest; the state there is the state at arrest.
  std::optional<double> t_decided;
  if (verdict.outcome == RunOutcome::arrested) {
    t_decided = c.arrest.criterion == "gamma_dot" ? a.t_c : net.t_arrest;
  }
  nlohmann::json arrest;
  arrest["criterion"] = c.arrest.criterion;
  arrest["t_arrest"] = optional_number(net.t_arrest);
  // Back-dated from the deciding criterion's time to the start of the final strain plateau.
  std::optional<double> t_stop;
  if (t_decided) {
    const StrainHistory h = strain_history(ts, *t_decided);
    t_stop = plateau_start(h.t, h.integral, net_spec.plateau_tolerance);
  }
  arrest["t_stop"] = optional_number(t_stop);
  arrest["window"] = net_spec.window;
  arrest["net_threshold"] = net_spec.threshold;
  arrest["flow_threshold"] = net_spec.flow_threshold;
  arrest["plateau_tolerance"] = net_spec.plateau_tolerance;
  if (net.last_window) {
    arrest["net_window"] = {net.last_window->t_start, net.last_window->t_end};
    arrest["net_shear_rate"] = net.last_window->shear_rate;
    arrest["net_volumetric_rate"] = net.last_window->volumetric_rate;
  } else {
    arrest["net_window"] = arrest["net_shear_rate"] = arrest["net_volumetric_rate"] = nullptr;
  }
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
  if (t_decided) {
    const std::size_t t = ts.column("t");
    for (std::size_t k = 0; k < ts.rows.size(); ++k) {
      if (std::abs(ts.rows[k][t] - *t_decided) < 0.5 * c.integration.dt) {
        j["state_at_arrest"] = row_json(ts, k);
        break;
      }
    }
  }
  const double t_end = ts.rows.empty() ? 0.0 : ts.rows.back()[ts.column("t")];
  j["late_time_means"] = late_means(ts, (1.0 - c.run.late_fraction) * t_end);
  j["final"] = ts.rows.empty() ? nlohmann::json(nullptr) : row_json(ts, ts.rows.size() - 1);

  j["config"] = to_json(c);
  return j;
}

nlohmann::json run_performance(const Protocol& protocol) {
  const Simulation& sim = protocol.simulation();
  const RunStats s = protocol.stats();
  nlohmann::json perf;
  perf["wall_seconds"] = s.wall_seconds;
  perf["step_seconds"] = s.step_seconds;
  perf["steps"] = s.steps;
  perf["invocations"] = s.invocations;
  perf["threads"] = sim.spec().threads;  // of the last invocation
  const double particle_steps =
      static_cast<double>(s.steps) * static_cast<double>(sim.state().particles.size());
  perf["ns_per_particle_step"] = particle_steps > 0 ? 1e9 * s.step_seconds / particle_steps : 0.0;
  perf["ns_per_particle_step_with_outputs"] =
      particle_steps > 0 ? 1e9 * s.wall_seconds / particle_steps : 0.0;
  perf["neighbor_builds"] = sim.neighbors().builds();
  // Of this invocation: checkpoints do not keep the candidates (neighbor/neighbor_list.hpp).
  perf["candidate_choices"] = sim.neighbors().candidate_choices();
  // Of this invocation too: the steps whose staleness check measured the displacements, the
  // others decided by bounds (neighbor/displacement_bounds.hpp).
  perf["displacement_measurements"] = sim.displacement_measurements();
  perf["flips"] = sim.flips();
  return perf;
}

}  // namespace flowarrest
