#include "run/checkpoint.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <string_view>
#include <type_traits>
#include <utility>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace flowarrest {
namespace {

constexpr std::string_view magic = "FLOWARREST-CHECKPOINT\n";
constexpr std::uint32_t byte_order_mark = 0x01020304;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(IVec3) == 3 * sizeof(int), "IVec3 must be three packed ints");
static_assert(sizeof(Mat3) == 9 * sizeof(double), "Mat3 must be nine packed doubles");

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// The two directions of the format. Each persisted type is described once, by a transfer()
// below that names its fields in file order; with a Writer it appends them, with a Reader it
// reads them back into the same fields, so the writer and the reader cannot drift apart.
class Writer {
 public:
  static constexpr bool reading = false;
  static constexpr std::uint64_t any = ~std::uint64_t{0};
  template <class T>
  void pod(const T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&x, sizeof(T));
  }
  void flag(const bool& x) { pod<std::uint8_t>(x ? 1 : 0); }
  void count(const std::uint64_t& x) { pod(x); }
  template <class E>
  void enumeration(const E& x, E /*last*/, const char* /*what*/) {
    pod(static_cast<std::uint8_t>(x));
  }
  void mat(const Mat3& m) { bytes(m.data(), sizeof(Mat3)); }
  void vec(const Vec3& v) { bytes(v.data(), sizeof(Vec3)); }
  template <class T>
  void array(const std::vector<T>& v, std::uint64_t /*expected_size*/, const char* /*what*/) {
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_.append(s);
  }
  // A flag, then the value (a default one when absent, so that the layout is fixed).
  template <class T, class Transfer>
  void optional(const std::optional<T>& x, Transfer transfer) {
    flag(x.has_value());
    const T value = x.value_or(T{});
    transfer(*this, value);
  }
  // The count, then each record.
  template <class Sequence, class Transfer>
  void records(const Sequence& items, std::size_t /*record_bytes*/, const char* /*what*/,
               Transfer transfer) {
    pod<std::uint64_t>(items.size());
    for (const auto& item : items) transfer(*this, item);
  }
  const std::string& bytes() const { return out_; }

 private:
  void bytes(const void* data, std::size_t size) {
    out_.append(static_cast<const char*>(data), size);
  }
  std::string out_;
};

class Reader {
 public:
  static constexpr bool reading = true;
  static constexpr std::uint64_t any = ~std::uint64_t{0};
  Reader(std::string_view bytes, const std::string& path) : in_(bytes), path_(path) {}
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("checkpoint", path_, why);
  }
  template <class T>
  void pod(T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    take(&x, sizeof(T));
  }
  void flag(bool& x) {
    std::uint8_t b = 0;
    pod(b);
    x = b != 0;
  }
  void count(std::uint64_t& x) { pod(x); }
  template <class E>
  void enumeration(E& x, E last, const char* what) {
    std::uint8_t b = 0;
    pod(b);
    if (b > static_cast<std::uint8_t>(last)) fail(fmt::format("bad {} {}", what, b));
    x = static_cast<E>(b);
  }
  void mat(Mat3& m) { take(m.data(), sizeof(Mat3)); }
  void vec(Vec3& v) { take(v.data(), sizeof(Vec3)); }
  template <class T>
  void array(std::vector<T>& v, std::uint64_t expected_size, const char* what) {
    std::uint64_t n = 0;
    pod(n);
    if (expected_size != any && n != expected_size) {
      fail(fmt::format("{} has {} entries, expected {}", what, n, expected_size));
    }
    if (n > remaining() / sizeof(T)) fail(fmt::format("truncated in {}", what));
    v.resize(n);
    if (n > 0) take(static_cast<void*>(v.data()), n * sizeof(T));
  }
  void text(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    need(n);
    s = std::string(in_.substr(at_, n));
    at_ += n;
  }
  template <class T, class Transfer>
  void optional(std::optional<T>& x, Transfer transfer) {
    bool present = false;
    flag(present);
    T value{};
    transfer(*this, value);
    if (present) {
      x = value;
    } else {
      x.reset();
    }
  }
  template <class Sequence, class Transfer>
  void records(Sequence& items, std::size_t record_bytes, const char* what, Transfer transfer) {
    std::uint64_t n = 0;
    pod(n);
    // A count beyond what is left is a corrupt file, not an allocation.
    if (n > remaining() / record_bytes) fail(fmt::format("truncated in {}", what));
    items.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      typename Sequence::value_type item;
      transfer(*this, item);
      items.push_back(item);
    }
  }
  bool done() const { return at_ == in_.size(); }
  std::size_t remaining() const { return in_.size() - at_; }

 private:
  void need(std::uint64_t n) const {
    if (n > in_.size() - at_) fail("truncated");
  }
  void take(void* data, std::size_t size) {
    need(size);
    std::memcpy(data, in_.data() + at_, size);
    at_ += size;
  }
  std::string_view in_;
  std::size_t at_ = 0;
  std::string path_;
};

// A reader's check of what it has just read (the writer's data passes by construction).
template <class Io>
void require(Io& io, bool ok, const std::string& why) {
  if constexpr (Io::reading) {
    if (!ok) io.fail(why);
  }
}

// const-ness follows the direction: the Writer sees const records, the Reader mutable ones.
template <class Io, class T>
using Record = std::conditional_t<Io::reading, T, const T>;

template <class Io>
void transfer(Io& io, Record<Io, Box>& box) {
  Mat3 h = box.h();
  Vec3 origin = box.origin();
  io.mat(h);
  io.vec(origin);
  if constexpr (Io::reading) {
    try {
      box = Box(h, origin);
    } catch (const InputError& e) {
      io.fail(std::string("bad cell: ") + e.what());
    }
  }
}

template <class Io>
void transfer(Io& io, Record<Io, Particles>& p) {
  io.array(p.id, Io::any, "ids");
  const std::uint64_t n = p.id.size();
  require(io, n > 0, "no particles");
  io.array(p.diameter, n, "diameters");
  io.array(p.radius, n, "radii");
  io.array(p.density, n, "densities");
  io.array(p.mass, n, "masses");
  io.array(p.inertia, n, "moments of inertia");
  io.array(p.position, n, "positions");
  io.array(p.image, n, "images");
  io.array(p.velocity, n, "velocities");
  io.array(p.omega, n, "angular velocities");
  io.array(p.force, n, "forces");
  io.array(p.torque, n, "torques");
  if constexpr (Io::reading) {
    require(io, std::set<std::int64_t>(p.id.begin(), p.id.end()).size() == n,
            "duplicate particle ids");
  }
}

template <class Io>
void transfer(Io& io, Record<Io, NeighborList::Snapshot>& nb, std::uint64_t n) {
  io.array(nb.list.row_start, n + 1, "neighbour-list rows");
  io.array(nb.list.partner, Io::any, "neighbour-list partners");
  io.array(nb.list.image, nb.list.partner.size(), "neighbour-list images");
  io.array(nb.built_positions, n, "neighbour-list build positions");
  io.mat(nb.built_h_inv);
  io.pod(nb.max_contact);
  io.count(nb.builds);
  if constexpr (Io::reading) {
    const PairList& list = nb.list;
    bool ordered = list.row_start.front() == 0 && list.row_start.back() == list.partner.size();
    for (std::size_t i = 0; i < n; ++i)
      ordered = ordered && list.row_start[i] <= list.row_start[i + 1];
    require(io, ordered, "inconsistent neighbour list");
    for (std::uint32_t j : list.partner) require(io, j < n, "neighbour-list partner out of range");
  }
}

// The springs, each preceded in the file by the ids of its pair, which the reader checks against
// the list: a spring is never attached to another pair.
template <class Io>
void transfer_springs(Io& io, Record<Io, std::vector<Vec3>>& springs, const PairList& list,
                      const Particles& p) {
  std::vector<std::int64_t> pair_ids;
  if constexpr (!Io::reading) {
    pair_ids.reserve(2 * list.pairs());
    for (std::size_t i = 0; i < list.rows(); ++i) {
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
        pair_ids.push_back(p.id[i]);
        pair_ids.push_back(p.id[list.partner[k]]);
      }
    }
  }
  io.array(pair_ids, 2 * list.partner.size(), "spring pair ids");
  if constexpr (Io::reading) {
    for (std::size_t i = 0, slot = 0; i < list.rows(); ++i) {
      for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k, ++slot) {
        if (pair_ids[2 * slot] != p.id[i] || pair_ids[2 * slot + 1] != p.id[list.partner[k]]) {
          io.fail(fmt::format(
              "spring {} belongs to particles {} and {}, but the list has {} and {}", slot,
              pair_ids[2 * slot], pair_ids[2 * slot + 1], p.id[i], p.id[list.partner[k]]));
        }
      }
    }
  }
  io.array(springs, list.partner.size(), "springs");
}

template <class Io>
void transfer(Io& io, Record<Io, StressControlledIntegrator::Snapshot>& k) {
  io.count(k.particles);
  io.vec(k.fixed_point);
  io.mat(k.cell_velocity);
  io.pod(k.mtk_rate);
  io.mat(k.reference_h);
  io.pod(k.reference_volume);
  io.mat(k.reference_stress);
  io.mat(k.internal_stress);
  io.mat(k.kinetic_tensor);
  io.mat(k.velocity_gradient_integral);
  io.pod(k.elapsed_time);
  io.count(k.steps);
  io.flag(k.ready);
}

template <class Io>
void transfer(Io& io, Record<Io, Simulation::Internals>& in, const Particles& p) {
  transfer(io, in.neighbors, p.id.size());
  transfer_springs(io, in.springs, in.neighbors.list, p);
  io.mat(in.sums.virial);
  io.pod(in.sums.elastic_energy);
  io.count(in.sums.contacts);
  io.count(in.last_sort_step);
  io.flag(in.sorted_once);
  io.count(in.flips);
  io.optional(in.cell, [](auto& io2, auto& k) { transfer(io2, k); });
  require(io, !in.cell || in.cell->particles == p.id.size(),
          "cell state for a different particle count");
}

template <class Io>
void transfer(Io& io, Record<Io, IntervalMean>& m) {
  io.pod(m.t_start);
  io.pod(m.t_end);
  io.pod(m.shear_rate);
}

template <class Io>
void transfer(Io& io, Record<Io, WindowRate>& w) {
  io.pod(w.t_start);
  io.pod(w.t_end);
  io.pod(w.shear_rate);
  io.pod(w.volumetric_rate);
}

template <class Io>
void transfer(Io& io, Record<Io, StrainSample>& s) {
  io.pod(s.t);
  io.mat(s.integral);
}

template <class Io>
void transfer(Io& io, Record<Io, ProtocolState>& ps) {
  io.count(ps.rows);
  io.count(ps.last_row_step);
  io.mat(ps.last_row_integral);
  io.enumeration(ps.arrest.outcome, ArrestOutcome::arrested, "arrest outcome");
  io.optional(ps.arrest.t_c, [](auto& io2, auto& t) { io2.pod(t); });
  io.optional(ps.arrest.crossing, [](auto& io2, auto& m) { transfer(io2, m); });
  io.count(ps.arrest.rejected_crossings);
  io.count(ps.arrest.intervals);
  io.pod(ps.arrest.observed_until);
  io.optional(ps.net_arrest.t_arrest, [](auto& io2, auto& t) { io2.pod(t); });
  io.optional(ps.net_arrest.last_window, [](auto& io2, auto& w) { transfer(io2, w); });
  io.records(ps.net_arrest.samples, sizeof(double) + sizeof(Mat3), "the strain window",
             [](auto& io2, auto& sample) { transfer(io2, sample); });
  if constexpr (Io::reading) {
    const auto& samples = ps.net_arrest.samples;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      require(io, samples[k].t > samples[k - 1].t, "strain-window times do not increase");
    }
  }
}

template <class Io>
void transfer(Io& io, Record<Io, RunStats>& stats) {
  io.pod(stats.wall_seconds);
  io.pod(stats.step_seconds);
  io.count(stats.steps);
  io.count(stats.invocations);
}

template <class Io>
void transfer(Io& io, Record<Io, Checkpoint>& c) {
  io.text(c.config_toml);
  io.count(c.state.step);
  transfer(io, c.state.box);
  transfer(io, c.state.particles);
  transfer(io, c.internals, c.state.particles);
  transfer(io, c.protocol);
  transfer(io, c.stats);
  io.count(c.timeseries_bytes);
  require(io, c.protocol.last_row_step <= c.state.step,
          "the output interval starts after the checkpoint's step");
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  Writer w;
  transfer(w, checkpoint);
  const std::string& payload = w.bytes();
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(magic.data(), static_cast<std::streamsize>(magic.size()));
    const std::uint32_t version = checkpoint_format_version;
    const std::uint64_t size = payload.size();
    const std::uint64_t hash = fnv1a(payload);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    out.write(reinterpret_cast<const char*>(&byte_order_mark), sizeof byte_order_mark);
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.write(reinterpret_cast<const char*>(&hash), sizeof hash);
  });
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("checkpoint", path, "cannot be read");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& why) { throw InputError("checkpoint", path, why); };
  const std::size_t header = magic.size() + 4 + 4 + 8;
  if (bytes.size() < magic.size() || std::string_view(bytes).substr(0, magic.size()) != magic) {
    fail("not a flowarrest checkpoint (no magic line)");
  }
  if (bytes.size() < header + 8) fail("truncated header");
  std::uint32_t version = 0, mark = 0;
  std::uint64_t size = 0;
  std::memcpy(&version, bytes.data() + magic.size(), 4);
  std::memcpy(&mark, bytes.data() + magic.size() + 4, 4);
  std::memcpy(&size, bytes.data() + magic.size() + 8, 8);
  if (mark != byte_order_mark) fail("written on a machine of the other byte order");
  if (version != checkpoint_format_version) {
    fail(fmt::format("format version {}; this flowarrest reads version {}", version,
                     checkpoint_format_version));
  }
  if (bytes.size() != header + size + 8) {
    fail(fmt::format("{} bytes, expected {} (truncated or padded)", bytes.size(),
                     header + size + 8));
  }
  const std::string_view payload = std::string_view(bytes).substr(header, size);
  std::uint64_t hash = 0;
  std::memcpy(&hash, bytes.data() + header + size, 8);
  if (hash != fnv1a(payload)) fail("checksum mismatch (the file is corrupt)");
  Reader r(payload, path);
  Checkpoint checkpoint;
  transfer(r, checkpoint);
  if (!r.done()) r.fail("unexpected data after the end");
  return checkpoint;
}

}  // namespace flowarrest
