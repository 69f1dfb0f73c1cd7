#include "run/protocol.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"
#include "measure/energy.hpp"
#include "measure/measurements.hpp"
#include "particles/initial_state.hpp"
#include "particles/state_checks.hpp"
#include "run/health_check.hpp"
#include "run/memory_estimate.hpp"
#include "run/run_outcome.hpp"

namespace flowarrest {

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::t_max:
      return "t_max";
    case StopReason::arrested:
      return "arrested";
    case StopReason::interrupted:
      return "interrupted";
    case StopReason::failed:
      return "failed";
  }
  return "unknown";
}

SimulationSpec simulation_spec(const RunConfig& c, std::size_t n) {
  SimulationSpec spec;
  spec.contact_law = contact_law_named(c.contact.model);
  spec.contact.kn = c.contact.kn;
  spec.contact.kt = c.contact.kt;
  spec.contact.gamma_n = c.contact.gamma_n;
  spec.contact.gamma_t = c.contact.gamma_t;
  spec.contact.mu_s = c.contact.mu_s;
  spec.contact.limit_damping = c.contact.limit_damping;
  spec.affine_contact_velocity = c.contact.affine_velocity;
  spec.dt = c.integration.dt;
  spec.skin = c.integration.skin;
  spec.candidate_gap = c.integration.candidate_gap;
  spec.sort_interval = c.integration.sort_interval;
  spec.threads = static_cast<int>(c.run.threads);
  StressControlSpec cell;
  cell.applied_stress = c.applied_stress();
  // physics.md: W_g = N kn d^2 / omega_g^2 with d the mean diameter (1).
  cell.cell_mass = StressControlSpec::paper_cell_mass(n, c.cell.omega_g, c.contact.kn, 1.0);
  cell.volumetric_drag = c.cell.volumetric_drag;
  cell.shear_drag = c.cell.shear_drag;
  cell.reference_reset_interval = c.cell.reference_reset_interval;
  cell.flip_tilt = c.cell.flip_tilt;
  cell.rotational_kinetic_stress = c.cell.rotational_kinetic_stress;
  cell.couple_diagonal = c.cell.couple_diagonal;
  spec.stress_control = cell;
  return spec;
}

namespace {

Simulation make_simulation(const RunConfig& c, State state) {
  const std::size_t n = state.particles.size();
  return Simulation(std::move(state), simulation_spec(c, n));
}

ProtocolSchedule schedule_of(const RunConfig& c) {
  return ProtocolSchedule{c.steps_of(c.run.output_interval), c.steps_of(c.run.snapshot_interval),
                          c.steps_of(c.run.checkpoint_interval), c.steps_of(c.run.t_max)};
}

}  // namespace

struct Protocol::Start {
  State state{Box::cube(1.0), Particles{}, 0};
  std::optional<Simulation::Internals> internals;
};

Protocol::Protocol(const RunConfig& config)
    : Protocol(config, [&] {
        Start start;
        if (config.initial.source == "random_gas") {
          // Before anything is allocated: a run far too large for the machine is refused.
          check_memory(config.system.n, machine_memory_bytes());
          GasSpec gas;
          gas.n = config.system.n;
          gas.volume_fraction = config.initial.volume_fraction;
          gas.diameter_min = config.system.diameter_min;
          gas.diameter_max = config.system.diameter_max;
          gas.density = config.system.density;
          gas.seed = config.system.seed;
          InitialState s = random_gas(gas);
          start.state = State{s.box, std::move(s.particles), 0};
        } else if (config.initial.source == "data") {
          DataFileState s = read_lammps_data(config.initial.file);
          check_memory(s.particles.size(), machine_memory_bytes());
          check_starting_state(s.box, s.particles, config.initial.file);
          start.state = State{s.box, std::move(s.particles), 0};
        } else if (config.initial.source == "checkpoint") {
          // The state of another run with the clock restarted: spheres, springs and cell velocity
          // carry on; the step counter, the sort schedule and the integral of L dt start from zero.
          Checkpoint cp = read_checkpoint(config.initial.file);
          check_starting_state(cp.state.box, cp.state.particles, config.initial.file);
          start.state = std::move(cp.state);
          start.state.step = 0;
          Simulation::Internals in = std::move(cp.internals);
          in.last_sort_step = 0;
          if (!in.cell) {
            throw InputError("initial.file", config.initial.file,
                             "checkpoint without a cell state");
          }
          in.cell->steps = 0;
          in.cell->elapsed_time = 0.0;
          in.cell->velocity_gradient_integral.setZero();
          start.internals = std::move(in);
        } else {
          throw InputError("initial.source", config.initial.source, "unknown source");
        }
        return start;
      }()) {}

Protocol::Protocol(const RunConfig& config, Start start)
    : config_(config),
      schedule_(schedule_of(config)),
      sim_(make_simulation(config, std::move(start.state))),
      detector_(config.arrest.threshold, config.arrest.hold_time),
      net_spec_(net_strain_spec(config.arrest)),
      started_(std::chrono::steady_clock::now()) {
  initial_volume_ = sim_.state().box.volume();
  if (start.internals) {
    sim_.restore(std::move(*start.internals));
  } else {
    sim_.setup();
  }
}

Protocol::Protocol(const RunConfig& config, Checkpoint cp)
    : config_(config),
      schedule_(schedule_of(config)),
      sim_(make_simulation(config, std::move(cp.state))),
      state_(cp.protocol),
      detector_(config.arrest.threshold, config.arrest.hold_time, cp.protocol.arrest),
      net_spec_(net_strain_spec(config.arrest)),
      previous_stats_(cp.stats),
      started_(std::chrono::steady_clock::now()) {
  initial_volume_ = sim_.state().box.volume();
  sim_.restore(std::move(cp.internals));
}

const ContactNetwork& Protocol::contact_network() {
  if (network_step_ != step()) {
    with_contact_model(sim_.spec().contact_law, sim_.spec().contact, [&](const auto& model) {
      build_contact_network(network_, model, sim_.state().box, sim_.state().particles,
                            sim_.neighbors().pairs(), sim_.history(),
                            sim_.contact_velocity_gradient());
    });
    network_step_ = step();
  }
  return network_;
}

Row Protocol::measure_row() {
  const State& s = sim_.state();
  const StressControlledIntegrator& cell = *sim_.stress_control();
  Row row;
  row.step = s.step;
  row.t = time();
  MeasureOptions options;
  options.rattler_min_contacts = static_cast<int>(config_.measure.rattler_min_contacts);
  row.m = measure(contact_network(), s.box, s.particles, options);
  if (s.step > state_.last_row_step) {
    row.rate = mean_strain_rate(
        state_.last_row_integral, cell.velocity_gradient_integral(),
        static_cast<double>(s.step - state_.last_row_step) * config_.integration.dt);
  } else {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    row.rate.shear_rate = row.rate.volumetric_rate = nan;
    row.rate.velocity_gradient = row.rate.strain_rate = Mat3::Constant(nan);
  }
  row.kinetic_energy = translational_kinetic_energy(s.particles);
  row.rotational_energy = rotational_kinetic_energy(s.particles);
  row.elastic_energy = sim_.contact_sums().elastic_energy;
  row.cell_energy = cell.cell_energy(s.box);
  row.drag_stress = cell.drag_stress(s.box);
  row.cell_internal_stress = cell.internal_stress();
  row.h = s.box.h();
  row.flips = sim_.flips();
  return row;
}

bool Protocol::notify_row(std::initializer_list<ProtocolObserver*> observers) {
  if (auto problem =
          health_problem(sim_.state(), sim_.spec(), contact_network(), initial_volume_)) {
    failure_ = std::move(*problem);
    return false;  // the state is not written: the last row and checkpoint are the last good ones
  }
  const Row row = measure_row();
  if (state_.rows > 0) {
    const IntervalMean mean{static_cast<double>(state_.last_row_step) * config_.integration.dt,
                            row.t, row.rate.shear_rate};
    state_.arrest = detector_.observe(mean);
  }
  observe(state_.net_arrest, net_spec_,
          StrainSample{row.t, sim_.stress_control()->velocity_gradient_integral()});
  state_.last_row_step = row.step;
  state_.last_row_integral = sim_.stress_control()->velocity_gradient_integral();
  ++state_.rows;
  for (ProtocolObserver* o : observers) o->on_row(*this, row);
  return true;
}

std::optional<StopReason> Protocol::finished() const {
  if (config_.run.stop_at_arrest &&
      arrest_confirmed(config_.arrest, state_.arrest, state_.net_arrest)) {
    return StopReason::arrested;
  }
  if (step() >= schedule_.max_steps) return StopReason::t_max;
  return std::nullopt;
}

StopReason Protocol::run(std::initializer_list<ProtocolObserver*> observers,
                         const std::function<bool()>& stop_requested) {
  std::uint64_t snapshot_at = ~std::uint64_t{0}, checkpoint_at = ~std::uint64_t{0};
  if (state_.rows == 0) {
    if (!notify_row(observers)) return StopReason::failed;
    for (ProtocolObserver* o : observers) o->on_snapshot(*this);
    snapshot_at = step();
  }
  StopReason reason;
  while (true) {
    if (const auto done = finished()) {
      reason = *done;
      break;
    }
    if (stop_requested && stop_requested()) {
      reason = StopReason::interrupted;
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    try {
      sim_.step();
    } catch (const SimulationError& e) {  // e.g. a cell too thin for the neighbour list
      failure_ = e.what();
      return StopReason::failed;
    }
    step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++steps_;
    const std::uint64_t s = step();
    if ((s % schedule_.output_every == 0 || s == schedule_.max_steps) && !notify_row(observers)) {
      return StopReason::failed;  // no snapshot or checkpoint of a state gone wrong
    }
    if (schedule_.snapshot_every > 0 && s % schedule_.snapshot_every == 0) {
      for (ProtocolObserver* o : observers) o->on_snapshot(*this);
      snapshot_at = s;
    }
    if (schedule_.checkpoint_every > 0 && s % schedule_.checkpoint_every == 0) {
      for (ProtocolObserver* o : observers) o->on_checkpoint(*this);
      checkpoint_at = s;
    }
  }
  if (reason != StopReason::interrupted && snapshot_at != step()) {
    for (ProtocolObserver* o : observers) o->on_snapshot(*this);
  }
  if (checkpoint_at != step()) {
    for (ProtocolObserver* o : observers) o->on_checkpoint(*this);
  }
  return reason;
}

RunStats Protocol::stats() const {
  RunStats s = previous_stats_;
  s.wall_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  s.step_seconds += step_seconds_;
  s.steps += steps_;
  s.invocations += 1;
  return s;
}

Checkpoint Protocol::checkpoint(std::uint64_t timeseries_bytes) const {
  Checkpoint c;
  c.config_toml = to_toml(config_);
  c.state = sim_.state();
  c.internals = sim_.internals();
  c.protocol = state_;
  c.stats = stats();
  c.timeseries_bytes = timeseries_bytes;
  return c;
}

}  // namespace flowarrest
