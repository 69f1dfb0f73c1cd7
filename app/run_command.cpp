#include "run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "io/config.hpp"
#include "progress.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol.hpp"
#include "run/run_directory.hpp"

namespace flowarrest::app {
namespace {

// Exit status after a checkpoint and a stop that was asked for (EX_TEMPFAIL: try again).
constexpr int exit_stopped = 75;

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int signal) {
  g_signal = signal;
}

// SIGINT and SIGTERM ask the run to checkpoint and stop; a second one kills (SA_RESETHAND).
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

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

void execute(Protocol& protocol, RunDirectory& dir, const ExecuteOptions& o) {
  Progress progress(o.quiet, o.progress_interval);
  const auto start = std::chrono::steady_clock::now();
  bool asked = false;
  const auto stop = [&] {
    if (g_signal != 0) return true;
    if (o.stop_at_step > 0 && protocol.step() >= o.stop_at_step) return asked = true;
    if (o.wall_limit > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
            o.wall_limit) {
      return asked = true;
    }
    return false;
  };
  StopReason reason;
  {
    SignalGuard guard;
    reason = protocol.run({&dir, &progress}, stop);
    progress.finish();
  }
  const nlohmann::json summary = dir.finish(protocol, reason);
  if (reason == StopReason::interrupted) {
    const int signal = static_cast<int>(g_signal);
    if (!o.quiet) {
      fmt::print(stderr,
                 "flowarrest: {} at step {} (t = {:.6g}); checkpoint written. Continue with: "
                 "flowarrest resume {}\n",
                 signal ? fmt::format("stopped by signal {}", signal) : std::string("stopped"),
                 protocol.step(), protocol.time(), dir.path());
    }
    throw CLI::RuntimeError(signal ? 128 + signal : exit_stopped);
  }
  if (!o.quiet) {
    const auto& a = summary["arrest"];
    std::string what = summary["outcome"].get<std::string>();
    if (!a["t_c"].is_null()) {
      what += fmt::format(" (t_c = {:.6g}, gamma_dot averaged over [{:.6g}, {:.6g}])",
                          a["t_c"].get<double>(), a["crossing_interval"][0].get<double>(),
                          a["crossing_interval"][1].get<double>());
    }
    const auto& perf = summary["performance"];
    fmt::print("{}: {} at t = {:.6g}; {:.1f} s, {:.1f} ns per particle-step\n", dir.path(), what,
               protocol.time(), perf["wall_seconds"].get<double>(),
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
  RunDirectory::check_new(out, o.force);
  Protocol protocol(config);  // the initial state: bad input fails here, before any file is written
  RunDirectory dir = RunDirectory::create(out, config, o.force);
  execute(protocol, dir, o.execute);
}

void resume(const ResumeOptions& o) {
  const std::string path = RunDirectory::checkpoint_path(o.dir);
  if (!std::filesystem::exists(path)) {
    throw InputError("resume", o.dir, "holds no checkpoint.bin (not a run directory?)");
  }
  Checkpoint checkpoint = read_checkpoint(path);
  RunConfig config = parse_config(checkpoint.config_toml, path + " (config)");
  std::set<std::string> resumable;
  for (const ConfigKeyInfo& k : config_keys()) {
    if (k.resume_override) resumable.insert(k.key);
  }
  for (const std::string& s : o.sets) apply_override(config, s, resumable);
  validate(config, /*check_files=*/false);
  if (config.steps_of(config.run.t_max) < checkpoint.state.step) {
    throw InputError(
        "run.t_max", fmt::format("{}", config.run.t_max),
        fmt::format("is before the checkpoint (t = {})",
                    static_cast<double>(checkpoint.state.step) * config.integration.dt));
  }
  RunDirectory dir = RunDirectory::reopen(o.dir, checkpoint.timeseries_bytes);
  Protocol protocol(config, std::move(checkpoint));
  execute(protocol, dir, o.execute);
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

}  // namespace

void add_run_commands(CLI::App& app) {
  auto run_options = std::make_shared<RunOptions>();
  CLI::App* r =
      app.add_subcommand("run", "Run the protocol of a config file into an output directory");
  r->add_option("config", run_options->config,
                "the run's config (TOML; `flowarrest config` lists the keys)")
      ->required()
      ->check(CLI::ExistingFile);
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

  auto markdown = std::make_shared<bool>(false);
  CLI::App* c =
      app.add_subcommand("config", "Print every config key with its default (a config template)");
  c->add_flag("--markdown", *markdown, "as the Markdown table of docs/config.md");
  c->callback([markdown] { print_config(*markdown); });
}

}  // namespace flowarrest::app
