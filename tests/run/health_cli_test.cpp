// Runs that go numerically wrong stop as failed, with the reason in summary.json, a non-zero exit
// status, and their last good checkpoint kept (docs/reliability.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "run/checkpoint.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

int run(const test::ScratchDir& dir, const std::string& args) {
  const std::string command =
      std::string(FLOWARREST_EXE) + " " + args + " >'" + dir / "out.txt" + "' 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

nlohmann::json summary(const std::string& dir) {
  return nlohmann::json::parse(test::file_bytes(dir + "/summary.json"));
}

TEST(Health, ABlowUpFromADensePackingStopsAsFailedAndKeepsItsCheckpoint) {
  test::ScratchDir dir;
  test::write_text(dir / "dense.toml",
                   "[system]\nn = 300\nseed = 4\n[stress]\ntau_ratio = 0.2\n[run]\nt_max = 1000\n"
                   "output_interval = 5\n");
  ASSERT_EQ(run(dir, "run " + dir / "dense.toml" + " --out " + dir / "dense" + " -q"), 0)
      << test::file_bytes(dir / "out.txt");
  // The packing with a time step fifty times the paper's.
  test::write_text(dir / "blowup.toml",
                   "[initial]\nsource = \"checkpoint\"\nfile = \"" + dir / "dense/checkpoint.bin" +
                       "\"\n[stress]\ntau_ratio = 0.2\n[integration]\ndt = 1.0\n[run]\n"
                       "t_max = 2000\noutput_interval = 1\ncheckpoint_interval = 2\n");
  ASSERT_EQ(run(dir, "run " + dir / "blowup.toml" + " --out " + dir / "blowup"), 3)
      << test::file_bytes(dir / "out.txt");
  EXPECT_NE(test::file_bytes(dir / "out.txt").find("the run failed"), std::string::npos);
  const auto s = summary(dir / "blowup");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["outcome"], "failed");
  EXPECT_EQ(s["stop_reason"], "failed");
  EXPECT_NE(s["outcome_reason"].get<std::string>().find("per step"), std::string::npos)
      << s["outcome_reason"];
  EXPECT_FALSE(fs::exists(dir / "blowup/final.data"));
  // The last checkpoint is of a state that passed the check, and reads back.
  ASSERT_TRUE(fs::exists(dir / "blowup/checkpoint.bin"));
  const Checkpoint cp = read_checkpoint(dir / "blowup/checkpoint.bin");
  EXPECT_LT(cp.state.step, s["step"].get<std::uint64_t>() + 1);
  for (const Vec3& v : cp.state.particles.velocity) EXPECT_TRUE(v.allFinite());
}

TEST(Health, ACellTooThinForTheListStopsWithASummary) {
  // Ten spheres flowing at a high shear stress flatten the cell (docs/reliability.md).
  test::ScratchDir dir;
  test::write_text(dir / "thin.toml",
                   "[system]\nn = 10\nseed = 4\n[stress]\ntau_ratio = 0.45\n[run]\nt_max = 20000\n"
                   "output_interval = 5\n");
  ASSERT_EQ(run(dir, "run " + dir / "thin.toml" + " --out " + dir / "thin -q"), 3)
      << test::file_bytes(dir / "out.txt");
  const auto s = summary(dir / "thin");
  EXPECT_EQ(s["outcome"], "failed");
  EXPECT_NE(s["outcome_reason"].get<std::string>().find("thick"), std::string::npos)
      << s["outcome_reason"];
}

// The remedy for long flows of small systems: with the diagonal of the cell coupled (LAMMPS couple
// xyz) the flow that flattens the cell of 100 spheres until it fails at t = 19690 (measured with
// the uncoupled cell, docs/reliability.md) goes on to t_max with its cell still cubic.
TEST(Health, ACoupledDiagonalKeepsAFlowingCellFromFlattening) {
  test::ScratchDir dir;
  test::write_text(dir / "flow.toml",
                   "[system]\nn = 100\nseed = 4\n[stress]\ntau_ratio = 0.45\n[cell]\n"
                   "couple_diagonal = true\n[run]\nt_max = 20000\noutput_interval = 5\n");
  ASSERT_EQ(run(dir, "run " + dir / "flow.toml" + " --out " + dir / "flow -q"), 0)
      << test::file_bytes(dir / "out.txt");
  const auto s = summary(dir / "flow");
  EXPECT_EQ(s["status"], "finished");
  EXPECT_EQ(s["outcome"], "flowing");
  const std::string data = test::file_bytes(dir / "flow/final.data");
  std::vector<double> lengths;
  for (const char* axis : {"xlo xhi", "ylo yhi", "zlo zhi"}) {
    const std::size_t end = data.find(axis);
    ASSERT_NE(end, std::string::npos) << axis;
    const std::size_t start = data.rfind('\n', end) + 1;
    double lo = 0, hi = 0;
    ASSERT_EQ(std::sscanf(data.c_str() + start, "%lf %lf", &lo, &hi), 2);
    lengths.push_back(hi - lo);
  }
  EXPECT_NEAR(lengths[1] / lengths[0], 1.0, 1e-12);
  EXPECT_NEAR(lengths[2] / lengths[0], 1.0, 1e-12);
}

TEST(Health, StatesThatCannotRunAreRefusedBeforeAnythingIsWritten) {
  test::ScratchDir dir;
  test::write_text(dir / "base.toml", "[system]\nn = 300\n[run]\nt_max = 100\n");
  // More spheres than the machine's memory holds (1e8: ~200 GB).
  EXPECT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "big --set system.n=100000000"),
            2);
  EXPECT_NE(test::file_bytes(dir / "out.txt").find("system.n = '100000000'"), std::string::npos)
      << test::file_bytes(dir / "out.txt");
  EXPECT_NE(test::file_bytes(dir / "out.txt").find("GB"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "big"));
  // Two atoms of a data file at the same spot (they would blow the packing apart, in NaN).
  test::write_text(dir / "coincident.data",
                   "LAMMPS data\n\n3 atoms\n1 atom types\n0 10 xlo xhi\n0 10 ylo yhi\n"
                   "0 10 zlo zhi\n\nAtoms # sphere\n\n1 1 1.0 1.9098593 1 1 1\n"
                   "2 1 1.0 1.9098593 1 1 1\n3 1 1.0 1.9098593 5 5 5\n");
  EXPECT_EQ(
      run(dir, "run " + dir / "base.toml" + " --out " + dir / "co --set initial.source=data " +
                   "--set initial.file=" + dir / "coincident.data"),
      2);
  EXPECT_NE(test::file_bytes(dir / "out.txt").find("atoms 1 and 2"), std::string::npos)
      << test::file_bytes(dir / "out.txt");
  EXPECT_FALSE(fs::exists(dir / "co"));
}

TEST(Resume, ADirectoryKilledBeforeItsFirstCheckpointStartsAfresh) {
  test::ScratchDir dir;
  test::write_text(dir / "base.toml",
                   "[system]\nn = 100\nseed = 3\n[run]\nt_max = 200\ncheckpoint_interval = 0\n");
  ASSERT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "whole -q"), 0);
  ASSERT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "killed -q"), 0);
  // What a kill in the first fraction of a second leaves: the marker, config.toml, a header.
  fs::remove(dir / "killed/checkpoint.bin");
  fs::remove(dir / "killed/summary.json");
  fs::remove(dir / "killed/final.data");
  test::write_text(dir / "killed/timeseries.csv",
                   test::file_bytes(dir / "whole/timeseries.csv").substr(0, 40));
  ASSERT_EQ(run(dir, "resume " + dir / "killed -q"), 0) << test::file_bytes(dir / "out.txt");
  EXPECT_EQ(test::file_bytes(dir / "killed/timeseries.csv"),
            test::file_bytes(dir / "whole/timeseries.csv"));
  EXPECT_EQ(test::file_bytes(dir / "killed/final.data"),
            test::file_bytes(dir / "whole/final.data"));
}

TEST(Resume, AFinishedRunIsLeftAsItIs) {
  test::ScratchDir dir;
  test::write_text(dir / "base.toml", "[system]\nn = 100\nseed = 3\n[run]\nt_max = 100\n");
  ASSERT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "r -q"), 0);
  const std::vector<std::string> files = {"checkpoint.bin", "summary.json", "performance.json",
                                          "timeseries.csv", "final.data",   "config.toml"};
  std::map<std::string, std::string> before;
  for (const auto& f : files) before[f] = test::file_bytes(dir / ("r/" + f));
  ASSERT_EQ(run(dir, "resume " + dir / "r"), 0) << test::file_bytes(dir / "out.txt");
  EXPECT_NE(test::file_bytes(dir / "out.txt").find("nothing to do"), std::string::npos)
      << test::file_bytes(dir / "out.txt");
  for (const auto& f : files) EXPECT_EQ(test::file_bytes(dir / ("r/" + f)), before[f]) << f;
  // A longer t_max is more to do: the run goes on.
  ASSERT_EQ(run(dir, "resume " + dir / "r -q --set run.t_max=150"), 0)
      << test::file_bytes(dir / "out.txt");
  EXPECT_DOUBLE_EQ(summary(dir / "r")["t"].get<double>(), 150.0);
}

TEST(Resume, AnEditedConfigIsRefusedUnlessTheKeyMayChange) {
  test::ScratchDir dir;
  test::write_text(dir / "base.toml", "[system]\nn = 100\nseed = 3\n[run]\nt_max = 200\n");
  ASSERT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "r -q --stop-at-step 5000"),
            75);
  const std::string config = test::file_bytes(dir / "r/config.toml");
  std::string edited = config;
  edited.replace(edited.find("mu_s = 1.0"), 10, "mu_s = 0.5");
  test::write_text(dir / "r/config.toml", edited);
  EXPECT_EQ(run(dir, "resume " + dir / "r -q"), 2);
  const std::string message = test::file_bytes(dir / "out.txt");
  EXPECT_NE(message.find("contact.mu_s = '0.5'"), std::string::npos) << message;
  EXPECT_NE(message.find("differs from the run's checkpoint"), std::string::npos) << message;
  // run.t_max may change on resume: the edit is applied.
  edited = config;
  edited.replace(edited.find("t_max = 200.0"), 13, "t_max = 300.0");
  test::write_text(dir / "r/config.toml", edited);
  ASSERT_EQ(run(dir, "resume " + dir / "r -q"), 0) << test::file_bytes(dir / "out.txt");
  EXPECT_DOUBLE_EQ(summary(dir / "r")["t"].get<double>(), 300.0);
  // A change given with --set is recorded in config.toml too.
  ASSERT_EQ(run(dir, "resume " + dir / "r -q --set run.t_max=400"), 0)
      << test::file_bytes(dir / "out.txt");
  EXPECT_NE(test::file_bytes(dir / "r/config.toml").find("t_max = 400.0"), std::string::npos);
}

// SIGKILL at 20 moments (seeded, so the test is repeatable), each followed by `resume`, then the
// run finished: every result file is byte for byte the uninterrupted run's, summary.json
// included (the cost, which counts the invocations, is in performance.json).
TEST(Resume, TwentyKillsAtRandomMomentsLeaveTheResultsByteIdentical) {
  test::ScratchDir dir;
  test::write_text(dir / "base.toml",
                   "[system]\nn = 200\nseed = 5\n[stress]\ntau_ratio = 0.3\n[run]\n"
                   "t_max = 1500\nsnapshot_interval = 300\ncheckpoint_interval = 20\n");
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run(dir, "run " + dir / "base.toml" + " --out " + dir / "whole -q"), 0);
  const double whole_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  const std::string killed = dir / "killed";
  // The moments are fractions of the uninterrupted run's wall time, so that on a fast machine as
  // on a slow one, and if the load changes on the way, ten attempts cannot finish the run (each
  // runs at most 5% of it).
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> moment_ms(0.01 * whole_ms, 0.05 * whole_ms);
  int kills = 0;
  for (int k = 0; k < 20; ++k) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string config = dir / "base.toml";
      if (k == 0) {
        execl(FLOWARREST_EXE, FLOWARREST_EXE, "run", config.c_str(), "--out", killed.c_str(), "-q",
              static_cast<char*>(nullptr));
      } else {
        execl(FLOWARREST_EXE, FLOWARREST_EXE, "resume", killed.c_str(), "-q",
              static_cast<char*>(nullptr));
      }
      _exit(127);
    }
    if (k == 0) {
      // A kill before the run directory exists would leave nothing to resume.
      for (int wait = 0; wait < 10000 && !fs::exists(killed + "/config.toml"); ++wait) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(moment_ms(rng)));
    kill(pid, SIGKILL);
    int raw = 0;
    waitpid(pid, &raw, 0);
    kills += WIFSIGNALED(raw);
    if (WIFEXITED(raw)) {
      ASSERT_EQ(WEXITSTATUS(raw), 0) << "attempt " << k;
      break;  // finished before the kill
    }
  }
  EXPECT_GE(kills, 10) << "the uninterrupted run took " << whole_ms << " ms";
  ASSERT_EQ(run(dir, "resume " + killed + " -q"), 0) << test::file_bytes(dir / "out.txt");
  for (const char* f : {"timeseries.csv", "final.data", "config.toml", "summary.json"}) {
    EXPECT_EQ(test::file_bytes(dir / "whole/" + f), test::file_bytes(killed + "/" + f)) << f;
  }
  for (const auto& entry : fs::directory_iterator(dir / "whole/snapshots")) {
    EXPECT_EQ(test::file_bytes(entry.path().string()),
              test::file_bytes(killed + "/snapshots/" + entry.path().filename().string()))
        << entry.path().filename();
  }
  const auto performance = nlohmann::json::parse(test::file_bytes(killed + "/performance.json"));
  // Invocations counted by the checkpoints: a kill before an invocation's first checkpoint
  // leaves no trace of it.
  EXPECT_GT(performance["invocations"].get<int>(), 1);
  EXPECT_LE(performance["invocations"].get<int>(), kills + 1);
  EXPECT_FALSE(summary(killed).contains("performance"));
}

}  // namespace
}  // namespace flowarrest
