// `flowarrest ensemble SWEEP.toml`: the runs of a sweep on this machine's cores, across MPI ranks
// (mpirun -n K), or as one shard of a job array (--shard K/M), into one directory
// (run/ensemble.hpp); `flowarrest stats DIR`: the ensemble's statistics and figures
// (python/ensemble_stats.py).
//
// Exit status: 0 when every run of this process's share ended (arrested, flowing, undecided),
// 1 when some failed (each recorded in its error.txt and ensemble.csv), 2 for bad input
// (nothing run), 75 or 128 + signal when stopped (the runs in flight checkpointed; start the same
// command again to go on).
#pragma once

#include <CLI/CLI.hpp>

namespace flowarrest::app {

void add_ensemble_commands(CLI::App& app);

}  // namespace flowarrest::app
