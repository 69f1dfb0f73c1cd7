#include "run/run_directory.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/lammps_data.hpp"
#include "io/snapshot_dump.hpp"
#include "run/run_files.hpp"
#include "run/summary.hpp"

namespace flowarrest {
namespace fs = std::filesystem;

void RunDirectory::check_new(const std::string& path, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  if (!fs::is_directory(path, ec)) throw InputError("--out", path, "exists and is not a directory");
  if (fs::is_empty(path, ec)) return;
  const bool has_checkpoint = fs::exists(checkpoint_path(path), ec);
  if (!has_run_marker(path)) {
    // Not made by flowarrest (or by a version before the marker): whatever it holds may be the
    // researcher's, so nothing there is replaced, with or without --force.
    throw InputError(
        "--out", path,
        std::string("is not empty and holds no run (no ") + run_marker_name +
            " marker, which flowarrest writes into the directories it creates): nothing there "
            "is replaced; choose another directory" +
            (has_checkpoint ? ", or `flowarrest resume " + path + "` to continue the run there"
                            : std::string()));
  }
  // A run killed before its first checkpoint (in its first fraction of a second) has no result
  // and cannot be resumed: starting it afresh loses nothing, so it needs no --force. One that
  // wrote a summary (it failed before its first checkpoint) keeps that record unless --force.
  const bool has_summary = fs::exists(file_in(path, "summary.json"), ec);
  if (overwrite || (!has_checkpoint && !has_summary)) return;
  if (has_checkpoint) {
    throw InputError("--out", path,
                     "holds a run (use --force to replace it, or `flowarrest resume " + path +
                         "` to continue it)");
  }
  throw InputError("--out", path,
                   "holds a run that ended before its first checkpoint, with its summary.json "
                   "(use --force to replace it)");
}

RunDirectory::RunDirectory(std::string path, TimeSeriesWriter timeseries)
    : path_(std::move(path)), timeseries_(std::move(timeseries)) {}

RunDirectory RunDirectory::create(const std::string& path, const RunConfig& config,
                                  bool overwrite) {
  check_new(path, overwrite);
  std::error_code ec;
  // check_new let a non-empty directory through only if it is a run: its files go (stale
  // temporaries included), the researcher's stay.
  if (fs::exists(path, ec) && !fs::is_empty(path, ec)) remove_run_files(path);
  fs::create_directories(fs::path(path) / "snapshots");
  write_run_marker(path);
  write_config(path, config);
  return RunDirectory(path, TimeSeriesWriter::create(file_in(path, "timeseries.csv")));
}

void RunDirectory::write_config(const std::string& path, const RunConfig& config) {
  write_file_atomically(file_in(path, "config.toml"), [&](std::ostream& out) {
    out << "# flowarrest " << flowarrest_version() << ": the full configuration of this run\n"
        << to_toml(config);
  });
}

RunDirectory RunDirectory::reopen(const std::string& path, std::uint64_t timeseries_bytes) {
  std::error_code ec;
  fs::create_directories(fs::path(path) / "snapshots", ec);
  remove_stale_temporaries(path);
  // A run of a version before the marker: resuming it shows that it is one.
  if (!has_run_marker(path)) write_run_marker(path);
  return RunDirectory(path,
                      TimeSeriesWriter::resume(file_in(path, "timeseries.csv"), timeseries_bytes));
}

std::string RunDirectory::checkpoint_path(const std::string& path) {
  return file_in(path, "checkpoint.bin");
}

void RunDirectory::on_row(const Protocol&, const Row& row) {
  timeseries_.append(row);
}

void RunDirectory::on_snapshot(Protocol& protocol) {
  const State& s = protocol.simulation().state();
  const std::string step = fmt::format("{:010d}", s.step);
  write_particle_dump(file_in(path_, "snapshots/particles." + step + ".dump"), s.step, s.box,
                      s.particles);
  if (protocol.config().output.contacts) {
    write_contact_dump(file_in(path_, "snapshots/contacts." + step + ".dump"), s.step, s.box,
                       s.particles, protocol.contact_network());
  }
}

void RunDirectory::on_checkpoint(Protocol& protocol) {
  timeseries_.sync();
  write_checkpoint(checkpoint_path(path_), protocol.checkpoint(timeseries_.bytes()));
}

RunDirectory::Report RunDirectory::finish(const Protocol& protocol, StopReason reason) {
  timeseries_.sync();
  // No final state of a run stopped on request (it goes on) or gone numerically wrong.
  if (reason != StopReason::interrupted && reason != StopReason::failed) {
    const State& s = protocol.simulation().state();
    write_lammps_data(file_in(path_, "final.data"), s.box, s.particles,
                      fmt::format("flowarrest final state, step {}", s.step));
  }
  Report report{run_summary(protocol, reason, read_timeseries(file_in(path_, "timeseries.csv"))),
                run_performance(protocol)};
  write_file_atomically(file_in(path_, "performance.json"),
                        [&](std::ostream& out) { out << report.performance.dump(2) << "\n"; });
  write_file_atomically(file_in(path_, "summary.json"),
                        [&](std::ostream& out) { out << report.summary.dump(2) << "\n"; });
  return report;
}

std::optional<nlohmann::json> RunDirectory::read_finished_summary(const std::string& path) {
  std::ifstream in(file_in(path, "summary.json"));
  if (!in) return std::nullopt;
  nlohmann::json summary = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!summary.is_object() || summary.value("status", "") != "finished") return std::nullopt;
  return summary;
}

nlohmann::json RunDirectory::read_performance(const std::string& path,
                                              const nlohmann::json& summary) {
  std::ifstream in(file_in(path, "performance.json"));
  if (in) {
    nlohmann::json performance = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (performance.is_object()) return performance;
  }
  if (summary.is_object() && summary.contains("performance")) return summary["performance"];
  return nullptr;
}

}  // namespace flowarrest
