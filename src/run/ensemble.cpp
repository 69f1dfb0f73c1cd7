#include "run/ensemble.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "run/checkpoint.hpp"
#include "run/run_directory.hpp"
#include "run/run_files.hpp"
#include "run/run_job.hpp"

namespace flowarrest {
namespace fs = std::filesystem;
namespace {

// An exclusive flock on a file, held while the object lives (and released by the kernel if the
// process dies).
class FileLock {
 public:
  // Blocks until the lock is held, or (try_only) returns an object that holds nothing.
  FileLock(const std::string& path, bool try_only) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::system_error(errno, std::generic_category(), "cannot open lock file " + path);
    }
    if (::flock(fd_, LOCK_EX | (try_only ? LOCK_NB : 0)) != 0) {
      const int error = errno;
      ::close(fd_);
      fd_ = -1;
      if (!(try_only && error == EWOULDBLOCK)) {
        throw std::system_error(error, std::generic_category(), "cannot lock " + path);
      }
    }
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// Whether a worker holds the lock file at `path` now (without creating the file).
bool held_by_someone(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;  // never claimed
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // releases the lock if this call took it
  return held;
}

std::string claim_path(const std::string& dir, const RunSpec& run) {
  std::string flat = run.name;
  for (char& c : flat) {
    if (c == '/') c = '+';
  }
  return file_in(file_in(dir, ".claims"), flat + ".lock");
}

// lost: interrupted (its summary says so, written with its checkpoint), the checkpoint gone since.
enum class RunState { pending, started, lost, finished, failed };

struct RunRecord {
  RunState state = RunState::pending;
  nlohmann::json summary;      // of a finished or started run, when readable
  nlohmann::json performance;  // its cost (performance.json), when readable
  std::string error;           // of a failed run
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

RunRecord inspect(const std::string& path) {
  RunRecord r;
  std::error_code ec;
  if (fs::exists(file_in(path, "error.txt"), ec)) {
    r.state = RunState::failed;
    r.error = read_text(file_in(path, "error.txt"));
    return r;
  }
  const std::string summary = file_in(path, "summary.json");
  if (fs::exists(summary, ec)) {
    try {
      r.summary = nlohmann::json::parse(read_text(summary));
      const std::string status = r.summary.value("status", "");
      if (status == "finished") r.state = RunState::finished;
      if (status == "failed") {  // a health check stopped it
        r.state = RunState::failed;
        r.error = r.summary.value("outcome_reason", "");
      }
    } catch (const nlohmann::json::exception&) {
      r.summary = nullptr;  // a summary is written atomically: unreadable means foreign
    }
    r.performance = RunDirectory::read_performance(path, r.summary);
  }
  if (r.state == RunState::pending && fs::exists(RunDirectory::checkpoint_path(path), ec)) {
    r.state = RunState::started;
  } else if (r.state == RunState::pending && r.summary.is_object() &&
             r.summary.value("status", "") == "interrupted") {
    r.state = RunState::lost;
  }
  return r;
}

// A finished run that stopped at an earlier run.t_max than the sweep's (raised since), with the
// checkpoint of its last step: an ensemble started again continues it to the sweep's t_max. Until
// then its results are those of a run censored at its t_end. Without its checkpoint it stays as
// it is (starting it again would throw away what it has).
bool stopped_short(const RunRecord& r, const std::string& path, const RunConfig& config) {
  if (r.state != RunState::finished || r.summary.value("stop_reason", "") != "t_max") return false;
  const nlohmann::json& step = r.summary.contains("step") ? r.summary["step"] : nlohmann::json();
  std::error_code ec;
  return step.is_number_unsigned() &&
         step.get<std::uint64_t>() < config.steps_of(config.run.t_max) &&
         fs::exists(RunDirectory::checkpoint_path(path), ec);
}

const char* state_name(RunState s) {
  switch (s) {
    case RunState::pending:
      return "pending";
    case RunState::started:
    case RunState::lost:
      return "interrupted";
    case RunState::finished:
      return "finished";
    case RunState::failed:
      return "failed";
  }
  return "unknown";
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::string csv_number(const nlohmann::json& j) {
  if (!j.is_number()) return "";
  return fmt::format("{:.10g}", j.get<double>());
}

const nlohmann::json& at(const nlohmann::json& j, std::initializer_list<const char*> path) {
  static const nlohmann::json null;
  const nlohmann::json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return null;
    p = &(*p)[k];
  }
  return *p;
}

// The state columns: at arrest, or the late-time means of a run that did not arrest.
const char* const state_columns[] = {"phi", "z",          "z_nr",   "mu",     "a_c",   "a_n",
                                     "a_t", "a_star_sum", "coax_c", "coax_n", "coax_t"};

std::vector<std::string> row_of(const RunSpec& run, const RunRecord& r) {
  const nlohmann::json& s = r.summary;
  const RunConfig& rc = run.config;
  std::vector<std::string> row = {
      run.name,
      std::to_string(run.index),
      run.group,
      std::to_string(run.seed),
      std::to_string(rc.system.n),
      fmt::format("{}", rc.contact.mu_s),
      fmt::format("{}", rc.stress.tau_ratio),
      fmt::format("{}", rc.stress.p_a),
      fmt::format("{}", rc.cell.shear_drag),
      fmt::format("{}", rc.cell.volumetric_drag),
      rc.arrest.criterion,
      state_name(r.state),
  };
  if (r.state == RunState::failed) {
    row.push_back("failed");
  } else {
    row.push_back(r.state == RunState::finished ? at(s, {"outcome"}).get<std::string>() : "");
  }
  // A data file or checkpoint brings its own particle count: the run's, once known.
  if (at(s, {"particles"}).is_number())
    row[4] = std::to_string(at(s, {"particles"}).get<std::uint64_t>());
  const bool finished = r.state == RunState::finished;
  const nlohmann::json none;
  row.push_back(csv_number(finished ? at(s, {"arrest", "t_c"}) : none));
  row.push_back(csv_number(finished ? at(s, {"arrest", "t_arrest"}) : none));
  row.push_back(csv_number(finished ? at(s, {"arrest", "t_stop"}) : none));
  row.push_back(fmt::format("{}", rc.run.t_max));
  row.push_back(csv_number(at(s, {"t"})));
  const nlohmann::json& arrest_state = at(s, {"state_at_arrest"});
  const bool at_arrest = finished && arrest_state.is_object();
  const nlohmann::json& values = at_arrest ? arrest_state : at(s, {"late_time_means"});
  row.push_back(finished ? (at_arrest ? "arrest" : "late") : "");
  for (const char* k : state_columns) row.push_back(csv_number(finished ? at(values, {k}) : none));
  row.push_back(csv_number(at(r.performance, {"wall_seconds"})));
  row.push_back(csv_number(at(r.performance, {"ns_per_particle_step"})));
  std::string error = r.error;
  while (!error.empty() && (error.back() == '\n' || error.back() == '\r')) error.pop_back();
  row.push_back(error);
  return row;
}

void write_error(const std::string& path, const std::string& what) {
  std::error_code ec;
  fs::create_directories(path, ec);
  write_file_atomically(file_in(path, "error.txt"),
                        [&](std::ostream& out) { out << what << "\n"; });
}

}  // namespace

StridedQueue::StridedQueue(std::size_t size, std::size_t shard, std::size_t shards)
    : size_(size), shard_(shard), shards_(shards) {
  if (shards == 0 || shard >= shards) {
    throw InputError("--shard", fmt::format("{}/{}", shard, shards), "must be K/M with 0 <= K < M");
  }
}

std::optional<std::size_t> StridedQueue::next() {
  const std::size_t k = drawn_.fetch_add(1);
  const std::size_t index = shard_ + k * shards_;
  if (index >= size_) return std::nullopt;
  return index;
}

const char* to_string(PlannedAction action) {
  switch (action) {
    case PlannedAction::start:
      return "start";
    case PlannedAction::resume:
      return "resume";
    case PlannedAction::extend:
      return "extend";
    case PlannedAction::retry:
      return "retry";
    case PlannedAction::lost:
      return "lost";
    case PlannedAction::restart:
      return "restart";
    case PlannedAction::done:
      return "done";
    case PlannedAction::failed:
      return "failed";
    case PlannedAction::claimed:
      return "claimed";
  }
  return "unknown";
}

std::vector<PlannedRun> plan_ensemble(const Sweep& sweep, const std::string& dir, WorkQueue& queue,
                                      bool retry_failed, bool restart_lost) {
  std::vector<PlannedRun> plan;
  while (const auto index = queue.next()) {
    const RunSpec& run = sweep.runs.at(*index);
    const std::string path = file_in(dir, run.name);
    const RunRecord r = inspect(path);
    PlannedRun p{&run, PlannedAction::start, std::nullopt};
    const nlohmann::json& t = at(r.summary, {"t"});
    const std::string status = r.summary.is_object() ? r.summary.value("status", "") : "";
    if (t.is_number() && (status == "interrupted" || status == "finished")) p.t = t.get<double>();
    if (held_by_someone(claim_path(dir, run))) {
      p.action = PlannedAction::claimed;
    } else if (r.state == RunState::failed) {
      p.action = retry_failed ? PlannedAction::retry : PlannedAction::failed;
    } else if (r.state == RunState::finished) {
      p.action = stopped_short(r, path, run.config) ? PlannedAction::extend : PlannedAction::done;
    } else if (r.state == RunState::started) {
      p.action = PlannedAction::resume;
    } else if (r.state == RunState::lost) {
      p.action = restart_lost ? PlannedAction::restart : PlannedAction::lost;
    }
    plan.push_back(p);
  }
  return plan;
}

const std::vector<std::string>& ensemble_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = {
        "run",       "index",     "group",   "seed",       "n",
        "mu_s",      "tau_ratio", "p_a",     "shear_drag", "volumetric_drag",
        "criterion", "status",    "outcome", "t_c",        "t_arrest",
        "t_stop",    "t_max",     "t_end",   "values_at"};
    for (const char* k : state_columns) c.push_back(k);
    for (const char* k : {"wall_seconds", "ns_per_particle_step", "error"}) c.push_back(k);
    return c;
  }();
  return columns;
}

EnsembleCounts write_ensemble_csv(const Sweep& sweep, const std::string& dir) {
  FileLock lock(file_in(dir, ".ensemble.lock"), /*try_only=*/false);
  EnsembleCounts counts;
  std::string text;
  for (const std::string& c : ensemble_columns()) text += (text.empty() ? "" : ",") + c;
  text += "\n";
  for (const RunSpec& run : sweep.runs) {
    const std::string path = file_in(dir, run.name);
    const RunRecord record = inspect(path);
    ++(stopped_short(record, path, run.config) ? counts.remaining
       : record.state == RunState::finished    ? counts.finished
       : record.state == RunState::failed      ? counts.failed
       : record.state == RunState::lost        ? counts.lost
                                               : counts.remaining);
    const std::vector<std::string> row = row_of(run, record);
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k > 0) text += ',';
      text += csv_field(row[k]);
    }
    text += "\n";
  }
  write_file_atomically(file_in(dir, "ensemble.csv"), [&](std::ostream& out) { out << text; });
  return counts;
}

EnsembleTally run_ensemble(const Sweep& sweep, const std::string& dir, WorkQueue& queue,
                           const EnsembleOptions& options,
                           const std::function<bool()>& stop_requested, const EnsembleLog& log) {
  fs::create_directories(file_in(dir, ".claims"));
  write_ensemble_csv(sweep, dir);
  EnsembleTally tally;
  std::mutex mutex;  // guards tally, the log and the timing below
  const auto started = std::chrono::steady_clock::now();
  std::size_t done_here = 0;
  std::size_t running = 0;  // runs in flight in this process

  const StopRequest stop_run = [&](const Protocol&) { return stop_requested && stop_requested(); };
  const auto process = [&](const RunSpec& run) {
    const std::string path = file_in(dir, run.name);
    RunRecord before = inspect(path);
    const auto skip = [&] {
      std::lock_guard<std::mutex> guard(mutex);
      ++tally.skipped;
    };
    // A lost run is not started afresh unless asked: its first part is gone, and in an ensemble
    // a new draw in place of a run known to have lasted that long would bias the statistics.
    const auto lost = [&](const RunRecord& r) {
      if (r.state != RunState::lost || options.restart_lost) return false;
      std::lock_guard<std::mutex> guard(mutex);
      ++tally.lost;
      if (log) {
        log(
            fmt::format("{}: lost (interrupted at t = {}, its checkpoint gone): skipped; "
                        "--restart-lost starts it afresh",
                        run.name, at(r.summary, {"t"}).dump()));
      }
      return true;
    };
    const auto done = [&](const RunRecord& r) {
      return (r.state == RunState::finished && !stopped_short(r, path, run.config)) ||
             (r.state == RunState::failed && !options.retry_failed);
    };
    if (done(before)) return skip();
    FileLock claim(claim_path(dir, run), /*try_only=*/true);
    if (!claim.held()) return skip();  // another worker is running it
    before = inspect(path);            // it may have ended while we were looking
    if (done(before)) return skip();
    if (lost(before)) return;
    std::error_code ec;
    if (before.state == RunState::failed) fs::remove(file_in(path, "error.txt"), ec);

    {
      std::lock_guard<std::mutex> guard(mutex);
      ++running;
    }
    // A finished run to be continued to a raised t_max that cannot be (its checkpoint unreadable,
    // or the sweep now differs from it in a key that cannot change on resume) keeps its results:
    // no error.txt, which would hide them; the failure is reported, and tried again next time.
    const bool extending = stopped_short(before, path, run.config);
    std::string line;
    bool failed = false, interrupted = false;
    try {
      JobResult result;
      if (fs::exists(RunDirectory::checkpoint_path(path), ec)) {
        Checkpoint cp = read_checkpoint(RunDirectory::checkpoint_path(path));
        const RunConfig config = resume_config(cp, run.config, sweep.source);
        result = resume_job(config, std::move(cp), path, nullptr, stop_run);
      } else {
        // Absent, or killed before its first checkpoint (nothing of value there to keep), or lost
        // and --restart-lost asked: from the initial state.
        result = start_job(run.config, path, /*overwrite=*/true, nullptr, stop_run);
      }
      interrupted = result.reason == StopReason::interrupted;
      const nlohmann::json& s = result.summary;
      line = fmt::format("{}: {}", run.name,
                         interrupted ? std::string("stopped, checkpointed")
                                     : at(s, {"outcome"}).get<std::string>());
      for (const char* k : {"t_c", "t_stop"}) {
        if (at(s, {"arrest", k}).is_number()) {
          line += fmt::format(" {} = {:.6g}", k, at(s, {"arrest", k}).get<double>());
        }
      }
      line += fmt::format(" at t = {:.6g}, {:.0f} s", at(s, {"t"}).get<double>(),
                          at(result.performance, {"wall_seconds"}).get<double>());
    } catch (const std::exception& e) {
      failed = true;
      if (extending) {
        line = fmt::format("{}: cannot be continued to t_max = {} (its results stay): {}", run.name,
                           run.config.run.t_max, e.what());
      } else {
        write_error(path, e.what());
        line = fmt::format("{}: failed: {}", run.name, e.what());
      }
    }
    const EnsembleCounts counts = write_ensemble_csv(sweep, dir);

    std::lock_guard<std::mutex> guard(mutex);
    --running;
    if (failed) {
      ++tally.failed;
    } else if (interrupted) {
      ++tally.interrupted;
    } else {
      ++tally.finished;
    }
    ++done_here;
    if (log) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      // At this process's pace (other processes on the directory make it shorter).
      const double eta =
          elapsed / static_cast<double>(done_here) * static_cast<double>(counts.remaining);
      log(fmt::format(
          "[{}/{} done, {} running here, {} failed, {} lost, {} to go, ETA {:.0f} s] {}",
          counts.finished, sweep.runs.size(), running, counts.failed, counts.lost, counts.remaining,
          eta, line));
    }
  };

  // A run's own errors are recorded in its directory; an error of the ensemble itself (its
  // directory unwritable, say) stops every worker after its current run and is rethrown here.
  std::exception_ptr error;
  const auto work = [&] {
    try {
      while (!(stop_requested && stop_requested())) {
        {
          std::lock_guard<std::mutex> guard(mutex);
          if (error) return;
        }
        const auto index = queue.next();
        if (!index) break;
        process(sweep.runs.at(*index));
      }
    } catch (...) {
      std::lock_guard<std::mutex> guard(mutex);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t k = 1; k < options.workers; ++k) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return tally;
}

}  // namespace flowarrest
