#include "run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "exit_status.hpp"
#include "io/config.hpp"
#include "progress.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol.hpp"
#include "run/run_directory.hpp"
#include "run/run_files.hpp"
#include "run/run_job.hpp"
#include "run/timeseries.hpp"
#include "signals.hpp"

namespace flowarrest::app {
namespace {

struct ExecuteOptions {
  bool quiet = false;
  std::uint64_t stop_at_step = 0;  // 0: none
  double wall_limit = 0.0;         // seconds; 0: none
  double progress_interval = 30.0;
};

struct RunOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  bool force = false;
  ExecuteOptions execute;
};

struct ResumeOptions {
  std::string dir;
  std::vector<std::string> sets;
  ExecuteOptions execute;
};

void add_execute_options(CLI::App* command, ExecuteOptions& o) {
  command->add_flag("-q,--quiet", o.quiet, "no progress on stderr and no result line on stdout");
  command->add_option("--stop-at-step", o.stop_at_step,
                      "checkpoint and stop (exit status 75) once the run reaches this step");
  command
      ->add_option("--wall-limit", o.wall_limit,
                   "checkpoint and stop (exit status 75) after this many seconds (batch jobs)")
      ->check(CLI::NonNegativeNumber);
  command
      ->add_option("--progress-interval", o.progress_interval,
                   "seconds between progress lines when stderr is not a terminal")
      ->check(CLI::PositiveNumber);
}

// Runs a job (start_job or resume_job) with a progress display, SIGINT/SIGTERM and the options'
// stops, and reports how it ended.
void execute(const ExecuteOptions& o,
             const std::function<JobResult(ProtocolObserver*, const StopRequest&)>& job) {
  Progress progress(o.quiet, o.progress_interval);
  const auto start = std::chrono::steady_clock::now();
  double t_end = 0.0;
  std::uint64_t step_end = 0;
  const StopRequest stop = [&](const Protocol& protocol) {
    t_end = protocol.time();
    step_end = protocol.step();
    if (received_signal() != 0) return true;
    if (o.stop_at_step > 0 && protocol.step() >= o.stop_at_step) return true;
    return o.wall_limit > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
               o.wall_limit;
  };
  JobResult result;
  {
    SignalGuard guard;
    result = job(&progress, stop);
    progress.finish();
  }
  const nlohmann::json& summary = result.summary;
  const std::string& dir = result.path;
  if (result.reason == StopReason::interrupted) {
    const int signal = received_signal();
    if (!o.quiet) {
      fmt::print(stderr,
                 "flowarrest: {} at step {} (t = {:.6g}); checkpoint written. Continue with: "
                 "flowarrest resume {}\n",
                 signal ? fmt::format("stopped by signal {}", signal) : std::string("stopped"),
                 step_end, t_end, dir);
    }
    throw CLI::RuntimeError(signal ? 128 + signal : exit_stopped);
  }
  if (result.reason == StopReason::failed) {
    fmt::print(stderr,
               "flowarrest: the run failed: {}\n{}/summary.json says so; its files keep the last "
               "good row and checkpoint\n",
               summary["outcome_reason"].get<std::string>(), dir);
    throw CLI::RuntimeError(exit_failed);
  }
  if (result.already_finished) {
    if (!o.quiet) {
      fmt::print("{}: finished before ({} at t = {:.6g}); nothing to do, no file rewritten\n", dir,
                 summary["outcome"].get<std::string>(), summary["t"].get<double>());
    }
    return;
  }
  if (!o.quiet) {
    const auto& a = summary["arrest"];
    std::string what = summary["outcome"].get<std::string>();
    if (!a["t_c"].is_null()) {
      what += fmt::format(" (t_c = {:.6g}, gamma_dot averaged over [{:.6g}, {:.6g}])",
                          a["t_c"].get<double>(), a["crossing_interval"][0].get<double>(),
                          a["crossing_interval"][1].get<double>());
    }
    if (!a["t_stop"].is_null())
      what += fmt::format(", stopped at t_stop = {:.6g}", a["t_stop"].get<double>());
    const auto& perf = result.performance;
    fmt::print("{}: {} at t = {:.6g}; {:.1f} s, {:.1f} ns per particle-step\n", dir, what,
               summary["t"].get<double>(), perf["wall_seconds"].get<double>(),
               perf["ns_per_particle_step"].get<double>());
  }
}

std::string default_out(const std::string& config) {
  return (std::filesystem::path("runs") / std::filesystem::path(config).stem()).string();
}

void run(const RunOptions& o) {
  RunConfig config = read_config_file(o.config);
  for (const std::string& s : o.sets) apply_override(config, s);
  validate(config);
  const std::string out = o.out.empty() ? default_out(o.config) : o.out;
  execute(o.execute, [&](ProtocolObserver* progress, const StopRequest& stop) {
    return start_job(config, out, o.force, progress, stop);
  });
}

void resume(const ResumeOptions& o) {
  const std::string path = RunDirectory::checkpoint_path(o.dir);
  const std::string toml = (std::filesystem::path(o.dir) / "config.toml").string();
  if (!std::filesystem::exists(path)) {
    if (!has_run_marker(o.dir) || !std::filesystem::exists(toml)) {
      throw InputError("resume", o.dir, "holds no checkpoint.bin (not a run directory?)");
    }
    // Killed before its first checkpoint: nothing to go on from, so the run starts again from its
    // config.toml (with the --set changes).
    RunConfig config = read_config_file(toml);
    for (const std::string& s : o.sets) apply_override(config, s, resumable_keys());
    validate(config);
    execute(o.execute, [&](ProtocolObserver* progress, const StopRequest& stop) {
      return start_job(config, o.dir, /*overwrite=*/true, progress, stop);
    });
    return;
  }
  Checkpoint checkpoint = read_checkpoint(path);
  // The run directory's config.toml, as the person may have edited it, with the --set changes:
  // only the resumable keys may differ from the checkpoint's.
  RunConfig wanted = std::filesystem::exists(toml)
                         ? read_config_file(toml)
                         : parse_config(checkpoint.config_toml, path + " (config)");
  const std::set<std::string> resumable = resumable_keys();
  for (const std::string& s : o.sets) apply_override(wanted, s, resumable);
  const RunConfig config = resume_config(checkpoint, wanted, toml);
  execute(o.execute, [&](ProtocolObserver* progress, const StopRequest& stop) {
    return resume_job(config, std::move(checkpoint), o.dir, progress, stop);
  });
}

void print_config(bool markdown) {
  if (markdown) {
    fmt::print("{}", config_keys_markdown());
    return;
  }
  fmt::print("# flowarrest configuration: every key with its default (flowarrest config)\n");
  std::string section;
  for (const ConfigKeyInfo& k : config_keys()) {
    const std::string s = k.key.substr(0, k.key.find('.'));
    if (s != section) {
      fmt::print("\n[{}]\n", s);
      section = s;
    }
    const std::string name = k.key.substr(k.key.find('.') + 1);
    fmt::print("# {} ({})\n", k.description, k.unit);
    if (k.default_value == "(unset)") {
      fmt::print("# {} = [xx, yy, zz, xy, xz, yz]\n", name);
    } else {
      fmt::print("{} = {}\n", name, k.default_value);
    }
  }
}

void print_columns() {
  fmt::print("| column | unit | what |\n| --- | --- | --- |\n");
  for (const TimeSeriesColumn& c : timeseries_column_table()) {
    fmt::print("| `{}` | {} | {} |\n", c.name, c.unit, c.description);
  }
}

}  // namespace

void add_run_commands(CLI::App& app) {
  auto run_options = std::make_shared<RunOptions>();
  CLI::App* r =
      app.add_subcommand("run", "Run the protocol of a config file into an output directory");
  r->add_option("config", run_options->config,
                "the run's config (TOML; `flowarrest config` lists the keys)")
      ->required();  // read_config_file names a missing file as bad input (exit status 2)
  r->add_option("--set", run_options->sets,
                "override a config key: --set contact.mu_s=0.5 (repeatable)")
      ->expected(1)
      ->take_all();
  r->add_option("-o,--out", run_options->out, "output directory (default: runs/<config name>)");
  r->add_flag("--force", run_options->force, "replace an earlier run in the output directory");
  add_execute_options(r, run_options->execute);
  r->callback([run_options] { run(*run_options); });

  auto resume_options = std::make_shared<ResumeOptions>();
  CLI::App* s = app.add_subcommand("resume", "Continue a run from its last checkpoint");
  s->add_option("dir", resume_options->dir, "the run's output directory")->required();
  s->add_option(
       "--set", resume_options->sets,
       "change run.t_max, run.snapshot_interval, run.checkpoint_interval or run.late_fraction")
      ->expected(1)
      ->take_all();
  add_execute_options(s, resume_options->execute);
  s->callback([resume_options] { resume(*resume_options); });

  app.add_subcommand("columns", "Print the time-series columns (the table of docs/run.md)")
      ->callback(print_columns);

  auto markdown = std::make_shared<bool>(false);
  CLI::App* c =
      app.add_subcommand("config", "Print every config key with its default (a config template)");
  c->add_flag("--markdown", *markdown, "as the Markdown table of docs/config.md");
  c->callback([markdown] { print_config(*markdown); });
}

}  // namespace flowarrest::app
