#include "ensemble_command.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/errors.hpp"
#include "exit_status.hpp"
#include "io/atomic_file.hpp"
#include "python_script.hpp"
#include "run/ensemble.hpp"
#include "run/sweep.hpp"
#include "signals.hpp"
#ifdef FLOWARREST_MPI
#include "mpi_queue.hpp"
#endif

namespace flowarrest::app {
namespace {
namespace fs = std::filesystem;

struct EnsembleCommandOptions {
  std::string sweep;
  std::string out;
  std::size_t workers = 0;  // 0: the number of cores (1 per rank under MPI)
  std::string shard;        // "K/M"
  std::size_t limit = 0;    // 0: every run
  bool retry_failed = false;
  bool restart_lost = false;
  bool quiet = false;
  bool dry_run = false;
};

struct StatsOptions {
  std::string dir;
  std::string out;
  bool no_figures = false;
  std::string python;
};

std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  std::size_t k = 0, m = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    k = std::stoul(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("trailing");
    m = std::stoul(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::logic_error&) {
    throw InputError("--shard", text, "must be K/M (this shard K of M, 0 <= K < M), e.g. 3/16");
  }
  if (m == 0 || k >= m) throw InputError("--shard", text, "must have 0 <= K < M");
  return {k, m};
}

void record_sweep(const std::string& sweep, const std::string& dir) {
  std::ifstream in(sweep, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_file_atomically((fs::path(dir) / "sweep.toml").string(),
                        [&](std::ostream& out) { out << text; });
}

// --dry-run: what the ensemble would do with each run, on stdout; nothing is written.
void print_plan(const Sweep& sweep, const std::string& dir, WorkQueue& queue, bool retry_failed,
                bool restart_lost) {
  const std::vector<PlannedRun> plan = plan_ensemble(sweep, dir, queue, retry_failed, restart_lost);
  std::map<PlannedAction, std::size_t> counts;
  for (const PlannedRun& p : plan) {
    ++counts[p.action];
    if (p.action == PlannedAction::done) continue;
    std::string detail;
    if (p.action == PlannedAction::lost || p.action == PlannedAction::restart) {
      detail = fmt::format(" (interrupted at {}, its checkpoint gone)",
                           p.t ? fmt::format("t = {:.6g}", *p.t) : "an unknown t");
    } else if (p.action == PlannedAction::extend || p.action == PlannedAction::resume) {
      detail = fmt::format(" ({} -> {:.6g})",
                           p.t ? fmt::format("t = {:.6g}", *p.t) : "its last checkpoint",
                           p.run->config.run.t_max);
    }
    fmt::print("{:<8} {}{}\n", to_string(p.action), p.run->name, detail);
  }
  fmt::print(
      "flowarrest ensemble --dry-run: {} runs in {}: {} to start, {} to resume, {} to extend to "
      "a raised run.t_max, {} to retry, {} to restart, {} done, {} failed (skipped), {} lost "
      "(skipped), {} claimed by a running worker\n",
      plan.size(), dir, counts[PlannedAction::start], counts[PlannedAction::resume],
      counts[PlannedAction::extend], counts[PlannedAction::retry], counts[PlannedAction::restart],
      counts[PlannedAction::done], counts[PlannedAction::failed], counts[PlannedAction::lost],
      counts[PlannedAction::claimed]);
}

void ensemble(const EnsembleCommandOptions& o) {
  Sweep sweep = read_sweep_file(o.sweep);  // every run's config checked before any runs
  // The first runs only (seeds are outermost: about as many seeds of every group).
  if (o.limit > 0 && o.limit < sweep.runs.size()) sweep.runs.resize(o.limit);
  const std::string dir =
      o.out.empty() ? (fs::path("runs") / fs::path(o.sweep).stem()).string() : o.out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError("--out", dir, "exists and is not a directory");
  }
  if (o.dry_run) {
    const auto [k, m] =
        o.shard.empty() ? std::pair<std::size_t, std::size_t>{0, 1} : parse_shard(o.shard);
    StridedQueue queue(sweep.runs.size(), k, m);
    print_plan(sweep, dir, queue, o.retry_failed, o.restart_lost);
    return;
  }
  fs::create_directories(dir);

  SignalGuard guard;
  const auto stop = [] { return received_signal() != 0; };
  std::mutex print;
  std::string prefix;
  const EnsembleLog log = [&](const std::string& line) {
    if (o.quiet) return;
    std::lock_guard<std::mutex> lock(print);
    fmt::print(stderr, "{}{}\n", prefix, line);
  };
  EnsembleOptions options;
  options.retry_failed = o.retry_failed;
  options.restart_lost = o.restart_lost;
  EnsembleTally tally;

#ifdef FLOWARREST_MPI
  if (launched_by_mpi()) {
    if (!o.shard.empty()) throw InputError("--shard", o.shard, "is for job arrays, not mpirun");
    int argc = 0;
    char** argv = nullptr;
    MpiSession mpi(argc, argv);
    if (mpi.rank() == 0) record_sweep(o.sweep, dir);
    prefix = fmt::format("[rank {}] ", mpi.rank());
    options.workers = o.workers > 0 ? o.workers : 1;
    MpiQueue queue(mpi, sweep.runs.size(), stop);
    try {
      tally = run_ensemble(sweep, dir, queue, options, stop, log);
    } catch (...) {
      queue.finish();
      throw;
    }
    queue.finish();
    if (mpi.rank() == 0) write_ensemble_csv(sweep, dir);
  } else
#endif
  {
    const auto [k, m] =
        o.shard.empty() ? std::pair<std::size_t, std::size_t>{0, 1} : parse_shard(o.shard);
    record_sweep(o.sweep, dir);
    options.workers =
        o.workers > 0 ? o.workers : std::max<std::size_t>(1, std::thread::hardware_concurrency());
    StridedQueue queue(sweep.runs.size(), k, m);
    if (!o.quiet) {
      fmt::print(stderr, "flowarrest ensemble: {} runs in {}{}, {} workers\n", sweep.runs.size(),
                 dir, o.shard.empty() ? "" : fmt::format(" (shard {}/{})", k, m), options.workers);
    }
    tally = run_ensemble(sweep, dir, queue, options, stop, log);
  }
  if (!o.quiet) {
    fmt::print(stderr,
               "{}flowarrest ensemble: {} runs ended here, {} failed, {} stopped, {} skipped "
               "(done before or claimed elsewhere), {} lost (interrupted, their checkpoint "
               "gone: --restart-lost starts them afresh); {}\n",
               prefix, tally.finished, tally.failed, tally.interrupted, tally.skipped, tally.lost,
               (fs::path(dir) / "ensemble.csv").string());
  }
  if (tally.interrupted > 0 || received_signal() != 0) {
    const int signal = received_signal();
    throw CLI::RuntimeError(signal ? 128 + signal : exit_stopped);
  }
  if (tally.failed > 0 || tally.lost > 0) throw CLI::RuntimeError(exit_failed_runs);
}

void stats(const StatsOptions& o) {
  if (!fs::exists(fs::path(o.dir) / "ensemble.csv")) {
    throw InputError("stats", o.dir, "holds no ensemble.csv (not an ensemble directory?)");
  }
  std::vector<std::string> args = {o.dir};
  if (!o.out.empty()) args.insert(args.end(), {"--out", o.out});
  if (o.no_figures) args.push_back("--no-figures");
  const int status =
      run_python_script("ensemble_stats.py", "FLOWARREST_STATS_SCRIPT", args, o.python);
  if (status != 0) throw CLI::RuntimeError(status);
}

}  // namespace

void add_ensemble_commands(CLI::App& app) {
  auto e = std::make_shared<EnsembleCommandOptions>();
  CLI::App* c = app.add_subcommand(
      "ensemble", "Run every run of a sweep (docs/ensemble.md); started again, it goes on");
  c->add_option("sweep", e->sweep, "the sweep (TOML: base, [seeds], [set], [vary])")->required();
  c->add_option("-o,--out", e->out, "ensemble directory (default: runs/<sweep name>)");
  c->add_option("-j,--jobs", e->workers,
                "runs at a time in this process (default: the number of cores; 1 per MPI rank)");
  c->add_option("--shard", e->shard, "only runs K, K + M, K + 2M, ... of the sweep (job arrays)");
  c->add_option(
      "--limit", e->limit,
      "only the first N runs of the sweep this time (the sweep's order: seeds outermost)");
  c->add_flag("--retry-failed", e->retry_failed, "run again the runs that failed before");
  c->add_flag("--restart-lost", e->restart_lost,
              "start afresh the runs that were interrupted and whose checkpoint is gone (by "
              "default they are skipped: a new draw in place of a run known to have lasted that "
              "long biases an ensemble)");
  c->add_flag("-q,--quiet", e->quiet, "no progress lines on stderr");
  c->add_flag("--dry-run", e->dry_run,
              "list what would be done with each run (start, resume, extend to a raised "
              "run.t_max, retry, restart; done, failed, lost and claimed runs are skipped) and "
              "exit, writing nothing");
  c->callback([e] { ensemble(*e); });

  auto s = std::make_shared<StatsOptions>();
  CLI::App* t = app.add_subcommand(
      "stats", "Statistics and figures of an ensemble: stats.json, stats.md, stats.csv, PNGs");
  t->add_option("dir", s->dir, "the ensemble directory")->required();
  t->add_option("--out", s->out, "where to write them (default: the ensemble directory)");
  t->add_flag("--no-figures", s->no_figures, "statistics only");
  t->add_option("--python", s->python, "python interpreter (default: /usr/bin/python3)");
  t->callback([s] { stats(*s); });
}

}  // namespace flowarrest::app
