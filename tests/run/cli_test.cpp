// The `flowarrest` program: each kind of bad config or option gives its message naming the key and
// the value, a non-zero exit status, and no output directory; a run stopped by SIGTERM writes a
// checkpoint and `flowarrest resume` then gives the uninterrupted run's files byte for byte; a
// corrupt checkpoint is refused clearly; `flowarrest plot` writes the figures.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "run/summary.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

Outcome run(const test::ScratchDir& dir, const std::string& args) {
  const std::string out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command =
      std::string(FLOWARREST_EXE) + " " + args + " >'" + out + "' 2>'" + err + "'";
  const int raw = std::system(command.c_str());
  Outcome o;
  o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  o.out = test::file_bytes(out);
  o.err = test::file_bytes(err);
  return o;
}

const char* const small_run =
    "[system]\nn = 300\nseed = 4\n[stress]\ntau_ratio = 0.6\n[run]\nt_max = 1100\n"
    "snapshot_interval = 500\ncheckpoint_interval = 300\n";

struct BadInput {
  const char* name;
  std::string config;    // the config file's text
  std::string options;   // more command-line options
  std::string expected;  // substrings of the message, separated by '|'
};

TEST(Cli, AMissingConfigFileIsBadInput) {
  test::ScratchDir dir;
  const Outcome o = run(dir, "run '" + (dir / "none.toml") + "' --out '" + (dir / "out") + "'");
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_NE(o.err.find("no such file"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Cli, BadInputIsRefusedBeforeAnythingRuns) {
  test::ScratchDir dir;
  test::write_text(dir / "not_data.data", "this is not a LAMMPS data file\n");
  test::write_text(dir / "not_checkpoint.bin", "FLOWARREST-CHECKPOINT\nshort");
  const std::vector<BadInput> cases = {
      {"unknown key", "[contact]\nmu = 0.5\n", "", "contact.mu = '0.5'|unknown key|contact.mu_s"},
      {"unknown section", "[contacts]\nmu_s = 0.5\n", "", "contacts.mu_s|unknown section"},
      {"wrong type", "[system]\nn = \"many\"\n", "", "system.n = 'many'|must be an integer"},
      {"out of range", "[contact]\nmu_s = -0.1\n", "",
       "contact.mu_s = '-0.1'|must not be negative"},
      {"bad choice", "[initial]\nsource = \"fcc\"\n", "", "initial.source = 'fcc'|must be one of"},
      {"not a multiple of dt", "[run]\noutput_interval = 0.05\n", "",
       "run.output_interval = '0.05'|multiple of integration.dt"},
      {"conflicting stress", "[stress]\ntau_ratio = 0.2\napplied = [1e-4, 1e-4, 1e-4, 0, 0, 0]\n",
       "", "stress.tau_ratio|either stress.applied"},
      {"missing initial file", "[initial]\nsource = \"data\"\nfile = \"nothing.data\"\n", "",
       "initial.file|nothing.data|no such file"},
      {"bad data file", "[initial]\nsource = \"data\"\nfile = \"not_data.data\"\n", "",
       "not_data.data"},
      {"bad checkpoint as initial state",
       "[initial]\nsource = \"checkpoint\"\nfile = \"not_checkpoint.bin\"\n", "",
       "not_checkpoint.bin|truncated"},
      {"syntax error", "[contact\nmu_s = 1\n", "", "line 1"},
      {"bad --set key", "", "--set contact.friction=1", "contact.friction = '1'|unknown key"},
      {"bad --set value", "", "--set run.t_max=-5", "run.t_max = '-5'|must be positive"},
      {"--set without =", "", "--set mu_s", "--set = 'mu_s'|key=value"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.name);
    test::write_text(dir / "bad.toml", c.config);
    const std::string out = dir / "out";
    const Outcome o = run(dir, "run '" + (dir / "bad.toml") + "' --out '" + out + "' " + c.options);
    EXPECT_EQ(o.status, 2) << o.err;
    std::size_t from = 0;
    const std::string expected = c.expected + "|";
    for (std::size_t bar; (bar = expected.find('|', from)) != std::string::npos; from = bar + 1) {
      const std::string part = expected.substr(from, bar - from);
      EXPECT_NE(o.err.find(part), std::string::npos) << "'" << part << "' not in: " << o.err;
    }
    EXPECT_FALSE(fs::exists(out)) << "an output directory was left behind";
  }
}

TEST(Cli, ANonEmptyOutputDirectoryIsNotTouched) {
  test::ScratchDir dir;
  test::write_text(dir / "ok.toml", small_run);
  fs::create_directories(dir / "out");
  test::write_text(dir / "out/notes.txt", "mine");
  const Outcome o =
      run(dir, "run '" + (dir / "ok.toml") + "' --out '" + (dir / "out") + "' --force");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("holds no run"), std::string::npos) << o.err;
  EXPECT_EQ(test::file_bytes(dir / "out/notes.txt"), "mine");
}

TEST(Cli, ForceReplacesOnlyARunAndOnlyItsFiles) {
  // The case: `flowarrest run config.toml --out . --force` in a folder with a thesis.
  test::ScratchDir dir;
  const std::string here = dir / "s";
  fs::create_directories(here);
  test::write_text(here + "/config.toml", small_run);
  test::write_text(here + "/thesis.tex", "x");
  const std::string in_here = "cd '" + here + "' && " + FLOWARREST_EXE;
  int raw = std::system(
      (in_here + " run config.toml --out . --force -q 2>'" + (dir / "err") + "'").c_str());
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 2);
  const std::string err = test::file_bytes(dir / "err");
  EXPECT_NE(err.find(".flowarrest-run"), std::string::npos) << err;
  EXPECT_EQ(test::file_bytes(here + "/thesis.tex"), "x");
  EXPECT_EQ(test::file_bytes(here + "/config.toml"), small_run);

  // A run of the program's own is replaced with --force, the researcher's files in it kept.
  const std::string args =
      "run '" + (dir / "s/config.toml") + "' --out '" + (dir / "r") + "' -q --stop-at-step 20";
  ASSERT_EQ(run(dir, args).status, 75);
  test::write_text(dir / "r/notes.txt", "mine");
  EXPECT_EQ(run(dir, args).status, 2);  // a run with a checkpoint needs --force
  const Outcome replaced = run(dir, args + " --force");
  EXPECT_EQ(replaced.status, 75) << replaced.err;
  EXPECT_EQ(test::file_bytes(dir / "r/notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(dir / "r/checkpoint.bin"));
}

TEST(Cli, SigtermCheckpointsAndResumeIsBitwise) {
  test::ScratchDir dir;
  // Long after the signal's moment (t = 900), so that no machine finishes before it.
  test::write_text(dir / "ok.toml",
                   "[system]\nn = 300\nseed = 4\n[stress]\ntau_ratio = 0.6\n[run]\nt_max = 4000\n"
                   "snapshot_interval = 500\ncheckpoint_interval = 300\n");
  const Outcome whole =
      run(dir, "run '" + (dir / "ok.toml") + "' --out '" + (dir / "whole") + "' -q");
  ASSERT_EQ(whole.status, 0) << whole.err;

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string config = dir / "ok.toml", out = dir / "cut";
    execl(FLOWARREST_EXE, FLOWARREST_EXE, "run", config.c_str(), "--out", out.c_str(), "-q",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the run is in the dense phase (the time series has passed t = 900).
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    std::error_code ec;
    const auto size = fs::file_size(dir / "cut/timeseries.csv", ec);
    if (!ec && size > 850 * 450) break;
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(60)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGTERM);
  int raw = 0;
  waitpid(pid, &raw, 0);
  ASSERT_TRUE(WIFEXITED(raw));
  ASSERT_NE(WEXITSTATUS(raw), 0) << "the run finished before the signal";
  EXPECT_EQ(WEXITSTATUS(raw), 128 + SIGTERM);
  EXPECT_NE(test::file_bytes(dir / "cut/summary.json").find("\"interrupted\""), std::string::npos);

  const Outcome resumed = run(dir, "resume '" + (dir / "cut") + "' -q");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  for (const char* f : {"timeseries.csv", "final.data", "snapshots/particles.0000050000.dump",
                        "snapshots/contacts.0000200000.dump"}) {
    const std::string a = test::file_bytes(dir / "whole/" + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == test::file_bytes(dir / "cut/" + f)) << f << " differs";
  }
}

// `flowarrest --version` and every summary.json name the build (compiler and vector stages),
// which decides a run's round-off and so its trajectory.
TEST(Cli, VersionAndSummaryNameTheBuild) {
  test::ScratchDir dir;
  const std::string build = flowarrest_build();
  EXPECT_TRUE(build.starts_with("Clang ") || build.starts_with("GCC ")) << build;
  EXPECT_TRUE(build.ends_with(" stages")) << build;
  const Outcome version = run(dir, "--version");
  ASSERT_EQ(version.status, 0) << version.err;
  EXPECT_NE(version.out.find("(" + build + ")"), std::string::npos) << version.out;
  test::write_text(dir / "tiny.toml", "[system]\nn = 100\nseed = 1\n[run]\nt_max = 5\n");
  const Outcome tiny = run(dir, "run " + dir / "tiny.toml" + " --out " + dir / "tiny -q");
  ASSERT_EQ(tiny.status, 0) << tiny.err;
  EXPECT_EQ(nlohmann::json::parse(test::file_bytes(dir / "tiny/summary.json"))["build"], build);
}

// run.threads reaches the engine, and a run on two threads writes the files of one thread, byte
// for byte (N and phi large enough for several blocks of pairs and chunks of spheres), and may be
// resumed on another number of threads.
TEST(Cli, TwoThreadsWriteTheFilesOfOne) {
  test::ScratchDir dir;
  test::write_text(
      dir / "big.toml",
      "[system]\nn = 5000\nseed = 2\n[initial]\nvolume_fraction = 0.3\n[stress]\ntau_ratio = 0.3\n"
      "[run]\nt_max = 40\noutput_interval = 2\n");
  ASSERT_EQ(run(dir, "run " + dir / "big.toml" + " --out " + dir / "one -q").status, 0);
  const Outcome two = run(dir, "run " + dir / "big.toml" + " --out " + dir / "two -q --set " +
                                   "run.threads=2 --stop-at-step 1000");
  ASSERT_EQ(two.status, 75) << two.err;
  ASSERT_EQ(run(dir, "resume " + dir / "two -q --set run.threads=3").status, 0);
  EXPECT_NE(test::file_bytes(dir / "two/summary.json").find("\"threads\": 3"), std::string::npos);
  for (const char* f : {"timeseries.csv", "final.data"}) {
    EXPECT_EQ(test::file_bytes(dir / "one/" + f), test::file_bytes(dir / "two/" + f)) << f;
  }
}

TEST(Cli, ResumeRefusesACorruptCheckpoint) {
  test::ScratchDir dir;
  test::write_text(dir / "ok.toml", small_run);
  ASSERT_EQ(
      run(dir, "run '" + (dir / "ok.toml") + "' --out '" + (dir / "r") + "' -q --stop-at-step 2000")
          .status,
      75);
  std::string bytes = test::file_bytes(dir / "r/checkpoint.bin");
  bytes[bytes.size() / 3] ^= 0x01;
  test::write_text(dir / "r/checkpoint.bin", bytes);
  const Outcome o = run(dir, "resume '" + (dir / "r") + "'");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("checksum mismatch"), std::string::npos) << o.err;
  const Outcome none = run(dir, "resume '" + (dir.path() / "nowhere").string() + "'");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no checkpoint.bin"), std::string::npos) << none.err;
  // Only the resumable keys may change.
  const Outcome key = run(dir, "resume '" + (dir / "r") + "' --set contact.mu_s=0.5");
  EXPECT_EQ(key.status, 2);
}

TEST(Cli, PlotWritesTheFigures) {
  // scripts/install-dependencies.sh installs them: a missing one is a failure, not a skip.
  ASSERT_EQ(std::system("/usr/bin/python3 -c 'import numpy, matplotlib' 2>/dev/null"), 0)
      << "/usr/bin/python3 with numpy and matplotlib is not installed "
         "(scripts/install-dependencies.sh)";
  test::ScratchDir dir;
  test::write_text(dir / "ok.toml", small_run);
  ASSERT_EQ(run(dir, "run '" + (dir / "ok.toml") + "' --out '" + (dir / "r") + "' -q").status, 0);
  const Outcome o = run(dir, "plot '" + (dir / "r") + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  for (const char* f : {"fig2_bulk.png", "fig34_fabric.png", "force_network.png"}) {
    EXPECT_GT(fs::file_size(dir / (std::string("r/") + f)), 10000u) << f;
  }
  const Outcome missing = run(dir, "plot '" + (dir / "nothing") + "'");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no timeseries.csv"), std::string::npos);
}

}  // namespace
}  // namespace flowarrest
