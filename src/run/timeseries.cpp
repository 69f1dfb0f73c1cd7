#include "run/timeseries.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

constexpr double degrees = 180.0 / 3.14159265358979323846;

std::string header_line() {
  std::string h;
  for (const std::string& c : timeseries_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

}  // namespace

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> columns = {
      "step",      "t",        "gamma_dot", "vol_rate", "phi",      "contacts", "z",
      "z_nr",      "rattlers", "p",         "tau",      "mu",       "p_kin",    "mu_total",
      "a_c",       "a_n",      "a_t",       "a_c_star", "a_n_star", "a_t_star", "a_star_sum",
      "mu_fabric", "a_c_proj", "a_n_proj",  "a_t_proj", "coax_c",   "coax_n",   "coax_t",
      "f0",        "e_kin",    "e_rot",     "e_el",     "e_cell",   "drag_p",   "drag_xy",
      "kin_xy",    "cell_pxy", "pxx",       "pyy",      "pzz",      "pxy",      "pxz",
      "pyz",       "lx",       "ly",        "lz",       "xy",       "xz",       "yz",
      "flips",     "l_xx",     "l_yy",      "l_zz",     "l_xy",     "l_xz",     "l_yz"};
  return columns;
}

std::string format_row(const Row& r) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  const Measurements& m = r.m;
  const Fabric& f = m.fabric;
  const ScaledAnisotropies& s = m.stress_force_fabric.magnitude;
  const Mat3& p = m.contact_stress;
  fmt::format_to(out, "{},{:.10g},{:.10g},{:.10g},{:.10g},{},{:.10g},{:.10g},{:.10g}", r.step, r.t,
                 r.rate.shear_rate, r.rate.volumetric_rate, m.volume_fraction,
                 m.coordination.contacts, m.coordination.z, m.coordination.z_without_rattlers,
                 m.coordination.rattler_fraction);
  const double values[] = {m.stress.pressure,
                           m.stress.shear,
                           m.stress.ratio,
                           m.kinetic_pressure,
                           m.total_stress.ratio,
                           f.contact.magnitude,
                           f.normal.magnitude,
                           f.tangential.magnitude,
                           s.contact,
                           s.normal,
                           s.tangential,
                           s.sum,
                           s.predicted_ratio,
                           f.contact.projection,
                           f.normal.projection,
                           f.tangential.projection,
                           degrees * f.contact.coaxiality,
                           degrees * f.normal.coaxiality,
                           degrees * f.tangential.coaxiality,
                           f.mean_normal_force,
                           r.kinetic_energy,
                           r.rotational_energy,
                           r.elastic_energy,
                           r.cell_energy,
                           r.drag_stress.trace() / 3.0,
                           r.drag_stress(0, 1),
                           m.kinetic_stress(0, 1),
                           r.cell_internal_stress(0, 1),
                           p(0, 0),
                           p(1, 1),
                           p(2, 2),
                           p(0, 1),
                           p(0, 2),
                           p(1, 2),
                           r.h(0, 0),
                           r.h(1, 1),
                           r.h(2, 2),
                           r.h(0, 1),
                           r.h(0, 2),
                           r.h(1, 2)};
  for (double v : values) fmt::format_to(out, ",{:.10g}", v);
  fmt::format_to(out, ",{}", r.flips);
  const Mat3& l = r.rate.velocity_gradient;
  for (double v : {l(0, 0), l(1, 1), l(2, 2), l(0, 1), l(0, 2), l(1, 2)}) {
    fmt::format_to(out, ",{:.10g}", v);
  }
  fmt::format_to(out, "\n");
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

TimeSeriesWriter TimeSeriesWriter::create(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open '" + path + "' for writing");
  TimeSeriesWriter w(path, f, 0);
  const std::string h = header_line();
  if (std::fwrite(h.data(), 1, h.size(), f) != h.size()) {
    throw std::runtime_error("error while writing '" + path + "'");
  }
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
  if (!f) throw std::runtime_error("cannot open '" + path + "' for appending");
  return TimeSeriesWriter(path, f, bytes);
}

void TimeSeriesWriter::append(const Row& row) {
  const std::string line = format_row(row);
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size()) {
    throw std::runtime_error("error while writing '" + path_ + "'");
  }
  bytes_ += line.size();
}

void TimeSeriesWriter::sync() {
  if (std::fflush(file_) != 0) throw std::runtime_error("error while writing '" + path_ + "'");
  ::fsync(::fileno(file_));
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
