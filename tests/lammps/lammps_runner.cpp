#include "lammps_runner.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace flowarrest::lammps {
namespace {

bool is_executable(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Single-quoted for the shell.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string tail_of(const std::filesystem::path& path, std::size_t lines) {
  std::ifstream in(path);
  if (!in) return "(no " + path.filename().string() + ")\n";
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    last.push_back(line);
    if (last.size() > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += l + "\n";
  return out;
}

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

double to_double(const std::string& word, const std::string& where) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != word.size()) throw std::runtime_error(where + ": '" + word + "' is not a number");
  return value;
}

}  // namespace

std::string find_lmp() {
  if (const char* env = std::getenv("FLOWARREST_LMP"); env != nullptr && *env != '\0') {
    return is_executable(env) ? std::string(env) : std::string();
  }
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::istringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / "lmp";
    if (is_executable(candidate)) return candidate.string();
  }
  return {};
}

std::string require_lmp() {
  const std::string lmp = find_lmp();
  if (lmp.empty()) {
    throw std::runtime_error(
        "LAMMPS not found: put `lmp` on PATH (or set FLOWARREST_LMP); the lammps tests need it");
  }
  return lmp;
}

void prepare_suite(const std::function<void()>& prepare, std::string& error,
                   std::initializer_list<const std::unique_ptr<TempDir>*> dirs) {
  try {
    prepare();
  } catch (const std::exception& e) {
    error = std::string("preparing the comparison failed: ") + e.what();
  }
  if (error.empty()) return;
  for (const std::unique_ptr<TempDir>* dir : dirs) {
    if (!*dir) continue;
    (*dir)->keep();
    error += "\n(inputs and logs kept in " + (*dir)->path().string() + ")";
  }
}

TempDir::TempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary directory from " + pattern);
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  if (keep_ || std::getenv("FLOWARREST_KEEP_LAMMPS_DIRS") != nullptr) return;
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

LmpRun run_lmp(const std::string& lmp, const std::filesystem::path& dir,
               const std::string& script) {
  {
    std::ofstream out(dir / "in.lmp");
    out << script;
    if (!out) throw std::runtime_error("cannot write " + (dir / "in.lmp").string());
  }
  const std::string command = fmt::format(
      "cd {} && {} -nocite -in in.lmp -log log.lammps -screen screen.txt > /dev/null 2>&1",
      quoted(dir.string()), quoted(lmp));
  const int status = std::system(command.c_str());
  LmpRun run;
  run.exit_code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  run.log_tail = tail_of(dir / "log.lammps", 30);
  if (run.exit_code != 0) run.log_tail += "--- screen.txt ---\n" + tail_of(dir / "screen.txt", 15);
  return run;
}

std::size_t DumpFrame::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::runtime_error("dump has no column '" + name + "'");
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<double> DumpFrame::values(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.push_back(row[c]);
  return out;
}

std::vector<Vec3> DumpFrame::vectors(const std::string& x, const std::string& y,
                                     const std::string& z) const {
  const std::size_t cx = column(x), cy = column(y), cz = column(z);
  std::vector<Vec3> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.emplace_back(row[cx], row[cy], row[cz]);
  return out;
}

std::vector<DumpFrame> read_dump(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open dump " + path.string());
  const std::string where = path.filename().string();
  std::vector<DumpFrame> frames;
  std::string line;
  auto next = [&](const char* what) {
    if (!std::getline(in, line)) throw std::runtime_error(where + ": ends before " + what);
  };
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) {
      if (split(line).empty()) continue;
      throw std::runtime_error(where + ": expected 'ITEM: TIMESTEP', got '" + line + "'");
    }
    DumpFrame frame;
    next("the timestep");
    frame.timestep = static_cast<std::int64_t>(to_double(split(line).at(0), where));
    next("ITEM: NUMBER OF ATOMS");
    next("the atom count");
    const auto atoms = static_cast<std::size_t>(to_double(split(line).at(0), where));
    next("ITEM: BOX BOUNDS");
    for (int k = 0; k < 3; ++k) next("the box bounds");
    next("ITEM: ATOMS");
    if (line.rfind("ITEM: ATOMS", 0) != 0) {
      throw std::runtime_error(where + ": expected 'ITEM: ATOMS', got '" + line + "'");
    }
    auto words = split(line);
    frame.columns.assign(words.begin() + 2, words.end());
    frame.rows.reserve(atoms);
    for (std::size_t a = 0; a < atoms; ++a) {
      next("the end of the atoms");
      const auto fields = split(line);
      if (fields.size() != frame.columns.size()) {
        throw std::runtime_error(fmt::format("{}: atom line with {} fields, expected {}", where,
                                             fields.size(), frame.columns.size()));
      }
      std::vector<double> row;
      row.reserve(fields.size());
      for (const auto& f : fields) row.push_back(to_double(f, where));
      frame.rows.push_back(std::move(row));
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

const DumpFrame& frame_at(const std::vector<DumpFrame>& frames, std::int64_t timestep) {
  for (const auto& f : frames) {
    if (f.timestep == timestep) return f;
  }
  throw std::runtime_error(fmt::format("dump has no snapshot of step {}", timestep));
}

std::map<std::string, std::vector<double>> read_keyed_values(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::map<std::string, std::vector<double>> out;
  for (std::string line; std::getline(in, line);) {
    const auto words = split(line);
    if (words.empty()) continue;
    std::vector<double> values;
    for (std::size_t k = 1; k < words.size(); ++k) {
      values.push_back(to_double(words[k], path.filename().string() + " key " + words[0]));
    }
    out[words[0]] = std::move(values);
  }
  return out;
}

double Difference::relative() const {
  return max_abs_value > 0.0 ? max_abs_diff / max_abs_value : max_abs_diff;
}

double Difference::component_relative(int k) const {
  return component_value[k] > 0.0 ? component_diff[k] / component_value[k] : component_diff[k];
}

Difference compare(const std::vector<Vec3>& value, const std::vector<Vec3>& reference) {
  if (value.size() != reference.size()) {
    throw std::runtime_error(
        fmt::format("compare: {} values against {} references", value.size(), reference.size()));
  }
  Difference d;
  for (std::size_t i = 0; i < value.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      d.component_diff[k] = std::max(d.component_diff[k], std::abs(value[i][k] - reference[i][k]));
      d.component_value[k] = std::max(d.component_value[k], std::abs(reference[i][k]));
    }
  }
  for (int k = 0; k < 3; ++k) {
    d.max_abs_diff = std::max(d.max_abs_diff, d.component_diff[k]);
    d.max_abs_value = std::max(d.max_abs_value, d.component_value[k]);
  }
  return d;
}

TensorDifference compare_tensor(const std::array<double, 6>& value,
                                const std::array<double, 6>& reference) {
  TensorDifference d;
  for (int k = 0; k < 6; ++k) {
    d.diff[k] = std::abs(value[k] - reference[k]);
    d.value[k] = std::abs(reference[k]);
    d.max_abs_diff = std::max(d.max_abs_diff, d.diff[k]);
    d.max_abs_value = std::max(d.max_abs_value, d.value[k]);
  }
  return d;
}

std::string describe(const std::string& name, const Difference& d) {
  return fmt::format(
      "{}: relative {:.3e} (max |diff| {:.3e} of max |value| {:.3e}); per component: x {:.3e}, "
      "y {:.3e}, z {:.3e}",
      name, d.relative(), d.max_abs_diff, d.max_abs_value, d.component_relative(0),
      d.component_relative(1), d.component_relative(2));
}

std::string describe(const std::string& name, const TensorDifference& d) {
  static const char* labels[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
  std::string out = fmt::format("{}: relative {:.3e} (max |diff| {:.3e} of max |value| {:.3e});",
                                name, d.relative(), d.max_abs_diff, d.max_abs_value);
  for (int k = 0; k < 6; ++k) {
    out += fmt::format(" {} {:.3e}/{:.3e}", labels[k], d.diff[k], d.value[k]);
  }
  return out + " (|diff|/|value| per component)";
}

SimulationSpec paper_spec() {
  SimulationSpec spec;
  spec.contact.kn = 1.0;
  spec.contact.kt = 1.0;
  spec.contact.gamma_n = 0.5;
  spec.contact.gamma_t = 0.25;
  spec.contact.mu_s = 1.0;
  spec.dt = 0.02;
  spec.skin = 0.3;
  return spec;
}

void report(const std::string& line) {
  std::cout << line << std::endl;
  ::testing::Test::RecordProperty("measured", line);
}

}  // namespace flowarrest::lammps
