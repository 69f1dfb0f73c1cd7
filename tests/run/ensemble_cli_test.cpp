// `flowarrest ensemble`: the same ensemble.csv rows (but for the wall-clock columns) from 1 worker,
// 2 workers, two shards and `mpirun -n 2`; a SIGKILL mid-way and a second start lose, repeat and
// restart no run; a raised t_max continues the runs that stopped at the old one; a failing run
// is recorded and does not stop the others; `flowarrest stats` reads the result.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

int run(const std::string& args, const std::string& log) {
  const std::string command = args + " >'" + log + "' 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::string exe() {
  return FLOWARREST_EXE;
}

// RFC 4180 rows.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  const std::string text = test::file_bytes(path);
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
    } else if (c == '\n') {
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
    } else {
      field += c;
    }
  }
  return rows;
}

// The rows without the columns that measure the machine (wall time, speed).
std::vector<std::vector<std::string>> results(const std::string& path) {
  auto rows = read_csv(path);
  if (rows.empty()) return rows;
  std::vector<std::size_t> drop;
  for (std::size_t k = 0; k < rows[0].size(); ++k) {
    if (rows[0][k] == "wall_seconds" || rows[0][k] == "ns_per_particle_step") drop.push_back(k);
  }
  for (auto& r : rows) {
    for (auto it = drop.rbegin(); it != drop.rend(); ++it)
      r.erase(r.begin() + static_cast<long>(*it));
  }
  return rows;
}

std::size_t column(const std::vector<std::vector<std::string>>& rows, const std::string& name) {
  for (std::size_t k = 0; k < rows[0].size(); ++k) {
    if (rows[0][k] == name) return k;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// Six tiny runs: two stress ratios, three seeds.
void write_sweep(const test::ScratchDir& dir, const std::string& t_max = "100.0",
                 const std::string& extra = "") {
  test::write_text(dir / "base.toml",
                   "[system]\nn = 60\n[run]\noutput_interval = 1.0\ncheckpoint_interval = 20.0\n"
                   "[arrest]\nwindow = 40.0\n");
  test::write_text(dir / "sweep.toml",
                   "base = \"base.toml\"\n[seeds]\nfirst = 1\ncount = 3\n"
                   "[set]\n\"run.t_max\" = " +
                       t_max + "\n" + extra + "[vary]\n\"stress.tau_ratio\" = [0.1, 0.5]\n");
}

TEST(Ensemble, WorkersShardsAndMpiGiveTheSameRows) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  write_sweep(dir);
  const std::string sweep = dir / "sweep.toml";
  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "one" + " -j 1", dir / "one.log"),
            0)
      << test::file_bytes(dir / "one.log");
  const auto reference = results(dir / "one/ensemble.csv");
  ASSERT_EQ(reference.size(), 7u);
  const std::size_t status = column(reference, "status");
  for (std::size_t k = 1; k < reference.size(); ++k) EXPECT_EQ(reference[k][status], "finished");

  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "two" + " -j 2", dir / "two.log"),
            0)
      << test::file_bytes(dir / "two.log");
  EXPECT_EQ(results(dir / "two/ensemble.csv"), reference);

  for (const char* shard : {"0/2", "1/2"}) {
    ASSERT_EQ(
        run(exe() + " ensemble " + sweep + " --out " + dir / "shards" + " -j 1 --shard " + shard,
            dir / "shard.log"),
        0)
        << test::file_bytes(dir / "shard.log");
  }
  EXPECT_EQ(results(dir / "shards/ensemble.csv"), reference);

  const int mpi = run("mpirun -n 2 --oversubscribe --allow-run-as-root " + exe() + " ensemble " +
                          sweep + " --out " + dir / "mpi",
                      dir / "mpi.log");
  ASSERT_EQ(mpi, 0) << "mpirun (Debian's openmpi-bin) must be installed\n"
                    << test::file_bytes(dir / "mpi.log");
  EXPECT_EQ(results(dir / "mpi/ensemble.csv"), reference);
  // Both ranks took runs from the queue.
  const std::string log = test::file_bytes(dir / "mpi.log");
  EXPECT_NE(log.find("[rank 0] ["), std::string::npos) << log;
  EXPECT_NE(log.find("[rank 1] ["), std::string::npos) << log;

  // The time series of a run is the run's, whoever ran it.
  EXPECT_EQ(test::file_bytes(dir / "one/tau_ratio=0.5/seed=0002/timeseries.csv"),
            test::file_bytes(dir / "mpi/tau_ratio=0.5/seed=0002/timeseries.csv"));
}

// Runs the sweep's ensemble into `out` (-j 2 -q), sends it `signal` after `delay` and returns
// its wait status (-1 if it could not be started).
int signal_ensemble(const std::string& sweep, const std::string& out, int signal,
                    std::chrono::steady_clock::duration delay) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    execl(FLOWARREST_EXE, FLOWARREST_EXE, "ensemble", sweep.c_str(), "--out", out.c_str(), "-j",
          "2", "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(delay);
  kill(pid, signal);
  int raw = 0;
  waitpid(pid, &raw, 0);
  return raw;
}

TEST(Ensemble, KilledAndStartedAgainLosesRepeatsAndRestartsNothing) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  write_sweep(dir, "2000.0");
  const std::string sweep = dir / "sweep.toml";
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(
      run(exe() + " ensemble " + sweep + " --out " + dir / "whole" + " -j 2 -q", dir / "whole.log"),
      0);
  const auto whole = std::chrono::steady_clock::now() - started;
  // Kill the second ensemble at a moment inside its runs (in its second round of runs, whatever
  // the machine's speed), then start it again.
  const int raw = signal_ensemble(sweep, dir / "killed", SIGKILL, whole / 2);
  ASSERT_TRUE(raw != -1 && WIFSIGNALED(raw))
      << "the ensemble ended before the kill: make its runs longer";
  const auto partial = results(dir / "killed/ensemble.csv");
  std::size_t finished_before = 0;
  for (std::size_t k = 1; k < partial.size(); ++k) {
    finished_before += partial[k][column(partial, "status")] == "finished";
  }
  EXPECT_LT(finished_before, 6u);

  ASSERT_EQ(
      run(exe() + " ensemble " + sweep + " --out " + dir / "killed" + " -j 2", dir / "again.log"),
      0)
      << test::file_bytes(dir / "again.log");
  EXPECT_EQ(results(dir / "killed/ensemble.csv"), results(dir / "whole/ensemble.csv"));
  // Every run's files are the uninterrupted run's, byte for byte, and a run with a checkpoint at
  // the kill went on from it (two invocations) rather than from scratch.
  std::size_t resumed = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "whole")) {
    if (entry.path().filename() != "timeseries.csv") continue;
    const fs::path rel = fs::relative(entry.path().parent_path(), dir / "whole");
    EXPECT_EQ(test::file_bytes(entry.path().string()),
              test::file_bytes((dir.path() / "killed" / rel / "timeseries.csv").string()))
        << rel;
    const auto performance = nlohmann::json::parse(
        test::file_bytes((dir.path() / "killed" / rel / "performance.json").string()));
    resumed += performance["invocations"].get<int>() > 1;
  }
  EXPECT_GE(resumed, 1u);
}

// A run stopped by SIGTERM (checkpointed, its summary "interrupted") whose checkpoint is gone
// since is "lost": the next start skips it, says so and exits with 1, and only --restart-lost
// starts it afresh (it is then the same run as in an uninterrupted ensemble).
TEST(Ensemble, AnInterruptedRunWhoseCheckpointIsGoneIsSkippedUnlessRestarted) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  write_sweep(dir, "1000.0");  // half the kill test's: under ASan it is minutes
  const std::string sweep = dir / "sweep.toml";
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(
      run(exe() + " ensemble " + sweep + " --out " + dir / "whole" + " -j 2 -q", dir / "whole.log"),
      0);
  const auto whole = std::chrono::steady_clock::now() - started;
  const int raw = signal_ensemble(sweep, dir / "stopped", SIGTERM, whole / 2);
  ASSERT_TRUE(raw != -1 && WIFEXITED(raw) && WEXITSTATUS(raw) != 0)
      << "the ensemble ended before the stop";
  const auto rows = results(dir / "stopped/ensemble.csv");
  std::string lost;
  for (std::size_t k = 1; k < rows.size() && lost.empty(); ++k) {
    if (rows[k][column(rows, "status")] == "interrupted") lost = rows[k][column(rows, "run")];
  }
  ASSERT_FALSE(lost.empty()) << "no run was stopped part-way: make the runs longer";
  const fs::path lost_dir = dir.path() / "stopped" / lost;
  ASSERT_TRUE(fs::remove(lost_dir / "checkpoint.bin"));
  const std::string summary = test::file_bytes((lost_dir / "summary.json").string());

  ASSERT_EQ(
      run(exe() + " ensemble " + sweep + " --out " + dir / "stopped --dry-run", dir / "d.log"), 0);
  const std::string plan = test::file_bytes(dir / "d.log");
  EXPECT_NE(plan.find("lost     " + lost + " (interrupted at t = "), std::string::npos) << plan;
  EXPECT_NE(plan.find(", 1 lost (skipped)"), std::string::npos) << plan;

  EXPECT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "stopped -j 2", dir / "a.log"), 1);
  EXPECT_NE(test::file_bytes(dir / "a.log").find(lost + ": lost (interrupted at t = "),
            std::string::npos)
      << test::file_bytes(dir / "a.log");
  // The progress lines count it apart from the runs still to go.
  EXPECT_NE(test::file_bytes(dir / "a.log").find(" 1 lost, 0 to go,"), std::string::npos)
      << test::file_bytes(dir / "a.log");
  EXPECT_EQ(test::file_bytes((lost_dir / "summary.json").string()), summary);
  const auto after = results(dir / "stopped/ensemble.csv");
  const auto reference = results(dir / "whole/ensemble.csv");
  for (std::size_t k = 1; k < after.size(); ++k) {
    const bool is_lost = after[k][column(after, "run")] == lost;
    EXPECT_EQ(after[k][column(after, "status")], is_lost ? "interrupted" : "finished");
    if (!is_lost) {
      EXPECT_EQ(after[k], reference[k]);
    }
  }

  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "stopped --restart-lost -q",
                dir / "r.log"),
            0)
      << test::file_bytes(dir / "r.log");
  EXPECT_EQ(results(dir / "stopped/ensemble.csv"), reference);
  EXPECT_EQ(test::file_bytes((lost_dir / "timeseries.csv").string()),
            test::file_bytes((dir.path() / "whole" / lost / "timeseries.csv").string()));
}

// Two ensembles started on one directory at once (by mistake): the claims let each run be run
// once, by one of them, and the directory ends as one ensemble would leave it.
TEST(Ensemble, TwoEnsemblesOnOneDirectoryRunEachRunOnce) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  write_sweep(dir, "400.0");
  const std::string sweep = dir / "sweep.toml";
  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "one -j 1 -q", dir / "one.log"),
            0);
  const std::string twice = exe() + " ensemble " + sweep + " --out " + dir / "both" + " -j 1";
  ASSERT_EQ(run("(" + twice + " 2>'" + dir / "a.log" + "' & " + twice + " 2>'" + dir / "b.log" +
                    "' & wait)",
                dir / "both.log"),
            0);
  EXPECT_EQ(results(dir / "both/ensemble.csv"), results(dir / "one/ensemble.csv"));
  // Each run ended in exactly one of the two processes, in one invocation.
  std::size_t ended = 0;
  for (const char* log : {"a.log", "b.log"}) {
    const std::string text = test::file_bytes(dir / log);
    for (std::size_t at = text.find(": flowing"); at != std::string::npos;
         at = text.find(": flowing", at + 1)) {
      ++ended;
    }
    for (std::size_t at = text.find(": undecided"); at != std::string::npos;
         at = text.find(": undecided", at + 1)) {
      ++ended;
    }
    for (std::size_t at = text.find(": arrested"); at != std::string::npos;
         at = text.find(": arrested", at + 1)) {
      ++ended;
    }
  }
  EXPECT_EQ(ended, 6u) << test::file_bytes(dir / "a.log") << test::file_bytes(dir / "b.log");
  std::size_t costs = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "both")) {
    if (entry.path().filename() != "performance.json") continue;
    const auto performance = nlohmann::json::parse(test::file_bytes(entry.path().string()));
    EXPECT_EQ(performance["invocations"].get<int>(), 1) << entry.path();
    ++costs;
  }
  EXPECT_EQ(costs, 6u);
}

// The sweep run to t_max = 300 in DIR/long (the reference) and to 150 in DIR/OUT, then set to 300
// again: the rows of DIR/OUT before it is continued.
std::vector<std::vector<std::string>> run_long_and_short(const test::ScratchDir& dir,
                                                         const std::string& out) {
  const std::string sweep = dir / "sweep.toml";
  write_sweep(dir, "300.0");
  EXPECT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "long -j 2 -q", dir / "l.log"), 0);
  write_sweep(dir, "150.0");
  EXPECT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / out + " -j 2 -q", dir / "s.log"),
            0);
  write_sweep(dir, "300.0");
  return results(dir / (out + "/ensemble.csv"));
}

// The sweep's run.t_max raised after its runs finished: started again, the ensemble continues
// the runs that stopped at the old t_max from their last checkpoints, and ends as an ensemble run
// to the new t_max from the start would; runs that stopped at arrest, and a run whose checkpoint
// is gone, stay as they were.
TEST(Ensemble, ARaisedTMaxContinuesTheRunsThatStoppedAtTheOldOne) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  const std::string sweep = dir / "sweep.toml";
  const auto before = run_long_and_short(dir, "raised");
  const std::size_t t_end = column(before, "t_end");
  const std::size_t name = column(before, "run");
  std::vector<std::string> short_runs;
  for (std::size_t k = 1; k < before.size(); ++k) {
    if (before[k][t_end] == "150") short_runs.push_back(before[k][name]);
  }
  ASSERT_GE(short_runs.size(), 3u) << "make more runs last to t_max";
  // One of them loses its checkpoint (to save space, say).
  const std::string kept = short_runs.back();
  fs::remove(dir.path() / "raised" / kept / "checkpoint.bin");

  // --dry-run says so, and writes nothing; a run whose claim a worker holds (here: this test) is
  // listed as claimed.
  const std::string csv_before = test::file_bytes(dir / "raised/ensemble.csv");
  const std::string busy = short_runs.front();
  std::string claim = busy;
  std::replace(claim.begin(), claim.end(), '/', '+');
  const int claim_fd =
      ::open((dir.path() / "raised/.claims" / (claim + ".lock")).c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(claim_fd, 0);
  ASSERT_EQ(::flock(claim_fd, LOCK_EX), 0);
  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "raised --dry-run", dir / "d.log"),
            0);
  ::close(claim_fd);
  const std::string plan = test::file_bytes(dir / "d.log");
  for (const std::string& name : short_runs) {
    const std::string line =
        name == kept ? name : (name == busy ? "claimed  " : "extend   ") + name;
    EXPECT_EQ(plan.find(line) != std::string::npos, name != kept) << line << "\n" << plan;
  }
  EXPECT_NE(plan.find(", " + std::to_string(short_runs.size() - 2) + " to extend"),
            std::string::npos)
      << plan;
  EXPECT_EQ(test::file_bytes(dir / "raised/ensemble.csv"), csv_before);
  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "none --dry-run", dir / "n.log"),
            0);
  EXPECT_NE(test::file_bytes(dir / "n.log").find(": 6 to start"), std::string::npos)
      << test::file_bytes(dir / "n.log");
  EXPECT_FALSE(fs::exists(dir / "none"));

  ASSERT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "raised -j 2", dir / "again.log"),
            0)
      << test::file_bytes(dir / "again.log");
  const auto after = results(dir / "raised/ensemble.csv");
  const auto reference = results(dir / "long/ensemble.csv");
  ASSERT_EQ(after.size(), reference.size());
  for (std::size_t k = 1; k < after.size(); ++k) {
    const std::string& run_name = after[k][name];
    if (run_name == kept) {  // not started again: its row is the one before, but for the sweep's
      auto row = after[k];   // t_max (its t_end, 150, is where its results are censored)
      EXPECT_EQ(row[column(after, "t_max")], "300");
      row[column(after, "t_max")] = "150";
      EXPECT_EQ(row, before[k]);
      continue;
    }
    EXPECT_EQ(after[k], reference[k]) << run_name;
    EXPECT_EQ(test::file_bytes((dir.path() / "raised" / run_name / "timeseries.csv").string()),
              test::file_bytes((dir.path() / "long" / run_name / "timeseries.csv").string()))
        << run_name;
    const auto performance = nlohmann::json::parse(
        test::file_bytes((dir.path() / "raised" / run_name / "performance.json").string()));
    const bool was_short =
        std::find(short_runs.begin(), short_runs.end(), run_name) != short_runs.end();
    EXPECT_EQ(performance["invocations"].get<int>(), was_short ? 2 : 1) << run_name;
  }
}

// Continuing to a raised t_max, a run whose checkpoint cannot be read keeps its results (no
// error.txt), and a run killed between its last checkpoint and its summary (simulated by putting
// back the summary of its earlier end) is finished by the next start, not left stale.
TEST(Ensemble, AContinuationThatFailsOrIsCutShortKeepsTheRunsResults) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  const std::string sweep = dir / "sweep.toml";
  const auto before = run_long_and_short(dir, "e");
  const std::size_t name = column(before, "run"), t_max = column(before, "t_max");
  std::vector<std::size_t> short_rows;
  for (std::size_t k = 1; k < before.size(); ++k) {
    if (before[k][column(before, "t_end")] == "150") short_rows.push_back(k);
  }
  ASSERT_GE(short_rows.size(), 2u) << "make more runs last to t_max";
  const fs::path broken = dir.path() / "e" / before[short_rows[0]][name];
  const fs::path cut = dir.path() / "e" / before[short_rows[1]][name];
  test::write_text((broken / "checkpoint.bin").string(), "FLOWARREST-CHECKPOINT\nbroken");
  const std::string old_summary = test::file_bytes((cut / "summary.json").string());

  EXPECT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "e -j 2", dir / "again.log"), 1);
  const std::string log = test::file_bytes(dir / "again.log");
  EXPECT_NE(log.find(before[short_rows[0]][name] + ": cannot be continued"), std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(broken / "error.txt"));
  const auto reference = results(dir / "long/ensemble.csv");
  auto kept = results(dir / "e/ensemble.csv")[short_rows[0]];
  kept[t_max] = "150";
  EXPECT_EQ(kept, before[short_rows[0]]) << "the unreadable run keeps its results";
  EXPECT_EQ(results(dir / "e/ensemble.csv")[short_rows[1]], reference[short_rows[1]]);

  test::write_text((cut / "summary.json").string(), old_summary);
  EXPECT_EQ(results(dir / "e/ensemble.csv")[short_rows[1]][column(before, "t_end")], "300")
      << "ensemble.csv is rewritten only by the next start";
  EXPECT_EQ(run(exe() + " ensemble " + sweep + " --out " + dir / "e -j 2", dir / "third.log"), 1);
  EXPECT_EQ(results(dir / "e/ensemble.csv")[short_rows[1]], reference[short_rows[1]])
      << test::file_bytes(dir / "third.log");
  EXPECT_EQ(test::file_bytes((cut / "timeseries.csv").string()),
            test::file_bytes(
                (dir.path() / "long" / before[short_rows[1]][name] / "timeseries.csv").string()));
}

TEST(Ensemble, AFailedRunIsRecordedAndTheOthersGoOn) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  // A data file that does not exist for the runs at tau_ratio 0.5 only: they fail at set-up.
  write_sweep(dir);
  test::write_text(dir / "sweep.toml",
                   "base = \"base.toml\"\n[seeds]\nfirst = 1\ncount = 2\n[set]\n"
                   "\"run.t_max\" = 50.0\n[vary]\n\"stress.tau_ratio\" = [0.1, 0.5]\n"
                   "\"system.n\" = [60, 1]\n");
  const int status = run(
      exe() + " ensemble " + dir / "sweep.toml" + " --out " + dir / "e" + " -j 2", dir / "e.log");
  // system.n = 1 is refused by the sweep's validation before anything runs.
  EXPECT_EQ(status, 2) << test::file_bytes(dir / "e.log");
  EXPECT_NE(test::file_bytes(dir / "e.log").find("system.n"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "e/ensemble.csv"));

  // A run that fails while running: a checkpoint of another run as its initial state, corrupted.
  test::write_text(dir / "broken.bin", "FLOWARREST-CHECKPOINT\nbroken");
  test::write_text(dir / "sweep.toml",
                   "base = \"base.toml\"\n[seeds]\nfirst = 1\ncount = 2\n[set]\n"
                   "\"run.t_max\" = 50.0\n[vary]\n\"initial.source\" = [\"random_gas\", "
                   "\"checkpoint\"]\n\"initial.file\" = [\"" +
                       dir / "broken.bin" + "\"]\n");
  EXPECT_EQ(run(exe() + " ensemble " + dir / "sweep.toml" + " --out " + dir / "f" + " -j 2",
                dir / "f.log"),
            1)
      << test::file_bytes(dir / "f.log");
  const auto rows = results(dir / "f/ensemble.csv");
  ASSERT_EQ(rows.size(), 5u);
  std::map<std::string, int> statuses;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ++statuses[rows[k][column(rows, "status")]];
    if (rows[k][column(rows, "status")] == "failed") {
      EXPECT_NE(rows[k][column(rows, "error")].find("checkpoint"), std::string::npos);
    }
  }
  EXPECT_EQ(statuses["finished"], 2);
  EXPECT_EQ(statuses["failed"], 2);
  // Started again, failed runs are skipped (exit 0: nothing failed this time) unless retried.
  EXPECT_EQ(run(exe() + " ensemble " + dir / "sweep.toml" + " --out " + dir / "f", dir / "g.log"),
            0)
      << test::file_bytes(dir / "g.log");
  EXPECT_EQ(run(exe() + " ensemble " + dir / "sweep.toml" + " --out " + dir / "f --retry-failed",
                dir / "h.log"),
            1);
}

TEST(Ensemble, StatsReadsTheEnsemble) {
  test::ScratchDir dir("flowarrest-ensemble-test");
  write_sweep(dir);
  ASSERT_EQ(
      run(exe() + " ensemble " + dir / "sweep.toml" + " --out " + dir / "e -q", dir / "e.log"), 0);
  ASSERT_EQ(run(exe() + " stats " + dir / "e --no-figures", dir / "s.log"), 0)
      << test::file_bytes(dir / "s.log");
  const auto stats = nlohmann::json::parse(test::file_bytes(dir / "e/stats.json"));
  ASSERT_TRUE(stats["groups"].contains("tau_ratio=0.1"));
  EXPECT_EQ(stats["groups"]["tau_ratio=0.1"]["counts"]["runs"].get<int>(), 3);
  EXPECT_TRUE(fs::exists(dir / "e/stats.md"));
}

}  // namespace
}  // namespace flowarrest
