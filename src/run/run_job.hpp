// One run carried out in its directory, as `flowarrest run`, `flowarrest resume` and the
// ensemble's workers do it: set-up (bad input fails before any file is written), the protocol
// with the directory's observer, and the summary.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol.hpp"

namespace flowarrest {

// Asked before every step, with the run's protocol (its step and time).
using StopRequest = std::function<bool(const Protocol&)>;

struct JobResult {
  StopReason reason = StopReason::t_max;
  nlohmann::json summary;
  nlohmann::json performance;  // what performance.json holds
  std::string path;            // the run directory
  // Resumed after it had finished: nothing was run and no file rewritten (summary: the one on
  // disk).
  bool already_finished = false;
};

// The keys that may change when a run is resumed (run.t_max and the output schedules).
std::set<std::string> resumable_keys();

// The config a resumed run goes on with: the checkpoint's, with the resumable keys taken from
// `wanted` (a run directory's config.toml, an ensemble's sweep). Throws InputError naming the
// first other key whose value differs (the run that was started cannot become another one), and
// when run.t_max is before the checkpoint.
RunConfig resume_config(const Checkpoint& checkpoint, const RunConfig& wanted,
                        const std::string& source);

// Starts the run of `config` in `path`: the directory must be absent, empty, or (with overwrite,
// or when it holds no checkpoint) a run directory of this program (run/run_directory.hpp).
JobResult start_job(const RunConfig& config, const std::string& path, bool overwrite,
                    ProtocolObserver* extra, const StopRequest& stop_requested);

// Continues the run in `path` from its checkpoint with `config` (from resume_config()). A run
// that had finished (its checkpoint is at its stop under `config`, and its summary.json says
// "finished" at the checkpoint's step) is left as it is: its files, the checkpoint's wall-clock
// record included, are not rewritten.
JobResult resume_job(const RunConfig& config, Checkpoint checkpoint, const std::string& path,
                     ProtocolObserver* extra, const StopRequest& stop_requested);

}  // namespace flowarrest
