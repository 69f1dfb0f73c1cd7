// Resume: a run stopped at a checkpoint and resumed gives timeseries.csv, the snapshots and the
// final state byte for byte as the run that was not interrupted, through a dense, flowing phase
// (contacts with sliding springs, neighbour rebuilds, memory reordering, cell flips); also after a
// crash past the last periodic checkpoint (the extra rows are cut back), and after two stops.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol.hpp"
#include "run/run_directory.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

// Dense by t ~ 900 and sheared hard enough to flip the cell; a thin skin and a long sort
// interval, so that the neighbour list is rebuilt often between reorderings. Drags on all of the
// cell (physics.md's LAMMPS value): without a shear drag this packing flows too fast to stay
// dense, and the cell's drag state is then part of what the checkpoint carries.
const char* const config_text =
    "[system]\nn = 300\nseed = 9\n[stress]\ntau_ratio = 0.6\n"
    "[cell]\nvolumetric_drag = 2e-3\nshear_drag = 2e-3\n"
    "[integration]\nskin = 0.1\nsort_interval = 5000\n"
    "[run]\nt_max = 1200\nsnapshot_interval = 300\ncheckpoint_interval = 400\n";

// Runs (or resumes) in `dir` until the end or until the step `stop_at` (0: none). A positive
// `resume_gap` resumes with that candidate gap (a key that may be changed on resume).
StopReason run_in(const std::string& dir, std::uint64_t stop_at, bool resume,
                  double resume_gap = 0.0) {
  std::optional<Protocol> protocol;
  std::optional<RunDirectory> out;
  if (resume) {
    Checkpoint c = read_checkpoint(RunDirectory::checkpoint_path(dir));
    RunConfig config = parse_config(c.config_toml, "checkpoint");
    if (resume_gap > 0.0) config.integration.candidate_gap = resume_gap;
    out.emplace(RunDirectory::reopen(dir, c.timeseries_bytes));
    protocol.emplace(config, std::move(c));
  } else {
    const RunConfig config = test::config_from(config_text);
    protocol.emplace(config);
    out.emplace(RunDirectory::create(dir, config, false));
  }
  const StopReason reason =
      protocol->run({&*out}, [&] { return stop_at > 0 && protocol->step() >= stop_at; });
  out->finish(*protocol, reason);
  return reason;
}

// Every file of the uninterrupted run's directory that must be equal (not the checkpoint and the
// summary, which hold wall-clock times).
std::vector<std::string> compared_files(const std::string& dir) {
  std::vector<std::string> files = {"timeseries.csv", "final.data", "config.toml"};
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "snapshots")) {
    files.push_back("snapshots/" + e.path().filename().string());
  }
  return files;
}

void expect_same_files(const std::string& reference, const std::string& other,
                       bool compare_config = true) {
  const auto files = compared_files(reference);
  EXPECT_GE(files.size(), 13u);  // 5 snapshots of particles and contacts
  for (const std::string& f : files) {
    if (f == "config.toml" && !compare_config) continue;
    const std::string a = test::file_bytes(reference + "/" + f);
    const std::string b = test::file_bytes(other + "/" + f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs after resuming";
  }
  EXPECT_EQ(compared_files(other).size(), files.size());
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = new test::ScratchDir("flowarrest-resume-reference");
    ASSERT_EQ(run_in(*reference_ / "run", 0, false), StopReason::t_max);
    const nlohmann::json s =
        nlohmann::json::parse(test::file_bytes(*reference_ / "run/summary.json"));
    const nlohmann::json cost =
        nlohmann::json::parse(test::file_bytes(*reference_ / "run/performance.json"));
    // The run covers what a checkpoint must carry.
    ASSERT_GT(cost["flips"].get<int>(), 0);
    ASSERT_GT(s["final"]["phi"].get<double>(), 0.55);
    ASSERT_GT(cost["neighbor_builds"].get<int>(), 100);
    // Chosen at every build and between builds as the spheres move.
    ASSERT_GT(cost["candidate_choices"].get<int>(), cost["neighbor_builds"].get<int>());
    // Most steps' staleness is decided by bounds, without measuring the displacements.
    ASSERT_LT(cost["displacement_measurements"].get<int>(), cost["steps"].get<int>() / 2);
    reference_valid_ = true;
  }
  static void TearDownTestSuite() {
    delete reference_;
    reference_ = nullptr;
  }
  static std::string reference() { return *reference_ / "run"; }
  // A failed check in SetUpTestSuite only skips the tests; each test fails on this instead.
  void SetUp() override {
    ASSERT_TRUE(reference_valid_) << "the reference run failed its checks (SetUpTestSuite)";
  }
  static test::ScratchDir* reference_;
  static bool reference_valid_;
};
test::ScratchDir* Resume::reference_ = nullptr;
bool Resume::reference_valid_ = false;

TEST_F(Resume, AfterAStopIsBitwiseTheUninterruptedRun) {
  test::ScratchDir dir;
  // In the dense phase, between outputs and between periodic checkpoints.
  ASSERT_EQ(run_in(dir / "run", 47'123, false), StopReason::interrupted);
  const nlohmann::json s = nlohmann::json::parse(test::file_bytes(dir / "run/summary.json"));
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_FALSE(fs::exists(dir / "run/final.data"));
  ASSERT_EQ(run_in(dir / "run", 0, true), StopReason::t_max);
  expect_same_files(reference(), dir / "run");
}

TEST_F(Resume, AfterTwoStops) {
  test::ScratchDir dir;
  ASSERT_EQ(run_in(dir / "run", 12'345, false), StopReason::interrupted);
  ASSERT_EQ(run_in(dir / "run", 50'001, true), StopReason::interrupted);
  ASSERT_EQ(run_in(dir / "run", 0, true), StopReason::t_max);
  expect_same_files(reference(), dir / "run");
}

// The candidate gap changes only speed: resuming with another one gives the same results.
TEST_F(Resume, WithAnotherCandidateGap) {
  test::ScratchDir dir;
  ASSERT_EQ(run_in(dir / "run", 47'123, false), StopReason::interrupted);
  ASSERT_EQ(run_in(dir / "run", 0, true, 0.02), StopReason::t_max);
  expect_same_files(reference(), dir / "run", /*compare_config=*/false);
}

// An observer that "crashes" the program at a step, after rows past the last checkpoint.
class Crash : public ProtocolObserver {
 public:
  explicit Crash(std::uint64_t at) : at_(at) {}
  void on_row(const Protocol& p, const Row&) override {
    if (p.step() >= at_) throw std::runtime_error("crash");
  }

 private:
  std::uint64_t at_;
};

TEST_F(Resume, AfterACrashFromThePeriodicCheckpoint) {
  test::ScratchDir dir;
  {
    const RunConfig config = test::config_from(config_text);
    Protocol protocol(config);
    RunDirectory out = RunDirectory::create(dir / "run", config, false);
    Crash crash(43'210);  // the last checkpoint was at step 40000 (t = 800)
    EXPECT_THROW(protocol.run({&out, &crash}, nullptr), std::runtime_error);
  }
  const Checkpoint c = read_checkpoint(dir / "run/checkpoint.bin");
  EXPECT_EQ(c.state.step, 40'000u);
  EXPECT_GT(fs::file_size(dir / "run/timeseries.csv"), c.timeseries_bytes);
  ASSERT_EQ(run_in(dir / "run", 0, true), StopReason::t_max);
  expect_same_files(reference(), dir / "run");
}

}  // namespace
}  // namespace flowarrest
