// The run directory (run/run_directory.hpp, run/run_files.hpp): a run is recognised by its marker,
// replacing it removes the run's files and nothing else, a directory without the marker is never
// replaced, a run killed before its first checkpoint starts afresh without --force, and stale
// temporary files of killed writers are removed.
#include "run/run_directory.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "core/errors.hpp"
#include "run/run_files.hpp"
#include "run/summary.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

// Writes the files a run writes as it goes (the test needs only their names).
void write_run_outputs(const std::string& run) {
  test::write_text(run + "/checkpoint.bin", "checkpoint");
  test::write_text(run + "/final.data", "data");
  test::write_text(run + "/summary.json", "{}");
  test::write_text(run + "/performance.json", "{}");
  test::write_text(run + "/error.txt", "an ensemble's record of the old run's failure");
  test::write_text(run + "/fig2_bulk.png", "png");
  test::write_text(run + "/snapshots/particles.0000000000.dump", "dump");
  test::write_text(run + "/snapshots/contacts.0000000000.dump", "dump");
  test::write_text(run + "/snapshots/particles.0000050000.dump", "dump");
}

// A process id that no process can have (Linux's largest is 4194304).
const std::string dead_pid = "99999999";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(RunDirectory, CreateWritesTheMarkerWithTheVersion) {
  test::ScratchDir dir;
  RunDirectory::create(dir / "run", RunConfig{}, false);
  EXPECT_TRUE(has_run_marker(dir / "run"));
  EXPECT_NE(test::file_bytes(dir / "run/.flowarrest-run").find(flowarrest_version()),
            std::string::npos);
}

TEST(RunDirectory, ForceReplacesOnlyTheRunsFiles) {
  test::ScratchDir dir;
  const std::string run = dir / "run";
  RunDirectory::create(run, RunConfig{}, false);
  write_run_outputs(run);
  test::write_text(run + "/checkpoint.bin.tmp." + dead_pid, "half a checkpoint");
  test::write_text(run + "/snapshots/particles.0000060000.dump.tmp." + dead_pid, "half a dump");
  // The researcher's files beside the run's, at the top, in snapshots/ and in a folder.
  test::write_text(run + "/thesis.tex", "x");
  test::write_text(run + "/summary.json.bak", "mine");
  test::write_text(run + "/snapshots/picked.dump", "mine");
  fs::create_directories(run + "/analysis");
  test::write_text(run + "/analysis/notes.txt", "mine");

  RunConfig second;
  second.system.n = 1234;
  RunDirectory::check_new(run, true);
  RunDirectory::create(run, second, true);

  for (const char* kept :
       {"thesis.tex", "summary.json.bak", "snapshots/picked.dump", "analysis/notes.txt"}) {
    EXPECT_TRUE(fs::exists(run + "/" + kept)) << kept << " was removed";
  }
  for (const char* gone :
       {"checkpoint.bin", "final.data", "summary.json", "performance.json", "error.txt",
        "fig2_bulk.png", "snapshots/particles.0000000000.dump",
        "snapshots/contacts.0000000000.dump", "snapshots/particles.0000050000.dump"}) {
    EXPECT_FALSE(fs::exists(run + "/" + gone)) << gone << " of the old run is still there";
  }
  EXPECT_FALSE(fs::exists(run + "/checkpoint.bin.tmp." + dead_pid));
  EXPECT_FALSE(fs::exists(run + "/snapshots/particles.0000060000.dump.tmp." + dead_pid));
  // The new run's own files.
  EXPECT_TRUE(has_run_marker(run));
  EXPECT_NE(test::file_bytes(run + "/config.toml").find("n = 1234"), std::string::npos);
  EXPECT_TRUE(fs::exists(run + "/timeseries.csv"));
}

TEST(RunDirectory, ADirectoryWithoutTheMarkerIsNeverReplaced) {
  // The case of the issue: the config the run was started from, named config.toml, beside a
  // thesis in the current directory.
  test::ScratchDir dir;
  const std::string here = dir / "s";
  fs::create_directories(here);
  test::write_text(here + "/config.toml", "[system]\nn = 300\n");
  test::write_text(here + "/thesis.tex", "x");
  for (const bool force : {false, true}) {
    const std::string message = error_of([&] { RunDirectory::check_new(here, force); });
    EXPECT_NE(message.find(here), std::string::npos) << message;
    EXPECT_NE(message.find(".flowarrest-run"), std::string::npos) << message;
    EXPECT_NE(message.find("holds no run"), std::string::npos) << message;
    EXPECT_ANY_THROW(RunDirectory::create(here, RunConfig{}, force));
  }
  EXPECT_EQ(test::file_bytes(here + "/thesis.tex"), "x");
  EXPECT_EQ(test::file_bytes(here + "/config.toml"), "[system]\nn = 300\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(here), fs::directory_iterator()), 2);
}

TEST(RunDirectory, ARunKilledBeforeItsFirstCheckpointStartsAfreshWithoutForce) {
  test::ScratchDir dir;
  const std::string run = dir / "run";
  RunDirectory::create(run, RunConfig{}, false);
  test::write_text(run + "/notes.txt", "mine");
  // No checkpoint: nothing to lose, no --force needed.
  EXPECT_NO_THROW(RunDirectory::check_new(run, false));
  RunConfig again;
  again.system.seed = 77;
  RunDirectory::create(run, again, false);
  EXPECT_NE(test::file_bytes(run + "/config.toml").find("seed = 77"), std::string::npos);
  EXPECT_EQ(test::file_bytes(run + "/notes.txt"), "mine");
  // A run that failed before its first checkpoint left its summary: kept unless --force.
  test::write_text(run + "/summary.json", "{\"outcome\": \"failed\"}");
  EXPECT_NE(error_of([&] { RunDirectory::check_new(run, false); }).find("--force"),
            std::string::npos);
  EXPECT_NO_THROW(RunDirectory::check_new(run, true));
  // With a checkpoint it is a run that can be resumed: replacing it needs --force, and the
  // message says how to continue it.
  test::write_text(run + "/checkpoint.bin", "checkpoint");
  const std::string message = error_of([&] { RunDirectory::check_new(run, false); });
  EXPECT_NE(message.find("--force"), std::string::npos) << message;
  EXPECT_NE(message.find("flowarrest resume " + run), std::string::npos) << message;
  EXPECT_NO_THROW(RunDirectory::check_new(run, true));
}

TEST(RunDirectory, ReopenRemovesStaleTemporaries) {
  test::ScratchDir dir;
  const std::string run = dir / "run";
  { RunDirectory::create(run, RunConfig{}, false); }
  const std::uint64_t bytes = fs::file_size(run + "/timeseries.csv");
  const std::string live_pid = std::to_string(::getppid());  // the test's parent: alive
  test::write_text(run + "/checkpoint.bin.tmp." + dead_pid, "killed");
  test::write_text(run + "/snapshots/contacts.0000000100.dump.tmp." + dead_pid, "killed");
  test::write_text(run + "/summary.json.tmp." + live_pid, "still being written");
  test::write_text(run + "/thesis.tex.tmp." + dead_pid, "not the program's");
  RunDirectory::reopen(run, bytes);
  EXPECT_FALSE(fs::exists(run + "/checkpoint.bin.tmp." + dead_pid));
  EXPECT_FALSE(fs::exists(run + "/snapshots/contacts.0000000100.dump.tmp." + dead_pid));
  EXPECT_TRUE(fs::exists(run + "/summary.json.tmp." + live_pid));
  EXPECT_TRUE(fs::exists(run + "/thesis.tex.tmp." + dead_pid));
}

TEST(RunDirectory, RunFileNames) {
  EXPECT_TRUE(is_run_file("checkpoint.bin", false));
  EXPECT_TRUE(is_run_file("checkpoint.bin.tmp.1234", false));
  EXPECT_TRUE(is_run_file(".flowarrest-run", false));
  EXPECT_TRUE(is_run_file("particles.0000001000.dump", true));
  EXPECT_TRUE(is_run_file("contacts.0000001000.dump.tmp.77", true));
  EXPECT_FALSE(is_run_file("particles.0000001000.dump", false));  // only inside snapshots/
  EXPECT_FALSE(is_run_file("particles.last.dump", true));
  EXPECT_FALSE(is_run_file("checkpoint.bin.tmp.", false));
  EXPECT_FALSE(is_run_file("checkpoint.bin.tmp.12x", false));
  EXPECT_FALSE(is_run_file("checkpoint.bin.old", false));
  EXPECT_FALSE(is_run_file("thesis.tex", false));
  long pid = 0;
  EXPECT_TRUE(is_run_temporary("final.data.tmp.4242", false, &pid));
  EXPECT_EQ(pid, 4242);
}

}  // namespace
}  // namespace flowarrest
