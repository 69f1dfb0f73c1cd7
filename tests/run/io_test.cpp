// Checkpoints (round trip, and each kind of damage gives its error), the time-series writer and
// reader (cut back on resume), and snapshot dumps read back by the project's reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/errors.hpp"
#include "io/snapshot_dump.hpp"
#include "run/checkpoint.hpp"
#include "run/protocol.hpp"
#include "run/timeseries.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {

// A short run of 120 spheres, far enough for contacts, springs and a moving cell.
Protocol small_protocol() {
  RunConfig c = test::config_from(
      "[system]\nn = 120\nseed = 5\n[initial]\nvolume_fraction = 0.3\n[stress]\ntau_ratio = 0.5\n"
      "[run]\nt_max = 40\n");
  Protocol p(c);
  p.run({}, nullptr);
  return p;
}

std::string error_of_reading(const std::string& path) {
  try {
    read_checkpoint(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "checkpoint");
    EXPECT_EQ(e.value(), path);
    return e.what();
  }
  ADD_FAILURE() << "no error reading " << path;
  return "";
}

TEST(Checkpoint, RoundTripIsExact) {
  test::ScratchDir dir;
  Protocol p = small_protocol();
  ASSERT_GT(p.simulation().contact_sums().contacts, 0u);
  ASSERT_GT(p.simulation().history().nonzero(), 0u);
  const Checkpoint c = p.checkpoint(1234);
  write_checkpoint(dir / "a.bin", c);
  const Checkpoint r = read_checkpoint(dir / "a.bin");
  EXPECT_EQ(r.config_toml, c.config_toml);
  EXPECT_EQ(r.timeseries_bytes, 1234u);
  EXPECT_EQ(r.state.step, c.state.step);
  EXPECT_EQ(r.state.box.h(), c.state.box.h());
  EXPECT_EQ(r.state.particles.position, c.state.particles.position);
  EXPECT_EQ(r.state.particles.force, c.state.particles.force);
  EXPECT_EQ(r.internals.springs, c.internals.springs);
  EXPECT_EQ(r.internals.neighbors.list.partner, c.internals.neighbors.list.partner);
  ASSERT_TRUE(r.internals.cell);
  EXPECT_EQ(r.internals.cell->cell_velocity, c.internals.cell->cell_velocity);
  EXPECT_EQ(r.protocol.arrest.intervals, c.protocol.arrest.intervals);
  // Written again, the same bytes.
  write_checkpoint(dir / "b.bin", r);
  EXPECT_EQ(test::file_bytes(dir / "a.bin"), test::file_bytes(dir / "b.bin"));
}

TEST(Checkpoint, DamageIsReportedClearly) {
  test::ScratchDir dir;
  Protocol p = small_protocol();
  write_checkpoint(dir / "good.bin", p.checkpoint(0));
  const std::string good = test::file_bytes(dir / "good.bin");

  test::write_text(dir / "text.bin", "[contact]\nmu_s = 1\n");
  EXPECT_NE(error_of_reading(dir / "text.bin").find("not a flowarrest checkpoint"),
            std::string::npos);

  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  test::write_text(dir / "flipped.bin", flipped);
  EXPECT_NE(error_of_reading(dir / "flipped.bin").find("checksum"), std::string::npos);

  test::write_text(dir / "short.bin", good.substr(0, good.size() - 100));
  EXPECT_NE(error_of_reading(dir / "short.bin").find("truncated"), std::string::npos);

  std::string version = good;
  version[std::string("FLOWARREST-CHECKPOINT\n").size()] = 99;
  test::write_text(dir / "version.bin", version);
  EXPECT_NE(error_of_reading(dir / "version.bin").find("format version 99"), std::string::npos);

  EXPECT_NE(error_of_reading(dir / "missing.bin").find("cannot be read"), std::string::npos);

  // Consistent hash, inconsistent contents.
  Checkpoint bad = p.checkpoint(0);
  bad.state.particles.mass.pop_back();
  write_checkpoint(dir / "sizes.bin", bad);
  EXPECT_NE(error_of_reading(dir / "sizes.bin").find("masses has"), std::string::npos);
  Checkpoint duplicate = p.checkpoint(0);
  duplicate.state.particles.id[1] = duplicate.state.particles.id[0];
  write_checkpoint(dir / "ids.bin", duplicate);
  EXPECT_NE(error_of_reading(dir / "ids.bin").find("duplicate particle ids"), std::string::npos);
}

TEST(TimeSeries, WritesReadsAndCutsBack) {
  test::ScratchDir dir;
  Protocol p = small_protocol();
  const Row row = p.measure_row();
  std::uint64_t after_one = 0;
  {
    TimeSeriesWriter w = TimeSeriesWriter::create(dir / "ts.csv");
    w.append(row);
    after_one = w.bytes();
    w.append(row);
    w.sync();
    EXPECT_EQ(w.bytes(), std::filesystem::file_size(dir / "ts.csv"));
  }
  TimeSeries ts = read_timeseries(dir / "ts.csv");
  EXPECT_EQ(ts.columns, timeseries_columns());
  ASSERT_EQ(ts.rows.size(), 2u);
  EXPECT_EQ(ts.rows[0][ts.column("step")], static_cast<double>(row.step));
  EXPECT_NEAR(ts.rows[0][ts.column("phi")], row.m.volume_fraction, 1e-9 * row.m.volume_fraction);
  EXPECT_NEAR(ts.rows[0][ts.column("mu")], row.m.stress.ratio, 1e-9 * std::abs(row.m.stress.ratio));
  {
    TimeSeriesWriter w = TimeSeriesWriter::resume(dir / "ts.csv", after_one);
    w.sync();
  }
  EXPECT_EQ(read_timeseries(dir / "ts.csv").rows.size(), 1u);
  EXPECT_THROW(TimeSeriesWriter::resume(dir / "ts.csv", after_one + 1), InputError);
  EXPECT_THROW(TimeSeriesWriter::resume(dir / "none.csv", 0), InputError);
}

TEST(TimeSeries, EveryColumnIsDocumentedAndTheTableGivesTheHeader) {
  const std::string doc = test::file_bytes(FLOWARREST_DOCS_DIR "/run.md");
  ASSERT_FALSE(doc.empty()) << "docs/run.md not found";
  const auto& table = timeseries_column_table();
  ASSERT_EQ(table.size(), timeseries_columns().size());
  for (std::size_t k = 0; k < table.size(); ++k) {
    EXPECT_EQ(timeseries_columns()[k], table[k].name);
    EXPECT_NE(doc.find(std::string("| `") + table[k].name + "` | " + table[k].unit + " |"),
              std::string::npos)
        << table[k].name << " is not in docs/run.md's table (flowarrest columns)";
  }
}

TEST(SnapshotDump, ReadsBackWithTheProjectsReader) {
  test::ScratchDir dir;
  Protocol p = small_protocol();
  const State& s = p.simulation().state();
  ASSERT_NE(s.box.xy(), 0.0);
  write_particle_dump(dir / "p.dump", s.step, s.box, s.particles);
  const ContactNetwork& network = p.contact_network();
  ASSERT_GT(network.size(), 0u);
  write_contact_dump(dir / "c.dump", s.step, s.box, s.particles, network);

  const auto frames = read_lammps_dump(dir / "p.dump");
  ASSERT_EQ(frames.size(), 1u);
  const DumpFrame& f = frames[0];
  EXPECT_FALSE(f.local);
  EXPECT_EQ(f.timestep, s.step);
  EXPECT_LT((f.box.h() - s.box.h()).cwiseAbs().maxCoeff(), 1e-13 * s.box.lx());
  EXPECT_LT((f.box.origin() - s.box.origin()).cwiseAbs().maxCoeff(), 1e-13 * s.box.lx());
  const Particles r = particles_from_dump(f);
  ASSERT_EQ(r.size(), s.particles.size());
  EXPECT_EQ(r.id, s.particles.id);
  EXPECT_EQ(r.diameter, s.particles.diameter);  // shortest round-trip numbers: exact
  EXPECT_EQ(r.position, s.particles.position);
  EXPECT_EQ(r.image, s.particles.image);
  EXPECT_EQ(r.velocity, s.particles.velocity);
  EXPECT_EQ(r.omega, s.particles.omega);
  EXPECT_EQ(r.force, s.particles.force);
  EXPECT_EQ(r.torque, s.particles.torque);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r.mass[i], s.particles.mass[i], 1e-14 * s.particles.mass[i]);
  }

  const auto local = read_lammps_dump(dir / "c.dump");
  ASSERT_EQ(local.size(), 1u);
  const DumpFrame& c = local[0];
  EXPECT_TRUE(c.local);
  ASSERT_EQ(c.rows.size(), network.size());
  for (std::size_t k = 0; k < network.size(); ++k) {
    EXPECT_EQ(c.rows[k][c.column("id1")], static_cast<double>(s.particles.id[network.i[k]]));
    EXPECT_EQ(c.rows[k][c.column("id2")], static_cast<double>(s.particles.id[network.j[k]]));
    EXPECT_EQ(c.rows[k][c.column("fn")], network.normal_force[k]);
    EXPECT_EQ(c.rows[k][c.column("fx")], network.force(k).x());
    EXPECT_EQ(c.rows[k][c.column("bz")], network.branch[k].z());
  }
}

}  // namespace
}  // namespace flowarrest
