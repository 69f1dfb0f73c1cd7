// Helpers of the LAMMPS parity tests: find and run `lmp` in a fresh temporary directory, read
// its text dumps and the values it prints, and measure how far two sets of vectors differ.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "run/simulation.hpp"

namespace flowarrest::lammps {

// The LAMMPS executable: $FLOWARREST_LMP if set, else `lmp` on PATH. Empty when none is found.
std::string find_lmp();
// find_lmp(), or a std::runtime_error that says how to provide LAMMPS.
std::string require_lmp();

// A fresh directory under the system's temporary directory, removed with its contents on
// destruction unless keep() was called or FLOWARREST_KEEP_LAMMPS_DIRS is set in the environment
// (for debugging).
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "flowarrest-lammps");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Leave the directory in place (e.g. after a failure, for its log and inputs).
  void keep() { keep_ = true; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
  bool keep_ = false;
};

// A suite's shared preparation (write the inputs, run LAMMPS and flowarrest once): runs
// `prepare`, an exception becoming `error`; if there is then an error, keeps the directories of
// `dirs` that exist, for their inputs and logs, and says where they are.
void prepare_suite(const std::function<void()>& prepare, std::string& error,
                   std::initializer_list<const std::unique_ptr<TempDir>*> dirs);

struct LmpRun {
  int exit_code = -1;
  std::string log_tail;  // last lines of the log, for failure messages
};

// Writes `script` to in.lmp in `dir` and runs `lmp -in in.lmp` there (screen output to
// screen.txt, log to log.lammps). Does not throw on a failed run: check exit_code.
LmpRun run_lmp(const std::string& lmp, const std::filesystem::path& dir, const std::string& script);

// One snapshot of a `dump custom` text file.
struct DumpFrame {
  std::int64_t timestep = 0;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // rows[atom][column], in the file's order

  // Index of a column; throws std::runtime_error if the dump has no such column.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
  // Three columns (e.g. "fx", "fy", "fz") of every row as vectors.
  std::vector<Vec3> vectors(const std::string& x, const std::string& y, const std::string& z) const;
};

// All snapshots of a dump file, in the file's order. Throws std::runtime_error on bad input.
std::vector<DumpFrame> read_dump(const std::filesystem::path& path);
// The first snapshot of the given timestep; throws std::runtime_error if there is none.
const DumpFrame& frame_at(const std::vector<DumpFrame>& frames, std::int64_t timestep);

// Lines "KEY v1 v2 ..." (as written by LAMMPS' print command) as KEY -> values. A key seen twice
// keeps its last values.
std::map<std::string, std::vector<double>> read_keyed_values(const std::filesystem::path& path);

// How far a set of 3-vectors (one per particle, or a single tensor's components) is from a
// reference set: the largest absolute difference and the largest absolute reference value, over
// everything and per component.
struct Difference {
  double max_abs_diff = 0.0;
  double max_abs_value = 0.0;
  std::array<double, 3> component_diff{};
  std::array<double, 3> component_value{};

  // max |a - b| / max |b| (0 when both vanish).
  double relative() const;
  double component_relative(int k) const;
};

Difference compare(const std::vector<Vec3>& value, const std::vector<Vec3>& reference);
// A symmetric tensor's six components in LAMMPS' order (xx yy zz xy xz yz), compared as one
// quantity (relative to its largest component) and component by component.
struct TensorDifference {
  std::array<double, 6> diff{};
  std::array<double, 6> value{};
  double max_abs_diff = 0.0;
  double max_abs_value = 0.0;
  double relative() const {
    return max_abs_value > 0.0 ? max_abs_diff / max_abs_value : max_abs_diff;
  }
};
TensorDifference compare_tensor(const std::array<double, 6>& value,
                                const std::array<double, 6>& reference);

// "name: relative r (max |diff| d of max |value| v); x r_x, y r_y, z r_z"
std::string describe(const std::string& name, const Difference& d);
std::string describe(const std::string& name, const TensorDifference& d);

// The paper's contact parameters and time step, spelt out as the LAMMPS inputs of the tests
// give them (pair gran/hooke/history 1.0 1.0 0.5 0.25 1.0 1, timestep 0.02, neighbor 0.3).
SimulationSpec paper_spec();

// Prints a measured figure (so that `ctest -V` and failures show it) and records it in the
// test's XML properties.
void report(const std::string& line);

}  // namespace flowarrest::lammps
