#include "io/snapshot_dump.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace flowarrest {
namespace {

constexpr double pi = 3.14159265358979323846;

// LAMMPS' triclinic dump header: the bounding box of the cell and the tilts.
void write_box(fmt::memory_buffer& b, const Box& box) {
  const Vec3 lo = box.origin();
  const double xy = box.xy(), xz = box.xz(), yz = box.yz();
  const double xlo_bound = lo.x() + std::min({0.0, xy, xz, xy + xz});
  const double xhi_bound = lo.x() + box.lx() + std::max({0.0, xy, xz, xy + xz});
  const double ylo_bound = lo.y() + std::min(0.0, yz);
  const double yhi_bound = lo.y() + box.ly() + std::max(0.0, yz);
  fmt::format_to(std::back_inserter(b),
                 "ITEM: BOX BOUNDS xy xz yz pp pp pp\n{} {} {}\n{} {} {}\n{} {} {}\n", xlo_bound,
                 xhi_bound, xy, ylo_bound, yhi_bound, xz, lo.z(), lo.z() + box.lz(), yz);
}

void write_buffer(const std::string& path, const fmt::memory_buffer& b) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  });
}

}  // namespace

void write_particle_dump(const std::string& path, std::uint64_t step, const Box& box,
                         const Particles& p) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", step, p.size());
  write_box(b, box);
  fmt::format_to(out,
                 "ITEM: ATOMS id type radius diameter mass x y z ix iy iz vx vy vz omegax omegay "
                 "omegaz fx fy fz tqx tqy tqz\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& r = p.position[i];
    const IVec3& n = p.image[i];
    const Vec3& v = p.velocity[i];
    const Vec3& w = p.omega[i];
    const Vec3& f = p.force[i];
    const Vec3& t = p.torque[i];
    fmt::format_to(out, "{} 1 {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {}\n",
                   p.id[i], p.radius[i], p.diameter[i], p.mass[i], r.x(), r.y(), r.z(), n.x(),
                   n.y(), n.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z(), f.x(), f.y(), f.z(),
                   t.x(), t.y(), t.z());
  }
  write_buffer(path, b);
}

void write_contact_dump(const std::string& path, std::uint64_t step, const Box& box,
                        const Particles& p, const ContactNetwork& network) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\n", step, network.size());
  write_box(b, box);
  fmt::format_to(out, "ITEM: ENTRIES id1 id2 fn ft fx fy fz bx by bz x1 y1 z1\n");
  for (std::size_t c = 0; c < network.size(); ++c) {
    const std::uint32_t i = network.i[c], j = network.j[c];
    const Vec3 f = network.force(c);
    const Vec3& br = network.branch[c];
    const Vec3& r = p.position[i];
    fmt::format_to(out, "{} {} {} {} {} {} {} {} {} {} {} {} {}\n", p.id[i], p.id[j],
                   network.normal_force[c], network.tangential_force[c].norm(), f.x(), f.y(), f.z(),
                   br.x(), br.y(), br.z(), r.x(), r.y(), r.z());
  }
  write_buffer(path, b);
}

std::size_t DumpFrame::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw InputError("dump column", name, "not in this dump");
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<double> DumpFrame::values(const std::string& name) const {
  const std::size_t k = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[k]);
  return v;
}

std::vector<DumpFrame> read_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("dump file", path, "cannot be read");
  std::vector<DumpFrame> frames;
  std::string line;
  std::size_t line_number = 0;
  auto fail = [&](const std::string& why) {
    throw InputError("dump file", path + ":" + std::to_string(line_number), why);
  };
  auto next = [&]() {
    if (!std::getline(in, line)) fail("unexpected end of file");
    ++line_number;
    return line;
  };
  // A line holding one non-negative integer (std::stoull throws std::invalid_argument and accepts
  // "-1" and "12abc").
  auto count_line = [&](const char* what) {
    const std::string text = next();
    std::uint64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
      fail(std::string("expected ") + what + " (a non-negative integer), found '" + text + "'");
    }
    return value;
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (line != "ITEM: TIMESTEP") fail("expected 'ITEM: TIMESTEP', found '" + line + "'");
    DumpFrame frame;
    frame.timestep = count_line("the timestep");
    std::string item = next();
    std::uint64_t count = 0;
    if (item == "ITEM: NUMBER OF ATOMS" || item == "ITEM: NUMBER OF ENTRIES") {
      frame.local = item == "ITEM: NUMBER OF ENTRIES";
      count = count_line("the number of atoms or entries");
    } else {
      fail("expected the number of atoms or entries, found '" + item + "'");
    }
    item = next();
    if (item.rfind("ITEM: BOX BOUNDS", 0) != 0) fail("expected 'ITEM: BOX BOUNDS'");
    const bool triclinic = item.find("xy xz yz") != std::string::npos;
    double bounds[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    for (auto& row : bounds) {
      std::istringstream s(next());
      s >> row[0] >> row[1];
      if (triclinic) s >> row[2];
      if (!s) fail("bad box bounds");
    }
    double xy = 0, xz = 0, yz = 0;
    if (triclinic) xy = bounds[0][2], xz = bounds[1][2], yz = bounds[2][2];
    const double xlo = bounds[0][0] - std::min({0.0, xy, xz, xy + xz});
    const double xhi = bounds[0][1] - std::max({0.0, xy, xz, xy + xz});
    const double ylo = bounds[1][0] - std::min(0.0, yz);
    const double yhi = bounds[1][1] - std::max(0.0, yz);
    try {
      frame.box =
          Box::from_lammps(Vec3(xlo, ylo, bounds[2][0]),
                           Vec3(xhi - xlo, yhi - ylo, bounds[2][1] - bounds[2][0]), xy, xz, yz);
    } catch (const InputError& e) {
      fail(std::string("bad cell: ") + e.what());
    }
    item = next();
    const std::string head = frame.local ? "ITEM: ENTRIES" : "ITEM: ATOMS";
    if (item.rfind(head, 0) != 0) fail("expected '" + head + "'");
    {
      std::istringstream s(item.substr(head.size()));
      std::string c;
      while (s >> c) frame.columns.push_back(c);
    }
    for (std::uint64_t k = 0; k < count; ++k) {
      next();
      std::vector<double> row;
      row.reserve(frame.columns.size());
      const char* s = line.c_str();
      for (std::size_t c = 0; c < frame.columns.size(); ++c) {
        char* end = nullptr;
        const double x = std::strtod(s, &end);
        if (end == s) fail("expected " + std::to_string(frame.columns.size()) + " numbers");
        row.push_back(x);
        s = end;
      }
      frame.rows.push_back(std::move(row));
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

Particles particles_from_dump(const DumpFrame& frame) {
  if (frame.local) throw InputError("dump frame", "ENTRIES", "holds no particles");
  const auto has = [&](const char* c) {
    return std::find(frame.columns.begin(), frame.columns.end(), c) != frame.columns.end();
  };
  // Three columns as a vector, if the first is present.
  const auto triple = [&](const char* a, const char* b,
                          const char* c) -> std::optional<std::array<std::size_t, 3>> {
    if (!has(a)) return std::nullopt;
    return std::array<std::size_t, 3>{frame.column(a), frame.column(b), frame.column(c)};
  };
  const std::size_t id = frame.column("id");
  const auto x = triple("x", "y", "z");
  if (!x) throw InputError("dump column", "x", "not in this dump");
  const bool by_diameter = has("diameter");
  const std::size_t diameter = by_diameter ? frame.column("diameter") : frame.column("radius");
  const bool has_mass = has("mass");
  const std::size_t mass = has_mass ? frame.column("mass") : 0;
  const auto image = triple("ix", "iy", "iz");
  const auto velocity = triple("vx", "vy", "vz");
  const auto omega = triple("omegax", "omegay", "omegaz");
  const auto force = triple("fx", "fy", "fz");
  const auto torque = triple("tqx", "tqy", "tqz");
  auto vec = [](const std::vector<double>& row, const std::array<std::size_t, 3>& k) {
    return Vec3(row[k[0]], row[k[1]], row[k[2]]);
  };
  // A column of integers (ids, image counters): a value that is no integer of the type is refused
  // (converting it would be undefined behaviour).
  auto integer = [](double v, const char* column, double lo, double hi) {
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      throw InputError("dump column " + std::string(column), fmt::format("{}", v),
                       "is not an integer in range");
    }
    return v;
  };
  Particles p;
  p.reserve(frame.rows.size());
  for (const auto& row : frame.rows) {
    const double d = (by_diameter ? 1.0 : 2.0) * row[diameter];
    const double density = has_mass ? row[mass] / (pi / 6.0 * d * d * d) : unit_mass_density;
    const std::size_t i = p.add(static_cast<std::int64_t>(integer(row[id], "id", -9.2e18, 9.2e18)),
                                d, density, vec(row, *x));
    if (image) {
      const Vec3 n = vec(row, *image);
      for (int k = 0; k < 3; ++k)
        p.image[i][k] = static_cast<int>(integer(n[k], "ix iy iz", -2147483648.0, 2147483647.0));
    }
    if (velocity) p.velocity[i] = vec(row, *velocity);
    if (omega) p.omega[i] = vec(row, *omega);
    if (force) p.force[i] = vec(row, *force);
    if (torque) p.torque[i] = vec(row, *torque);
  }
  return p;
}

}  // namespace flowarrest
