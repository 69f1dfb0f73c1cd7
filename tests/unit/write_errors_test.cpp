// Write errors say the system's reason (io/atomic_file.hpp and the writers built on it): "No space
// left on device" tells a researcher what to do, "error while writing" does not.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/atomic_file.hpp"
#include "io/lammps_data.hpp"
#include "io/snapshot_dump.hpp"
#include "run/timeseries.hpp"

namespace flowarrest {
namespace {
namespace fs = std::filesystem;

class WriteErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flowarrest_write_errors_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// The message of what f throws, or a failure if it throws nothing.
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "nothing thrown";
  return "";
}

Particles two_spheres() {
  Particles p;
  p.add(1, 1.0, 1.0, Vec3(1, 1, 1));
  p.add(2, 1.0, 1.0, Vec3(2.5, 1, 1));
  return p;
}

TEST_F(WriteErrors, OpeningSaysWhy) {
  const std::string missing = path("no_such_folder/file.txt");
  const std::string reason = std::strerror(ENOENT);
  const std::string m =
      message_of([&] { write_file_atomically(missing, [](std::ostream& out) { out << "x"; }); });
  EXPECT_NE(m.find(missing), std::string::npos) << m;
  EXPECT_NE(m.find(reason), std::string::npos) << m;
  // The writers of the formats go through it.
  const Box box = Box::cube(5.0);
  const Particles p = two_spheres();
  for (const std::string& message :
       {message_of([&] { write_lammps_data(path("no_such_folder/state.data"), box, p); }),
        message_of(
            [&] { write_particle_dump(path("no_such_folder/particles.0.dump"), 0, box, p); })}) {
    EXPECT_NE(message.find("no_such_folder"), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }
}

// A file-size limit makes a write fail half way with EFBIG, as a full disk does with ENOSPC.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);  // else the kernel kills the process
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST_F(WriteErrors, WritingSaysWhyAndKeepsTheOldFile) {
  const std::string target = path("state.data");
  const Box box = Box::cube(50.0);
  Particles many;
  for (int i = 0; i < 2000; ++i) many.add(i + 1, 1.0, 1.0, Vec3(i % 40 + 0.5, i / 40 + 0.5, 1));
  write_lammps_data(target, box, two_spheres(), "old");
  const std::string old = [&] {
    std::ifstream in(target);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  const std::string reason = std::strerror(EFBIG);
  std::string m;
  {
    FileSizeLimit limit(4096);
    m = message_of([&] { write_lammps_data(target, box, many, "new"); });
  }
  EXPECT_NE(m.find("state.data.tmp."), std::string::npos) << m;
  EXPECT_NE(m.find(reason), std::string::npos) << m;
  std::ifstream in(target);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), old);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1)
      << "the temporary file was left behind";
}

// The time series is appended through stdio, which reports a failed write at the flush: the
// message still carries the reason.
TEST_F(WriteErrors, TheTimeSeriesSaysWhy) {
  const std::string target = path("timeseries.csv");
  const std::string reason = std::strerror(EFBIG);
  std::string m;
  {
    FileSizeLimit limit(100);  // shorter than the header line
    m = message_of([&] {
      TimeSeriesWriter w = TimeSeriesWriter::create(target);
      w.sync();
    });
  }
  EXPECT_NE(m.find("timeseries.csv"), std::string::npos) << m;
  EXPECT_NE(m.find(reason), std::string::npos) << m;
}

}  // namespace
}  // namespace flowarrest
