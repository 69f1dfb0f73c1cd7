#include "run/run_job.hpp"

#include <fmt/format.h>

#include <utility>

#include "core/errors.hpp"
#include "run/run_directory.hpp"

namespace flowarrest {
namespace {

// An observer that does nothing, for runs without a progress display.
class NoObserver : public ProtocolObserver {};

JobResult execute(Protocol& protocol, RunDirectory& dir, ProtocolObserver* extra,
                  const StopRequest& stop_requested) {
  NoObserver none;
  JobResult result;
  result.reason = protocol.run({&dir, extra ? extra : &none},
                               [&] { return stop_requested && stop_requested(protocol); });
  RunDirectory::Report report = dir.finish(protocol, result.reason);
  result.summary = std::move(report.summary);
  result.performance = std::move(report.performance);
  result.path = dir.path();
  return result;
}

}  // namespace

std::set<std::string> resumable_keys() {
  std::set<std::string> keys;
  for (const ConfigKeyInfo& k : config_keys()) {
    if (k.resume_override) keys.insert(k.key);
  }
  return keys;
}

RunConfig resume_config(const Checkpoint& checkpoint, const RunConfig& wanted,
                        const std::string& source) {
  RunConfig config = parse_config(checkpoint.config_toml, source + " (checkpoint's config)");
  const std::set<std::string> resumable = resumable_keys();
  for (const std::string& key : differing_keys(config, wanted)) {
    if (!resumable.count(key)) {
      throw InputError(key, config_value(wanted, key),
                       fmt::format("differs from the run's checkpoint ({}); only {} may change "
                                   "when a run is resumed ({})",
                                   config_value(config, key), fmt::join(resumable, ", "), source));
    }
    apply_override(config, key + "=" + config_value(wanted, key));
  }
  validate(config, /*check_files=*/false);
  if (config.steps_of(config.run.t_max) < checkpoint.state.step) {
    throw InputError(
        "run.t_max", fmt::format("{}", config.run.t_max),
        fmt::format("is before the checkpoint (t = {})",
                    static_cast<double>(checkpoint.state.step) * config.integration.dt));
  }
  return config;
}

JobResult start_job(const RunConfig& config, const std::string& path, bool overwrite,
                    ProtocolObserver* extra, const StopRequest& stop_requested) {
  RunDirectory::check_new(path, overwrite);
  Protocol protocol(config);  // the initial state: bad input fails here, before any file is written
  RunDirectory dir = RunDirectory::create(path, config, overwrite);
  return execute(protocol, dir, extra, stop_requested);
}

JobResult resume_job(const RunConfig& config, Checkpoint checkpoint, const std::string& path,
                     ProtocolObserver* extra, const StopRequest& stop_requested) {
  const std::uint64_t timeseries_bytes = checkpoint.timeseries_bytes;
  Protocol protocol(config, std::move(checkpoint));
  if (const auto stop = protocol.finished()) {
    // The summary must be that of this checkpoint's step: a run killed between its last
    // checkpoint and its summary (when continued to a raised t_max) still has the summary of its
    // earlier end, and is finished again below, writing its files, without a step.
    auto summary = RunDirectory::read_finished_summary(path);
    if (summary && (!summary->contains("step") || (*summary)["step"] == protocol.step())) {
      nlohmann::json performance = RunDirectory::read_performance(path, *summary);
      return JobResult{*stop, std::move(*summary), std::move(performance), path,
                       /*already_finished=*/true};
    }
  }
  RunDirectory dir = RunDirectory::reopen(path, timeseries_bytes);
  RunDirectory::write_config(path, config);
  return execute(protocol, dir, extra, stop_requested);
}

}  // namespace flowarrest
