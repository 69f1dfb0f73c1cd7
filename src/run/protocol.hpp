// One run of the paper's protocol (physics.md "The protocol"): the initial state (a random gas for
// a seed, a LAMMPS data file, or a checkpoint's state), the applied stress, the step loop with a
// time-series row every output interval (gamma_dot averaged over it from the integral of L dt),
// the arrest detector fed with those means, snapshots and checkpoints on their schedules, and the
// end: run.t_max, or confirmed arrest (run.stop_at_arrest), or a requested stop.
//
// The protocol decides *when*; observers (run/run_directory.hpp writes the files, the program adds
// a progress display) decide what to do with each event. Nothing here prints.
//
//   Protocol protocol(config);                 // or Protocol(config, read_checkpoint(path))
//   RunDirectory dir = RunDirectory::create(out, config, false);
//   const StopReason why = protocol.run({&dir}, [] { return stop_requested; });
//   dir.finish(protocol, why);
//
// Resuming from a checkpoint gives bitwise the rows, snapshots and final state of the run that
// was not interrupted: the checkpoint holds everything the future depends on (run/checkpoint.hpp),
// and no output changes the state (the contact network of a row is measured on copies).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>

#include "io/config.hpp"
#include "measure/contact_network.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol_types.hpp"
#include "run/simulation.hpp"

namespace flowarrest {

class Protocol;

class ProtocolObserver {
 public:
  virtual ~ProtocolObserver() = default;
  // A time-series row (row 0: the initial state, with gamma_dot NaN).
  virtual void on_row(const Protocol&, const Row&) {}
  // A snapshot is due (the start, every run.snapshot_interval, the end).
  virtual void on_snapshot(Protocol&) {}
  // A checkpoint is due (every run.checkpoint_interval, the end, a requested stop).
  virtual void on_checkpoint(Protocol&) {}
};

// The config's intervals in steps.
struct ProtocolSchedule {
  std::uint64_t output_every = 0;
  std::uint64_t snapshot_every = 0;    // 0: start and end only
  std::uint64_t checkpoint_every = 0;  // 0: end and stops only
  std::uint64_t max_steps = 0;
};

// The SimulationSpec of a config for n particles.
SimulationSpec simulation_spec(const RunConfig& config, std::size_t n);

class Protocol {
 public:
  // A new run from config.initial. The config must have passed validate(). Throws InputError
  // (a bad data file or checkpoint) or SimulationError (spheres that cannot be placed).
  explicit Protocol(const RunConfig& config);
  // Goes on from a checkpoint of this run; `config` is the checkpoint's (with at most the keys
  // that may change on resume changed).
  Protocol(const RunConfig& config, Checkpoint checkpoint);

  // Runs until the run is finished or stop_requested() (asked before every step) returns true,
  // notifying the observers; a new run first writes row 0 and the first snapshot. Returns why it
  // stopped; at the end of a finished run a last snapshot and checkpoint are due, after a stop a
  // checkpoint. A state that fails the health check (run/health_check.hpp), or a step that
  // throws SimulationError, ends the run as failed with neither: the files keep the last good
  // row and checkpoint, and failure() says why.
  StopReason run(std::initializer_list<ProtocolObserver*> observers,
                 const std::function<bool()>& stop_requested);

  // Whether the run is over (t_max reached, or arrest confirmed by arrest.criterion with
  // run.stop_at_arrest).
  std::optional<StopReason> finished() const;

  const RunConfig& config() const { return config_; }
  const ProtocolSchedule& schedule() const { return schedule_; }
  const Simulation& simulation() const { return sim_; }
  const ProtocolState& state() const { return state_; }
  // Why the run failed, after run() returned StopReason::failed (else empty).
  const std::string& failure() const { return failure_; }
  std::uint64_t step() const { return sim_.state().step; }
  double time() const { return static_cast<double>(step()) * config_.integration.dt; }
  // The contact network of the current state (built on first use at each step).
  const ContactNetwork& contact_network();
  // The row of the current state; the output interval is the one since the last row.
  Row measure_row();
  // Wall-clock accounting up to now (the previous invocations' included).
  RunStats stats() const;
  // Everything needed to resume from here (timeseries_bytes: the length of timeseries.csv now).
  Checkpoint checkpoint(std::uint64_t timeseries_bytes) const;

 private:
  struct Start;
  Protocol(const RunConfig& config, Start start);
  // Checks the state's health, then measures and hands the row to the observers; false (and
  // failure_ set) when the state has gone wrong.
  bool notify_row(std::initializer_list<ProtocolObserver*> observers);

  RunConfig config_;
  ProtocolSchedule schedule_;
  Simulation sim_;
  ProtocolState state_;
  ArrestDetector detector_;
  NetStrainSpec net_spec_;
  ContactNetwork network_;
  std::uint64_t network_step_ = ~std::uint64_t{0};
  RunStats previous_stats_;  // of the earlier invocations
  // The health check's reference: the volume where this invocation started.
  double initial_volume_ = 0.0;
  std::string failure_;  // why the run failed (StopReason::failed)
  double step_seconds_ = 0.0;
  std::uint64_t steps_ = 0;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace flowarrest
