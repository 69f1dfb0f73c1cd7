#include "io/lammps_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <vector>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace flowarrest {
namespace {

std::string strip_comment(const std::string& line) {
  const auto hash = line.find('#');
  std::string s = hash == std::string::npos ? line : line.substr(0, hash);
  const auto first = s.find_first_not_of(" \t\r\f\v");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\f\v");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw InputError("data file", path, "cannot be opened");
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_number_;
    // getline reached the end of the file without a newline: the last line is unterminated.
    unterminated_ = in_.eof();
    return true;
  }
  // A file cut short ends inside its last line (the writer, LAMMPS and editors end every line
  // with a newline), which may still parse: "0.25" cut to "0.2" is a number, and a line of 10
  // columns cut after the 7th is a valid line without image flags.
  void refuse_unterminated(const std::string& field, const std::string& body) const {
    if (unterminated_) {
      fail(field, body,
           "the file ends inside this line (no newline after it): it was cut short? (if the "
           "line is complete, end it with a newline)");
    }
  }
  [[noreturn]] void fail(const std::string& field, const std::string& value,
                         const std::string& why) const {
    throw InputError(fmt::format("{}:{}: {}", path_, line_number_, field), value, why);
  }
  double number(const std::string& word, const std::string& field) const {
    // strtod rather than std::stod: stod throws on underflow, which would reject the subnormal
    // numbers that the writer itself writes (overflow still fails, as it gives inf).
    char* end = nullptr;
    const double value = std::strtod(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(value)) {
      fail(field, word, "is not a finite number");
    }
    return value;
  }
  long long integer(const std::string& word, const std::string& field) const {
    std::size_t used = 0;
    long long value = 0;
    try {
      value = std::stoll(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != word.size()) fail(field, word, "is not an integer");
    return value;
  }

 private:
  std::string path_;
  std::ifstream in_;
  int line_number_ = 0;
  bool unterminated_ = false;
};

struct AtomLine {
  std::int64_t id;
  double diameter, density;
  Vec3 position;
  IVec3 image = IVec3::Zero();
};

struct VelocityLine {
  Vec3 velocity, omega;
};

}  // namespace

DataFileState read_lammps_data(const std::string& path) {
  Reader reader(path);
  std::string line;
  reader.next(line);  // title
  long long atoms = -1;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  bool have[3] = {false, false, false};
  double xy = 0.0, xz = 0.0, yz = 0.0;
  std::vector<AtomLine> atom_lines;
  std::map<std::int64_t, VelocityLine> velocities;

  auto read_section = [&](const std::string& name, auto&& parse) {
    if (atoms < 0) reader.fail(name, "before 'atoms'", "the header must give the atom count first");
    long long done = 0;
    while (done < atoms) {
      if (!reader.next(line))
        reader.fail(name, fmt::format("{} of {} lines", done, atoms), "file ends early");
      const std::string body = strip_comment(line);
      if (body.empty()) continue;
      reader.refuse_unterminated(name + " line", body);
      parse(split(body));
      ++done;
    }
  };

  while (reader.next(line)) {
    const std::string body = strip_comment(line);
    if (body.empty()) continue;
    reader.refuse_unterminated("line", body);
    const auto words = split(body);
    if (words.size() >= 2 && words[1] == "atoms" && words.size() == 2) {
      atoms = reader.integer(words[0], "atoms");
      if (atoms < 1) reader.fail("atoms", words[0], "need at least one atom");
    } else if (words.size() == 3 && words[1] == "atom" && words[2] == "types") {
      reader.integer(words[0], "atom types");
    } else if (words.size() == 4 && words[3].size() == 3 && words[3][1] == 'h' &&
               words[2].size() == 3 && words[2][1] == 'l') {
      const int k = words[2][0] - 'x';
      if (k < 0 || k > 2 || words[2].substr(1) != "lo" || words[3].substr(1) != "hi") {
        reader.fail("header", body, "unrecognised box line");
      }
      lo[k] = reader.number(words[0], words[2]);
      hi[k] = reader.number(words[1], words[3]);
      if (!(hi[k] > lo[k])) reader.fail(words[3], words[1], "must exceed " + words[2]);
      have[k] = true;
    } else if (words.size() == 6 && words[3] == "xy" && words[4] == "xz" && words[5] == "yz") {
      xy = reader.number(words[0], "xy");
      xz = reader.number(words[1], "xz");
      yz = reader.number(words[2], "yz");
    } else if (words[0] == "Atoms") {
      if (words.size() > 1 && words[1] != "sphere") {
        reader.fail("Atoms style", words[1], "only atom_style sphere is supported");
      }
      // Every line has the image flags or none does (as LAMMPS requires): a line of a file with
      // them that lacks them lost its end.
      std::size_t columns = 0;
      read_section("Atoms", [&](const std::vector<std::string>& w) {
        if (w.size() != 7 && w.size() != 10) {
          reader.fail("Atoms line", std::to_string(w.size()) + " fields",
                      "expected 'id type diameter density x y z [ix iy iz]'");
        }
        if (columns == 0) columns = w.size();
        if (w.size() != columns) {
          reader.fail("Atoms line", std::to_string(w.size()) + " fields",
                      fmt::format("the section's first line has {} (every line gives the image "
                                  "flags ix iy iz or none does)",
                                  columns));
        }
        AtomLine a;
        a.id = reader.integer(w[0], "atom id");
        a.diameter = reader.number(w[2], "diameter");
        a.density = reader.number(w[3], "density");
        a.position =
            Vec3(reader.number(w[4], "x"), reader.number(w[5], "y"), reader.number(w[6], "z"));
        if (w.size() == 10) {
          a.image = IVec3(static_cast<int>(reader.integer(w[7], "ix")),
                          static_cast<int>(reader.integer(w[8], "iy")),
                          static_cast<int>(reader.integer(w[9], "iz")));
        }
        atom_lines.push_back(a);
      });
    } else if (words[0] == "Velocities") {
      read_section("Velocities", [&](const std::vector<std::string>& w) {
        if (w.size() != 7) {
          reader.fail("Velocities line", std::to_string(w.size()) + " fields",
                      "expected 'id vx vy vz wx wy wz'");
        }
        const auto id = reader.integer(w[0], "atom id");
        velocities[id] = {
            Vec3(reader.number(w[1], "vx"), reader.number(w[2], "vy"), reader.number(w[3], "vz")),
            Vec3(reader.number(w[4], "wx"), reader.number(w[5], "wy"), reader.number(w[6], "wz"))};
      });
    } else if (words[0] == "Masses") {
      reader.fail("section", "Masses", "atom_style sphere takes masses from diameter and density");
    } else {
      reader.fail("line", body,
                  "not understood (supported: atoms, atom types, box, tilt, Atoms, Velocities)");
    }
  }
  if (atoms < 0) throw InputError(path, "no 'atoms' line", "not a LAMMPS data file");
  if (!have[0] || !have[1] || !have[2])
    throw InputError(path, "box", "xlo xhi, ylo yhi and zlo zhi are all needed");
  if (atom_lines.size() != static_cast<std::size_t>(atoms)) {
    throw InputError(path, "Atoms section", "missing (or shorter than the atom count)");
  }

  std::sort(atom_lines.begin(), atom_lines.end(),
            [](const AtomLine& a, const AtomLine& b) { return a.id < b.id; });
  for (std::size_t k = 1; k < atom_lines.size(); ++k) {
    if (atom_lines[k].id == atom_lines[k - 1].id) {
      throw InputError(path + ": atom id", std::to_string(atom_lines[k].id), "appears twice");
    }
  }
  DataFileState state{Box::from_lammps(lo, hi - lo, xy, xz, yz), Particles{}};
  state.particles.reserve(atom_lines.size());
  for (const AtomLine& a : atom_lines) {
    const std::size_t i = state.particles.add(a.id, a.diameter, a.density, a.position);
    state.particles.image[i] = a.image;
    if (const auto v = velocities.find(a.id); v != velocities.end()) {
      state.particles.velocity[i] = v->second.velocity;
      state.particles.omega[i] = v->second.omega;
    }
  }
  if (velocities.size() > 0 && velocities.size() != atom_lines.size()) {
    throw InputError(path + ": Velocities", std::to_string(velocities.size()) + " lines",
                     "must list every atom once");
  }
  for (const auto& [id, v] : velocities) {
    if (!std::binary_search(state.particles.id.begin(), state.particles.id.end(), id)) {
      throw InputError(path + ": Velocities atom id", std::to_string(id), "is not an atom");
    }
  }
  return state;
}

void write_lammps_data(const std::string& path, const Box& box, const Particles& p,
                       const std::string& title) {
  write_file_atomically(path, [&](std::ostream& out) {
    const Vec3 lo = box.origin();
    out << title << "\n\n";
    out << fmt::format("{} atoms\n1 atom types\n\n", p.size());
    out << fmt::format("{:.17g} {:.17g} xlo xhi\n", lo.x(), lo.x() + box.lx());
    out << fmt::format("{:.17g} {:.17g} ylo yhi\n", lo.y(), lo.y() + box.ly());
    out << fmt::format("{:.17g} {:.17g} zlo zhi\n", lo.z(), lo.z() + box.lz());
    out << fmt::format("{:.17g} {:.17g} {:.17g} xy xz yz\n", box.xy(), box.xz(), box.yz());
    out << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec3 r = p.position[i];
      IVec3 image = p.image[i];
      box.wrap(r, image);
      out << fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {}\n", p.id[i],
                         p.diameter[i], p.density[i], r.x(), r.y(), r.z(), image.x(), image.y(),
                         image.z());
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3& v = p.velocity[i];
      const Vec3& w = p.omega[i];
      out << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], v.x(),
                         v.y(), v.z(), w.x(), w.y(), w.z());
    }
  });
}

}  // namespace flowarrest
