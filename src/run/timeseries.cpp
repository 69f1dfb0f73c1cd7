#include "run/timeseries.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

constexpr double degrees = 180.0 / 3.14159265358979323846;

// The one table of columns, in file order: name, unit, what it is, and how a row's value is
// computed. Integers (counts, steps) are written exactly, the rest with 10 significant digits.
// Adding a measurement to the time series is a function in measure/ and one row here.
struct ColumnRule {
  TimeSeriesColumn info;
  double (*value)(const Row&);
};

const std::vector<ColumnRule>& rules() {
  static const std::vector<ColumnRule> table = {
      {{"step", "-", true, "step"}, [](const Row& r) { return static_cast<double>(r.step); }},
      {{"t", "tau0", false, "time"}, [](const Row& r) { return r.t; }},
      {{"gamma_dot", "1/tau0", false, "gamma_dot of the output interval's mean velocity gradient"},
       [](const Row& r) { return r.rate.shear_rate; }},
      {{"vol_rate", "1/tau0", false, "tr(D) of the same mean, (1/V) dV/dt"},
       [](const Row& r) { return r.rate.volumetric_rate; }},
      {{"phi", "-", false, "volume fraction"}, [](const Row& r) { return r.m.volume_fraction; }},
      {{"contacts", "-", true, "number of contacts Nc"},
       [](const Row& r) { return static_cast<double>(r.m.coordination.contacts); }},
      {{"z", "-", false, "coordination number 2 Nc / N"},
       [](const Row& r) { return r.m.coordination.z; }},
      {{"z_nr", "-", false, "z without rattlers"},
       [](const Row& r) { return r.m.coordination.z_without_rattlers; }},
      {{"rattlers", "-", false, "rattler fraction"},
       [](const Row& r) { return r.m.coordination.rattler_fraction; }},
      {{"p", "kn/d", false, "contact pressure"}, [](const Row& r) { return r.m.stress.pressure; }},
      {{"tau", "kn/d", false, "contact shear stress"},
       [](const Row& r) { return r.m.stress.shear; }},
      {{"mu", "-", false, "stress ratio tau / p of the contact stress"},
       [](const Row& r) { return r.m.stress.ratio; }},
      {{"p_kin", "kn/d", false, "kinetic pressure"},
       [](const Row& r) { return r.m.kinetic_pressure; }},
      {{"mu_total", "-", false, "mu of contact + kinetic stress"},
       [](const Row& r) { return r.m.total_stress.ratio; }},
      {{"a_c", "-", false, "contact anisotropy"},
       [](const Row& r) { return r.m.fabric.contact.magnitude; }},
      {{"a_n", "-", false, "normal-force anisotropy"},
       [](const Row& r) { return r.m.fabric.normal.magnitude; }},
      {{"a_t", "-", false, "tangential-force anisotropy"},
       [](const Row& r) { return r.m.fabric.tangential.magnitude; }},
      {{"a_c_star", "-", false, "(2/5) a_c / mu"},
       [](const Row& r) { return r.m.stress_force_fabric.magnitude.contact; }},
      {{"a_n_star", "-", false, "(2/5) a_n / mu"},
       [](const Row& r) { return r.m.stress_force_fabric.magnitude.normal; }},
      {{"a_t_star", "-", false, "(3/5) a_t / mu"},
       [](const Row& r) { return r.m.stress_force_fabric.magnitude.tangential; }},
      {{"a_star_sum", "-", false, "a_c* + a_n* + a_t*"},
       [](const Row& r) { return r.m.stress_force_fabric.magnitude.sum; }},
      {{"mu_fabric", "-", false, "(2/5)(a_c + a_n + 3/2 a_t)"},
       [](const Row& r) { return r.m.stress_force_fabric.magnitude.predicted_ratio; }},
      {{"a_c_proj", "-", false, "projection (A^c:s)/(2 tau)"},
       [](const Row& r) { return r.m.fabric.contact.projection; }},
      {{"a_n_proj", "-", false, "projection (A^n:s)/(2 tau)"},
       [](const Row& r) { return r.m.fabric.normal.projection; }},
      {{"a_t_proj", "-", false, "projection (A^t:s)/(2 tau)"},
       [](const Row& r) { return r.m.fabric.tangential.projection; }},
      {{"coax_c", "degrees", false, "angle between the major directions of A^c and s"},
       [](const Row& r) { return degrees * r.m.fabric.contact.coaxiality; }},
      {{"coax_n", "degrees", false, "the same for A^n"},
       [](const Row& r) { return degrees * r.m.fabric.normal.coaxiality; }},
      {{"coax_t", "degrees", false, "the same for A^t"},
       [](const Row& r) { return degrees * r.m.fabric.tangential.coaxiality; }},
      {{"f0", "kn d", false, "mean normal force over directions"},
       [](const Row& r) { return r.m.fabric.mean_normal_force; }},
      {{"e_kin", "kn d^2", false, "translational kinetic energy"},
       [](const Row& r) { return r.kinetic_energy; }},
      {{"e_rot", "kn d^2", false, "rotational kinetic energy"},
       [](const Row& r) { return r.rotational_energy; }},
      {{"e_el", "kn d^2", false, "spring energy"}, [](const Row& r) { return r.elastic_energy; }},
      {{"e_cell", "kn d^2", false, "the cell's energy"},
       [](const Row& r) { return r.cell_energy; }},
      {{"drag_p", "kn/d", false, "pressure carried by the cell drag"},
       [](const Row& r) { return r.drag_stress.trace() / 3.0; }},
      {{"drag_xy", "kn/d", false, "xy stress carried by the cell drag"},
       [](const Row& r) { return r.drag_stress(0, 1); }},
      {{"kin_xy", "kn/d", false, "xy kinetic stress"},
       [](const Row& r) { return r.m.kinetic_stress(0, 1); }},
      {{"cell_pxy", "kn/d", false, "xy internal stress the cell saw at its last kick"},
       [](const Row& r) { return r.cell_internal_stress(0, 1); }},
      {{"pxx", "kn/d", false, "contact stress xx"},
       [](const Row& r) { return r.m.contact_stress(0, 0); }},
      {{"pyy", "kn/d", false, "contact stress yy"},
       [](const Row& r) { return r.m.contact_stress(1, 1); }},
      {{"pzz", "kn/d", false, "contact stress zz"},
       [](const Row& r) { return r.m.contact_stress(2, 2); }},
      {{"pxy", "kn/d", false, "contact stress xy"},
       [](const Row& r) { return r.m.contact_stress(0, 1); }},
      {{"pxz", "kn/d", false, "contact stress xz"},
       [](const Row& r) { return r.m.contact_stress(0, 2); }},
      {{"pyz", "kn/d", false, "contact stress yz"},
       [](const Row& r) { return r.m.contact_stress(1, 2); }},
      {{"lx", "d", false, "cell length x"}, [](const Row& r) { return r.h(0, 0); }},
      {{"ly", "d", false, "cell length y"}, [](const Row& r) { return r.h(1, 1); }},
      {{"lz", "d", false, "cell length z"}, [](const Row& r) { return r.h(2, 2); }},
      {{"xy", "d", false, "cell tilt xy"}, [](const Row& r) { return r.h(0, 1); }},
      {{"xz", "d", false, "cell tilt xz"}, [](const Row& r) { return r.h(0, 2); }},
      {{"yz", "d", false, "cell tilt yz"}, [](const Row& r) { return r.h(1, 2); }},
      {{"flips", "-", true, "cell flips so far"},
       [](const Row& r) { return static_cast<double>(r.flips); }},
      {{"l_xx", "1/tau0", false, "mean velocity gradient L over the interval, xx"},
       [](const Row& r) { return r.rate.velocity_gradient(0, 0); }},
      {{"l_yy", "1/tau0", false, "the same, yy"},
       [](const Row& r) { return r.rate.velocity_gradient(1, 1); }},
      {{"l_zz", "1/tau0", false, "the same, zz"},
       [](const Row& r) { return r.rate.velocity_gradient(2, 2); }},
      {{"l_xy", "1/tau0", false, "the same, xy"},
       [](const Row& r) { return r.rate.velocity_gradient(0, 1); }},
      {{"l_xz", "1/tau0", false, "the same, xz"},
       [](const Row& r) { return r.rate.velocity_gradient(0, 2); }},
      {{"l_yz", "1/tau0", false, "the same, yz"},
       [](const Row& r) { return r.rate.velocity_gradient(1, 2); }},
  };
  return table;
}

std::string header_line() {
  std::string h;
  for (const std::string& c : timeseries_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

}  // namespace

const std::vector<TimeSeriesColumn>& timeseries_column_table() {
  static const std::vector<TimeSeriesColumn> table = [] {
    std::vector<TimeSeriesColumn> t;
    for (const ColumnRule& r : rules()) t.push_back(r.info);
    return t;
  }();
  return table;
}

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c;
    for (const ColumnRule& r : rules()) c.emplace_back(r.info.name);
    return c;
  }();
  return columns;
}

std::string format_row(const Row& r) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  bool first = true;
  for (const ColumnRule& c : rules()) {
    if (!first) b.push_back(',');
    first = false;
    const double v = c.value(r);
    if (c.info.integer) {
      fmt::format_to(out, "{}", static_cast<std::uint64_t>(v));
    } else {
      fmt::format_to(out, "{:.10g}", v);
    }
  }
  b.push_back('\n');
  return fmt::to_string(b);
}

TimeSeriesWriter::TimeSeriesWriter(std::string path, std::FILE* file, std::uint64_t bytes)
    : path_(std::move(path)), file_(file), bytes_(bytes) {}

TimeSeriesWriter::TimeSeriesWriter(TimeSeriesWriter&& other) noexcept
    : path_(std::move(other.path_)), file_(other.file_), bytes_(other.bytes_) {
  other.file_ = nullptr;
}

TimeSeriesWriter::~TimeSeriesWriter() {
  if (file_) std::fclose(file_);
}

namespace {

// The reason comes from errno, read at once (a full disk reads "No space left on device").
std::runtime_error file_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

}  // namespace

TimeSeriesWriter TimeSeriesWriter::create(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw file_error("cannot open for writing", path);
  TimeSeriesWriter w(path, f, 0);
  const std::string h = header_line();
  if (std::fwrite(h.data(), 1, h.size(), f) != h.size())
    throw file_error("error while writing", path);
  w.bytes_ = h.size();
  return w;
}

TimeSeriesWriter TimeSeriesWriter::resume(const std::string& path, std::uint64_t bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError("timeseries", path, "missing: cannot resume its run");
  if (size < bytes) {
    throw InputError("timeseries", path,
                     fmt::format("has {} bytes, fewer than the {} at the checkpoint", size, bytes));
  }
  {
    std::ifstream in(path, std::ios::binary);
    std::string first;
    std::getline(in, first);
    if (first + "\n" != header_line()) {
      throw InputError("timeseries", path, "its header is not this version's columns");
    }
  }
  std::filesystem::resize_file(path, bytes, ec);
  if (ec) throw std::runtime_error("cannot cut '" + path + "' back: " + ec.message());
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) throw file_error("cannot open for appending", path);
  return TimeSeriesWriter(path, f, bytes);
}

void TimeSeriesWriter::append(const Row& row) {
  const std::string line = format_row(row);
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size()) {
    throw file_error("error while writing", path_);
  }
  bytes_ += line.size();
}

void TimeSeriesWriter::sync() {
  if (std::fflush(file_) != 0) throw file_error("error while writing", path_);
  if (::fsync(::fileno(file_)) != 0 && errno != EINVAL) throw file_error("cannot sync", path_);
}

std::size_t TimeSeries::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] == name) return k;
  }
  throw std::out_of_range("time series has no column '" + name + "'");
}

std::vector<double> TimeSeries::values(const std::string& name) const {
  const std::size_t k = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[k]);
  return v;
}

TimeSeries read_timeseries(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("timeseries", path, "cannot be read");
  TimeSeries ts;
  std::string line;
  if (!std::getline(in, line)) throw InputError("timeseries", path, "empty");
  {
    std::stringstream header(line);
    std::string c;
    while (std::getline(header, c, ',')) ts.columns.push_back(c);
  }
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(ts.columns.size());
    const char* s = line.c_str();
    while (true) {
      char* end = nullptr;
      const double x = std::strtod(s, &end);
      if (end == s) {
        throw InputError("timeseries", path + ":" + std::to_string(line_number), "not a number");
      }
      row.push_back(x);
      if (*end == '\0') break;
      if (*end != ',') {
        throw InputError("timeseries", path + ":" + std::to_string(line_number), "bad separator");
      }
      s = end + 1;
    }
    if (row.size() != ts.columns.size()) {
      throw InputError("timeseries", path + ":" + std::to_string(line_number),
                       fmt::format("{} values for {} columns", row.size(), ts.columns.size()));
    }
    ts.rows.push_back(std::move(row));
  }
  return ts;
}

}  // namespace flowarrest
