// An ensemble: the runs of a sweep (run/sweep.hpp), carried out by workers that take them from a
// shared queue, one at a time, in one directory (docs/ensemble.md):
//   DIR/sweep.toml                the sweep as last started
//   DIR/GROUP/seed=NNNN/          one run directory each, in the format of `flowarrest run`
//   DIR/GROUP/seed=NNNN/error.txt when the run failed: its error (the others go on)
//   DIR/ensemble.csv              one row per run, rewritten atomically whenever a run ends
//   DIR/.claims/                  one lock file per run, held (flock) by the worker running it
//
// Runs' lengths are not known in advance, so the queue is dynamic: a worker asks it for the next
// run when it is free. Started again, an ensemble skips finished (and failed) runs and resumes
// interrupted ones from their checkpoints; a run that finished at an earlier run.t_max than the
// sweep's (raised since) is continued from its last checkpoint to the sweep's. An interrupted run
// whose checkpoint has gone since is "lost": skipped and reported, started afresh only when asked
// (restart_lost). A run claimed by
// another worker, process or MPI rank (its lock held) is skipped, so two ensembles on one directory
// never run the same run twice; a lock dies with its process, so a killed worker's run is free to
// be resumed.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "run/sweep.hpp"

namespace flowarrest {

// The queue of run indices a worker draws from.
class WorkQueue {
 public:
  virtual ~WorkQueue() = default;
  // The next index to try, or nullopt when the queue is exhausted. Thread-safe.
  virtual std::optional<std::size_t> next() = 0;
};

// The indices shard, shard + shards, shard + 2 shards, ... below `size`, handed out in order to
// whichever worker asks (shards = 1: all of them). For a job array: --shard K/M.
class StridedQueue : public WorkQueue {
 public:
  // Throws InputError unless shard < shards.
  StridedQueue(std::size_t size, std::size_t shard = 0, std::size_t shards = 1);
  std::optional<std::size_t> next() override;

 private:
  std::size_t size_, shard_, shards_;
  std::atomic<std::size_t> drawn_{0};
};

struct EnsembleOptions {
  std::size_t workers = 1;    // threads of this process, each running one run at a time
  bool retry_failed = false;  // run again the runs that failed before
  bool restart_lost = false;  // start afresh the runs interrupted whose checkpoint is gone
};

struct EnsembleTally {
  std::size_t finished = 0;     // runs that ended here (arrested, flowing or undecided)
  std::size_t failed = 0;       // runs that failed here
  std::size_t interrupted = 0;  // runs stopped by a request (checkpointed)
  std::size_t skipped = 0;      // done before, failed before, or claimed by another worker
  std::size_t lost = 0;         // interrupted before, their checkpoint gone since (skipped)
};

// One line for each run that ends (for a progress display); called from the workers' threads,
// one at a time.
using EnsembleLog = std::function<void(const std::string&)>;

// Runs the queue's runs of the sweep in `dir` with options.workers threads, until the queue is
// exhausted or stop_requested() (asked before each run and at every step) returns true.
EnsembleTally run_ensemble(const Sweep& sweep, const std::string& dir, WorkQueue& queue,
                           const EnsembleOptions& options,
                           const std::function<bool()>& stop_requested, const EnsembleLog& log);

// What run_ensemble() would do with a run, as the directory stands.
enum class PlannedAction {
  start,    // never started, or killed before its first checkpoint
  resume,   // interrupted: goes on from its checkpoint
  extend,   // finished at an earlier run.t_max than the sweep's: continued to the sweep's
  retry,    // failed, and retry_failed asked
  lost,     // interrupted, its checkpoint gone since (skipped)
  restart,  // lost, and restart_lost asked: started afresh
  done,     // finished (skipped)
  failed,   // failed (skipped)
  claimed,  // being run now by another worker, process or rank (skipped)
};
const char* to_string(PlannedAction action);

struct PlannedRun {
  const RunSpec* run;
  PlannedAction action;
  // Where the run stood at its last summary (interrupted or finished); none when it has none (a
  // run killed before writing one goes on from its last checkpoint all the same).
  std::optional<double> t;
};

// The plan of run_ensemble() for the queue's runs of the sweep in `dir`, read without writing
// anything (`flowarrest ensemble --dry-run`). The queue is drawn to its end.
std::vector<PlannedRun> plan_ensemble(const Sweep& sweep, const std::string& dir, WorkQueue& queue,
                                      bool retry_failed, bool restart_lost);

struct EnsembleCounts {
  std::size_t finished = 0;
  std::size_t failed = 0;
  std::size_t lost = 0;       // interrupted, the checkpoint gone (started only when asked)
  std::size_t remaining = 0;  // pending, interrupted, or stopped short of the sweep's t_max
};

// Rewrites DIR/ensemble.csv from the run directories (atomically, under a lock shared by every
// process on the directory) and counts its runs. Its rows follow the sweep's order, whoever ran
// what.
EnsembleCounts write_ensemble_csv(const Sweep& sweep, const std::string& dir);

// The header of ensemble.csv (docs/ensemble.md describes each column).
const std::vector<std::string>& ensemble_columns();

}  // namespace flowarrest
