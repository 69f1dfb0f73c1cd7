// The output directory of one run, as a protocol observer:
//   .flowarrest-run    the marker: this directory is a run (run/run_files.hpp)
//   config.toml        the full config (every key), as run
//   timeseries.csv     one row per output interval (run/timeseries.hpp)
//   snapshots/         particles.STEP.dump and contacts.STEP.dump (io/snapshot_dump.hpp)
//   checkpoint.bin     the last checkpoint (run/checkpoint.hpp), replaced atomically
//   final.data         the final state as a LAMMPS data file
//   summary.json       outcome, t_c, state at arrest or late-time means (run/summary.hpp)
//   performance.json   the cost: wall-clock times, invocations, neighbour builds, flips
// Every file but timeseries.csv (appended, and cut back to the checkpoint's length on resume) is
// written to a temporary name and renamed into place. Other files in the directory are the
// researcher's and are never touched.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "run/protocol.hpp"
#include "run/timeseries.hpp"

namespace flowarrest {

class RunDirectory : public ProtocolObserver {
 public:
  // Throws InputError unless `path` is absent or empty, or holds a run (the marker) that either
  // has neither checkpoint.bin nor summary.json (killed before its first checkpoint: no result
  // to lose, so no overwrite is needed) or may be replaced (overwrite). A directory without the
  // marker is refused either way. A check before anything runs, so that bad input leaves
  // nothing behind.
  static void check_new(const std::string& path, bool overwrite);
  // Creates the directory (replacing the run's files of an old run that check_new accepts, and
  // only those: run/run_files.hpp) and writes the marker, config.toml and the header of
  // timeseries.csv.
  static RunDirectory create(const std::string& path, const RunConfig& config, bool overwrite);
  // For resuming: timeseries.csv cut back to the checkpoint's length, stale temporary files of
  // killed writers removed, and the marker added if the run predates it.
  static RunDirectory reopen(const std::string& path, std::uint64_t timeseries_bytes);
  static std::string checkpoint_path(const std::string& path);
  // config.toml: the full config the run goes on with (rewritten on resume, so that it never
  // describes a run that did not happen).
  static void write_config(const std::string& path, const RunConfig& config);

  void on_row(const Protocol& protocol, const Row& row) override;
  void on_snapshot(Protocol& protocol) override;
  void on_checkpoint(Protocol& protocol) override;

  struct Report {
    nlohmann::json summary;
    nlohmann::json performance;
  };
  // Writes final.data (unless the run was interrupted or failed), performance.json and then
  // summary.json (so that a finished summary always has its performance beside it).
  Report finish(const Protocol& protocol, StopReason reason);
  // The summary.json of the run in `path` if it records a finished run; nothing if it is absent,
  // unreadable or of a run that did not finish.
  static std::optional<nlohmann::json> read_finished_summary(const std::string& path);
  // The performance record of the run in `path`: performance.json, or for a run written before
  // it existed the "performance" block of its summary; null when there is neither.
  static nlohmann::json read_performance(const std::string& path, const nlohmann::json& summary);

  const std::string& path() const { return path_; }

 private:
  RunDirectory(std::string path, TimeSeriesWriter timeseries);
  std::string path_;
  TimeSeriesWriter timeseries_;
};

}  // namespace flowarrest
