// LAMMPS data files: bit-exact round trips, errors that name the line and field, atomic writes.
#include "io/lammps_data.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "test_random.hpp"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using test::Random;

class LammpsData : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("flowarrest_lammps_data_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write_text(const std::string& name, const std::vector<std::string>& lines) const {
    std::ofstream out(path(name));
    for (const auto& line : lines) out << line << "\n";
    return path(name);
  }
  std::set<std::string> directory_entries() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.insert(entry.path().filename());
    return names;
  }

  fs::path dir_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A state that exercises the writer: shuffled sparse ids, varied diameters and densities,
// spheres inside the cell (with image flags) and outside it, and velocities with awkward values.
Particles awkward_particles(Random& random, const Box& box, std::size_t n) {
  std::vector<std::int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), 1);
  for (auto& id : ids) id = id * 7919 + (id % 3 == 0 ? 4000000000LL : 0);  // beyond 32 bits too
  std::shuffle(ids.begin(), ids.end(), random.engine());
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside = i % 2 == 0;
    const Vec3 s = inside ? random.vector(0.0, 1.0) : random.vector(-2.5, 3.5);
    const std::size_t k =
        p.add(ids[i], random.uniform(0.9, 1.1), random.uniform(0.5, 3.0), box.cartesian(s));
    p.image[k] = IVec3(random.integer(-9, 9), random.integer(-9, 9), random.integer(-9, 9));
    p.velocity[k] = random.vector(-1.0, 1.0) * std::pow(10.0, random.uniform(-12, 3));
    p.omega[k] = random.vector(-1.0, 1.0) * std::pow(10.0, random.uniform(-300, 300));
  }
  p.velocity[0] = Vec3(-0.0, 0.1, 1.0 / 3.0);
  p.omega[1] = Vec3(std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                    std::numeric_limits<double>::epsilon());
  // Subnormal numbers (a decayed velocity can get there) must read back too.
  p.velocity[2] = Vec3(std::numeric_limits<double>::denorm_min(), -3e-310, 1e-320);
  return p;
}

bool inside_cell(const Box& box, const Vec3& r) {
  const Vec3 s = box.fractional(r);
  return (s.array() >= 0.0).all() && (s.array() < 1.0).all();
}

bool same_bits(double a, double b) {
  return std::signbit(a) == std::signbit(b) && (a == b);
}
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

void expect_round_trip(const Box& box, const Particles& p, const DataFileState& read) {
  EXPECT_TRUE(read.box.h() == box.h()) << read.box.h() << "\n!=\n" << box.h();
  EXPECT_TRUE(read.box.origin() == box.origin());
  ASSERT_EQ(read.particles.size(), p.size());
  std::map<std::int64_t, std::size_t> index_of;
  for (std::size_t i = 0; i < p.size(); ++i) index_of[p.id[i]] = i;
  for (std::size_t k = 0; k < read.particles.size(); ++k) {
    const Particles& q = read.particles;
    ASSERT_TRUE(index_of.count(q.id[k])) << "unknown id " << q.id[k];
    const std::size_t i = index_of[q.id[k]];
    SCOPED_TRACE("id " + std::to_string(q.id[k]));
    EXPECT_TRUE(same_bits(q.diameter[k], p.diameter[i]));
    EXPECT_TRUE(same_bits(q.radius[k], p.radius[i]));
    EXPECT_TRUE(same_bits(q.density[k], p.density[i]));
    EXPECT_TRUE(same_bits(q.mass[k], p.mass[i]));
    EXPECT_TRUE(same_bits(q.inertia[k], p.inertia[i]));
    EXPECT_TRUE(same_bits(q.velocity[k], p.velocity[i])) << q.velocity[k].transpose();
    EXPECT_TRUE(same_bits(q.omega[k], p.omega[i])) << q.omega[k].transpose();
    // Positions are written wrapped: a sphere in the cell comes back bit for bit with its image
    // flags, one outside comes back in the cell with the same unwrapped position.
    EXPECT_TRUE(inside_cell(read.box, q.position[k]));
    if (inside_cell(box, p.position[i])) {
      EXPECT_TRUE(same_bits(q.position[k], p.position[i]));
      EXPECT_EQ(q.image[k], p.image[i]);
    } else {
      const Vec3 before = p.position[i] + box.image_shift(p.image[i]);
      const Vec3 after = q.position[k] + read.box.image_shift(q.image[k]);
      EXPECT_NEAR((after - before).norm(), 0.0, 1e-12 * before.norm());
      EXPECT_NE(q.image[k], p.image[i]);
    }
  }
  // Read back sorted by id.
  EXPECT_TRUE(std::is_sorted(read.particles.id.begin(), read.particles.id.end()));
}

TEST_F(LammpsData, TriclinicStateRoundTripsBitForBit) {
  Random random(41);
  // Origin at zero and centred on zero: hi - lo gives the length back exactly.
  const Vec3 lengths(7.3, 5.1, 9.7);
  const Box boxes[] = {Box::from_lammps(Vec3::Zero(), lengths, 0.6 * 7.3, -0.45 * 7.3, 0.55 * 5.1),
                       Box::from_lammps(-0.5 * lengths, lengths, -2.9, 1.1, -1.7)};
  for (const Box& box : boxes) {
    const Particles p = awkward_particles(random, box, 60);
    write_lammps_data(path("state.data"), box, p, "round trip");
    const DataFileState read = read_lammps_data(path("state.data"));
    expect_round_trip(box, p, read);
    // Writing what was read gives the same file: nothing drifts through repeated round trips.
    write_lammps_data(path("again.data"), read.box, read.particles, "round trip");
    const std::string first = slurp(path("state.data"));
    std::string second = slurp(path("again.data"));
    // The order of the lines may differ (the reader sorts by id); compare as sets of lines.
    auto lines = [](const std::string& text) {
      std::multiset<std::string> set;
      std::istringstream in(text);
      for (std::string line; std::getline(in, line);) set.insert(line);
      return set;
    };
    EXPECT_EQ(lines(first), lines(second));
  }
}

TEST_F(LammpsData, GeneralOriginRoundTripsToRoundOff) {
  // With an arbitrary lo, the file stores hi = lo + lx and the reader takes lx = hi - lo, which
  // for about one cell in eight differs from lx in the last bit: the format holds no more. The
  // origin, the tilts, the spheres and their velocities still come back exactly.
  Random random(42);
  for (int trial = 0; trial < 20; ++trial) {
    const Box box =
        Box::from_lammps(random.vector(-10.0, 10.0), random.vector(5.0, 10.0),
                         random.uniform(-3, 3), random.uniform(-3, 3), random.uniform(-3, 3));
    const Particles p = awkward_particles(random, box, 10);
    write_lammps_data(path("state.data"), box, p);
    const DataFileState read = read_lammps_data(path("state.data"));
    EXPECT_TRUE(read.box.origin() == box.origin());
    EXPECT_EQ(read.box.xy(), box.xy());
    EXPECT_EQ(read.box.xz(), box.xz());
    EXPECT_EQ(read.box.yz(), box.yz());
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(read.box.h()(k, k), box.h()(k, k), 4e-16 * (box.h()(k, k) + 10.0));
    }
    ASSERT_EQ(read.particles.size(), p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      const auto i = std::find(p.id.begin(), p.id.end(), read.particles.id[k]) - p.id.begin();
      EXPECT_TRUE(same_bits(read.particles.velocity[k], p.velocity[i]));
      EXPECT_TRUE(same_bits(read.particles.diameter[k], p.diameter[i]));
      if (inside_cell(box, p.position[i])) {
        EXPECT_TRUE(same_bits(read.particles.position[k], p.position[i]));
      }
    }
  }
}

TEST_F(LammpsData, OverwritesAnExistingFile) {
  Random random(43);
  const Box box = Box::cube(5.0);
  Particles p = awkward_particles(random, box, 3);
  write_lammps_data(path("state.data"), box, p);
  p.velocity[2] = Vec3(4, 5, 6);
  write_lammps_data(path("state.data"), box, p);
  const DataFileState read = read_lammps_data(path("state.data"));
  const auto k = std::find(read.particles.id.begin(), read.particles.id.end(), p.id[2]) -
                 read.particles.id.begin();
  EXPECT_EQ(read.particles.velocity[k], Vec3(4, 5, 6));
  EXPECT_EQ(directory_entries(), std::set<std::string>{"state.data"});
}

TEST_F(LammpsData, WriteIsAtomic) {
  const Box box = Box::cube(5.0);
  Particles p;
  p.add(1, 1.0, 1.0, Vec3(1, 1, 1));
  // Into a directory that does not exist: throws and leaves nothing.
  const std::string missing = path("no_such_directory/state.data");
  EXPECT_ANY_THROW(write_lammps_data(missing, box, p));
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_FALSE(fs::exists(path("no_such_directory")));
  // Onto a path that cannot be replaced (a non-empty directory): throws, leaves the directory as
  // it was and removes the temporary file.
  fs::create_directories(path("occupied"));
  write_text("occupied/keep", {"keep me"});
  const auto before = directory_entries();
  EXPECT_ANY_THROW(write_lammps_data(path("occupied"), box, p));
  EXPECT_EQ(directory_entries(), before);
  EXPECT_TRUE(fs::is_directory(path("occupied")));
  EXPECT_EQ(slurp(path("occupied/keep")), "keep me\n");
}

// A valid file, as lines (line k of the file is element k - 1), to break one way at a time.
std::vector<std::string> valid_file() {
  return {
      "a test state",                                    // 1
      "",                                                // 2
      "2 atoms",                                         // 3
      "1 atom types",                                    // 4
      "",                                                // 5
      "0 4 xlo xhi",                                     // 6
      "0 4.5 ylo yhi",                                   // 7
      "-1 3 zlo zhi   # comment",                        // 8
      "0.5 0 -0.25 xy xz yz",                            // 9
      "",                                                // 10
      "Atoms # sphere",                                  // 11
      "",                                                // 12
      "1 1 1.0 1.9098593171027443 0.5 0.5 0.5 0 0 0",    // 13
      "2 1 0.98 1.9098593171027443 1.5 0.5 0.5 1 -1 2",  // 14
      "",                                                // 15
      "Velocities",                                      // 16
      "",                                                // 17
      "1 0 0 0 0 0 0",                                   // 18
      "2 0.1 0.2 0.3 -1 -2 -3",                          // 19
  };
}

TEST_F(LammpsData, ReadsAHandWrittenFile) {
  const DataFileState s = read_lammps_data(write_text("valid.data", valid_file()));
  EXPECT_EQ(s.box.origin(), Vec3(0, 0, -1));
  EXPECT_EQ(s.box.h().diagonal(), Vec3(4, 4.5, 4));
  EXPECT_EQ(s.box.xy(), 0.5);
  EXPECT_EQ(s.box.xz(), 0.0);
  EXPECT_EQ(s.box.yz(), -0.25);
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles.id[1], 2);
  EXPECT_EQ(s.particles.diameter[1], 0.98);
  EXPECT_EQ(s.particles.image[1], IVec3(1, -1, 2));
  EXPECT_EQ(s.particles.velocity[1], Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.particles.omega[1], Vec3(-1, -2, -3));
  EXPECT_DOUBLE_EQ(s.particles.mass[0], 1.0);  // unit diameter at density 6/pi
}

struct Malformed {
  const char* name;
  std::vector<std::string> lines;
  std::vector<std::string> message_parts;  // each must appear in the error message
};

std::vector<std::string> with_line(std::vector<std::string> lines, int number,
                                   const std::string& text) {
  lines.at(number - 1) = text;
  return lines;
}
std::vector<std::string> without_line(std::vector<std::string> lines, int number) {
  lines.erase(lines.begin() + (number - 1));
  return lines;
}
std::vector<std::string> first_lines(std::vector<std::string> lines, int count) {
  lines.resize(count);
  return lines;
}

TEST_F(LammpsData, MalformedFilesThrowNamingLineAndField) {
  const std::vector<Malformed> cases = {
      // The Atoms section comes before any atom count: the error is at its header, line 10.
      {"missing_atoms_line", without_line(valid_file(), 3), {":10: Atoms", "'atoms'"}},
      {"no_atoms_anywhere", without_line(first_lines(valid_file(), 9), 3), {"no 'atoms' line"}},
      {"no_atoms_section", first_lines(valid_file(), 9), {"Atoms section", "missing"}},
      {"bad_atom_count", with_line(valid_file(), 3, "two atoms"), {":3: atoms", "'two'"}},
      {"bad_diameter",
       with_line(valid_file(), 14, "2 1 0.98x 1.9 1.5 0.5 0.5 1 -1 2"),
       {":14: diameter", "'0.98x'"}},
      {"nan_position",
       with_line(valid_file(), 13, "1 1 1.0 1.9 0.5 nan 0.5 0 0 0"),
       {":13: y", "'nan'"}},
      {"bad_image_flag",
       with_line(valid_file(), 13, "1 1 1.0 1.9 0.5 0.5 0.5 0 0.5 0"),
       {":13: iy", "'0.5'"}},
      {"bad_velocity",
       with_line(valid_file(), 19, "2 0.1 0.2 0.3 -1 --2 -3"),
       {":19: wy", "'--2'"}},
      {"bad_box_number", with_line(valid_file(), 7, "0 4,5 ylo yhi"), {":7: yhi", "'4,5'"}},
      {"bad_tilt", with_line(valid_file(), 9, "0.5 zero -0.25 xy xz yz"), {":9: xz", "'zero'"}},
      {"inverted_box", with_line(valid_file(), 6, "4 0 xlo xhi"), {":6: xhi", "'0'"}},
      {"atoms_fields",
       with_line(valid_file(), 13, "1 1 1.0 1.9 0.5 0.5 0.5 0"),
       {":13: Atoms line", "8 fields"}},
      {"velocities_fields",
       with_line(valid_file(), 18, "1 0 0 0 0 0"),
       {":18: Velocities line", "6 fields"}},
      {"duplicate_id",
       with_line(valid_file(), 14, "1 1 0.98 1.9 1.5 0.5 0.5 1 -1 2"),
       {"atom id", "'1'", "twice"}},
      {"velocities_unknown_id",
       with_line(valid_file(), 19, "3 0.1 0.2 0.3 -1 -2 -3"),
       {"Velocities atom id", "'3'"}},
      {"missing_box_line", without_line(valid_file(), 8), {"'box'", "zlo zhi"}},
      {"atoms_section_short",
       first_lines(valid_file(), 13),
       {"Atoms", "1 of 2 lines", "ends early"}},
      {"unknown_line", with_line(valid_file(), 4, "1 bond types"), {":4: line", "'1 bond types'"}},
      {"other_atom_style",
       with_line(valid_file(), 11, "Atoms atomic"),
       {":11: Atoms style", "'atomic'"}},
      {"masses_section", with_line(valid_file(), 16, "Masses"), {":16: section", "'Masses'"}},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = write_text(std::string(c.name) + ".data", c.lines);
    try {
      read_lammps_data(file);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file), std::string::npos) << message;
      for (const std::string& part : c.message_parts) {
        EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
      }
    }
  }
  EXPECT_THROW(read_lammps_data(path("does_not_exist.data")), InputError);
}

TEST_F(LammpsData, AFileCutShortIsRefusedAtItsLastLine) {
  // Every line of the valid file but the last ends with a newline; the last one is cut.
  auto cut = [&](const std::string& name, std::vector<std::string> lines, const std::string& last) {
    lines.back() = last;
    std::ofstream out(path(name));
    for (std::size_t k = 0; k + 1 < lines.size(); ++k) out << lines[k] << "\n";
    out << last;
    return path(name);
  };
  struct Cut {
    const char* name;
    std::string last;  // the last line, without its newline
    const char* part;  // expected in the message
  };
  // The complete last line is "2 0.1 0.2 0.3 -1 -2 -3" (line 19).
  const std::vector<Cut> cuts = {
      {"digits_cut", "2 0.1 0.2 0.3 -1 -2 -", ":19: wz"},  // a sign without its number
      {"number_cut", "2 0.1 0.2 0.3 -1 -2 -3.2", ":19: Velocities line"},  // -3.25 cut to -3.2
      {"exponent_cut", "2 0.1 0.2 0.3 -1 -2 -3e", ":19: Velocities line"},
      {"columns_cut", "2 0.1 0.2 0.3 -1 -2", ":19: Velocities line"},
  };
  for (const Cut& c : cuts) {
    SCOPED_TRACE(c.name);
    const std::string file = cut(std::string(c.name) + ".data", valid_file(), c.last);
    try {
      read_lammps_data(file);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file + ":19:"), std::string::npos) << message;
      EXPECT_TRUE(message.find("cut short") != std::string::npos ||
                  message.find(c.part) != std::string::npos)
          << message;
    }
  }
  // The same last line with its newline is a complete file.
  auto complete = valid_file();
  complete.back() = "2 0.1 0.2 0.3 -1 -2 -3.2";
  EXPECT_EQ(read_lammps_data(write_text("complete.data", complete)).particles.omega[1].z(), -3.2);
}

TEST_F(LammpsData, AtomLinesAllHaveImageFlagsOrNone) {
  // A file without Velocities, cut after the z of its last atom: 7 columns where the first
  // line has 10. Each line alone would be valid.
  auto lines = first_lines(valid_file(), 14);
  lines[13] = "2 1 0.98 1.9098593171027443 1.5 0.5 0.5";
  const std::string file = write_text("mixed.data", lines);
  try {
    read_lammps_data(file);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file + ":14: Atoms line"), std::string::npos) << message;
    EXPECT_NE(message.find("7 fields"), std::string::npos) << message;
  }
  // Without image flags on every line it is a valid file.
  lines[12] = "1 1 1.0 1.9098593171027443 0.5 0.5 0.5";
  EXPECT_EQ(read_lammps_data(write_text("none.data", lines)).particles.size(), 2u);
}

}  // namespace
}  // namespace flowarrest
