// The particle snapshot of a run (a LAMMPS dump with a tilted triclinic cell) read by LAMMPS'
// read_dump: LAMMPS takes the cell from the dump's BOX BOUNDS and the positions, images and
// velocities from its columns, and writes them back; they must agree with the state that was
// dumped. Needs `lmp` (label lammps).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../lammps/lammps_runner.hpp"
#include "io/lammps_data.hpp"
#include "io/snapshot_dump.hpp"
#include "run/protocol.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {

TEST(DumpLammps, ReadDumpGivesTheDumpedState) {
  const std::string lmp = lammps::find_lmp();
  ASSERT_FALSE(lmp.empty()) << "LAMMPS (lmp) not found; set FLOWARREST_LMP";
  // A dense sheared state with a tilted cell.
  const RunConfig config = test::config_from(
      "[system]\nn = 300\nseed = 8\n[stress]\ntau_ratio = 0.6\n[run]\nt_max = 1000\n");
  Protocol protocol(config);
  protocol.run({}, nullptr);
  const State& s = protocol.simulation().state();
  ASSERT_GT(std::abs(s.box.xy()), 0.05 * s.box.lx());

  lammps::TempDir dir("flowarrest-dump-lammps");
  write_particle_dump((dir / "snapshot.dump").string(), s.step, s.box, s.particles);
  // A data file with another cell and other positions: read_dump must replace both.
  Particles moved = s.particles;
  for (Vec3& r : moved.position) r = Vec3(1.0, 2.0, 3.0);
  for (Vec3& v : moved.velocity) v.setZero();
  write_lammps_data(
      (dir / "start.data").string(),
      Box::from_lammps(s.box.origin(), Vec3(s.box.lx(), s.box.ly(), s.box.lz()), 0.0, 0.0, 0.0),
      moved);
  const std::string script = fmt::format(R"lmp(units lj
atom_style sphere
dimension 3
boundary p p p
box tilt large
read_data start.data
change_box all triclinic
read_dump snapshot.dump {} x y z vx vy vz ix iy iz box yes replace yes
print "BOX $(xlo:%.17g) $(xhi:%.17g) $(ylo:%.17g) $(yhi:%.17g) $(zlo:%.17g) $(zhi:%.17g) $(xy:%.17g) $(xz:%.17g) $(yz:%.17g)" file box.txt
write_dump all custom back.dump id x y z ix iy iz vx vy vz modify sort id format float %.17g
)lmp",
                                         s.step);
  const lammps::LmpRun result = lammps::run_lmp(lmp, dir.path(), script);
  if (result.exit_code != 0) dir.keep();
  ASSERT_EQ(result.exit_code, 0) << result.log_tail;

  const auto box = lammps::read_keyed_values(dir / "box.txt").at("BOX");
  ASSERT_EQ(box.size(), 9u);
  const double scale = s.box.lx();
  const Vec3 lo = s.box.origin();
  EXPECT_NEAR(box[0], lo.x(), 1e-13 * scale);
  EXPECT_NEAR(box[1], lo.x() + s.box.lx(), 1e-13 * scale);
  EXPECT_NEAR(box[2], lo.y(), 1e-13 * scale);
  EXPECT_NEAR(box[3], lo.y() + s.box.ly(), 1e-13 * scale);
  EXPECT_NEAR(box[4], lo.z(), 1e-13 * scale);
  EXPECT_NEAR(box[5], lo.z() + s.box.lz(), 1e-13 * scale);
  EXPECT_NEAR(box[6], s.box.xy(), 1e-13 * scale);
  EXPECT_NEAR(box[7], s.box.xz(), 1e-13 * scale);
  EXPECT_NEAR(box[8], s.box.yz(), 1e-13 * scale);

  const auto frames = lammps::read_dump(dir / "back.dump");
  ASSERT_EQ(frames.size(), 1u);
  const lammps::DumpFrame& f = frames[0];
  ASSERT_EQ(f.rows.size(), s.particles.size());
  const Box lammps_box = Box::from_lammps(Vec3(box[0], box[2], box[4]),
                                          Vec3(box[1] - box[0], box[3] - box[2], box[5] - box[4]),
                                          box[6], box[7], box[8]);
  double position_error = 0.0, velocity_error = 0.0;
  const auto ids = f.values("id");
  const auto x = f.vectors("x", "y", "z");
  const auto n = f.vectors("ix", "iy", "iz");
  const auto v = f.vectors("vx", "vy", "vz");
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::size_t i = 0;
    while (i < s.particles.size() && static_cast<double>(s.particles.id[i]) != ids[k]) ++i;
    ASSERT_LT(i, s.particles.size()) << "id " << ids[k];
    // Unwrapped positions, so that a sphere on the cell's boundary may be wrapped either way.
    const Vec3 ours = s.particles.position[i] + s.box.image_shift(s.particles.image[i]);
    const Vec3 theirs =
        x[k] + lammps_box.image_shift(IVec3(static_cast<int>(n[k].x()), static_cast<int>(n[k].y()),
                                            static_cast<int>(n[k].z())));
    position_error = std::max(position_error, (ours - theirs).cwiseAbs().maxCoeff());
    velocity_error =
        std::max(velocity_error, (v[k] - s.particles.velocity[i]).cwiseAbs().maxCoeff());
  }
  RecordProperty("measured", fmt::format("unwrapped positions to {:.2e}, velocities to {:.2e}",
                                         position_error, velocity_error));
  EXPECT_LT(position_error, 1e-11 * scale);
  EXPECT_EQ(velocity_error, 0.0);
}

}  // namespace
}  // namespace flowarrest
