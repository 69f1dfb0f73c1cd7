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

class Writer {
 public:
  template <class T>
  void pod(const T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&x), sizeof(T));
  }
  void mat(const Mat3& m) { out_.append(reinterpret_cast<const char*>(m.data()), sizeof(Mat3)); }
  void vec(const Vec3& v) { out_.append(reinterpret_cast<const char*>(v.data()), sizeof(Vec3)); }
  template <class T>
  void array(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_.append(s);
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& path) : in_(bytes), path_(path) {}
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("checkpoint", path_, why);
  }
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T x;
    std::memcpy(&x, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return x;
  }
  Mat3 mat() {
    need(sizeof(Mat3));
    Mat3 m;
    std::memcpy(m.data(), in_.data() + at_, sizeof(Mat3));
    at_ += sizeof(Mat3);
    return m;
  }
  Vec3 vec() {
    need(sizeof(Vec3));
    Vec3 v;
    std::memcpy(v.data(), in_.data() + at_, sizeof(Vec3));
    at_ += sizeof(Vec3);
    return v;
  }
  template <class T>
  std::vector<T> array(std::uint64_t expected_size, const char* what) {
    const auto n = pod<std::uint64_t>();
    if (expected_size != any && n != expected_size) {
      fail(fmt::format("{} has {} entries, expected {}", what, n, expected_size));
    }
    if (n > (in_.size() - at_) / sizeof(T)) fail(fmt::format("truncated in {}", what));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), in_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  std::string text() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s(in_.substr(at_, n));
    at_ += n;
    return s;
  }
  bool done() const { return at_ == in_.size(); }
  std::size_t remaining() const { return in_.size() - at_; }
  static constexpr std::uint64_t any = ~std::uint64_t{0};

 private:
  void need(std::uint64_t n) const {
    if (n > in_.size() - at_) fail("truncated");
  }
  std::string_view in_;
  std::size_t at_ = 0;
  std::string path_;
};

void write_payload(Writer& w, const Checkpoint& c) {
  w.text(c.config_toml);
  const State& s = c.state;
  w.pod(s.step);
  w.mat(s.box.h());
  w.vec(s.box.origin());
  const Particles& p = s.particles;
  w.array(p.id);
  w.array(p.diameter);
  w.array(p.radius);
  w.array(p.density);
  w.array(p.mass);
  w.array(p.inertia);
  w.array(p.position);
  w.array(p.image);
  w.array(p.velocity);
  w.array(p.omega);
  w.array(p.force);
  w.array(p.torque);

  const Simulation::Internals& in = c.internals;
  const PairList& list = in.neighbors.list;
  w.array(list.row_start);
  w.array(list.partner);
  w.array(list.image);
  w.array(in.neighbors.built_positions);
  w.mat(in.neighbors.built_h_inv);
  w.pod(in.neighbors.max_contact);
  w.pod(in.neighbors.builds);
  // The springs, each with the ids of its pair (checked on reading).
  std::vector<std::int64_t> pair_ids;
  pair_ids.reserve(2 * list.pairs());
  for (std::size_t i = 0; i < list.rows(); ++i) {
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      pair_ids.push_back(p.id[i]);
      pair_ids.push_back(p.id[list.partner[k]]);
    }
  }
  w.array(pair_ids);
  w.array(in.springs);
  w.mat(in.sums.virial);
  w.pod(in.sums.elastic_energy);
  w.pod<std::uint64_t>(in.sums.contacts);
  w.pod(in.last_sort_step);
  w.pod<std::uint8_t>(in.sorted_once);
  w.pod(in.flips);
  w.pod<std::uint8_t>(in.cell.has_value());
  if (in.cell) {
    const auto& k = *in.cell;
    w.pod(k.particles);
    w.vec(k.fixed_point);
    w.mat(k.cell_velocity);
    w.pod(k.mtk_rate);
    w.mat(k.reference_h);
    w.pod(k.reference_volume);
    w.mat(k.reference_stress);
    w.mat(k.internal_stress);
    w.mat(k.kinetic_tensor);
    w.mat(k.velocity_gradient_integral);
    w.pod(k.elapsed_time);
    w.pod(k.steps);
    w.pod<std::uint8_t>(k.ready);
  }

  const ProtocolState& ps = c.protocol;
  w.pod(ps.rows);
  w.pod(ps.last_row_step);
  w.mat(ps.last_row_integral);
  const ArrestStatus& a = ps.arrest;
  w.pod<std::uint8_t>(static_cast<std::uint8_t>(a.outcome));
  w.pod<std::uint8_t>(a.t_c.has_value());
  w.pod(a.t_c.value_or(0.0));
  w.pod<std::uint8_t>(a.crossing.has_value());
  const IntervalMean crossing = a.crossing.value_or(IntervalMean{});
  w.pod(crossing.t_start);
  w.pod(crossing.t_end);
  w.pod(crossing.shear_rate);
  w.pod<std::uint64_t>(a.rejected_crossings);
  w.pod<std::uint64_t>(a.intervals);
  w.pod(a.observed_until);
  const NetStrainState& net = ps.net_arrest;
  w.pod<std::uint8_t>(net.t_arrest.has_value());
  w.pod(net.t_arrest.value_or(0.0));
  w.pod<std::uint8_t>(net.last_window.has_value());
  const WindowRate window = net.last_window.value_or(WindowRate{});
  w.pod(window.t_start);
  w.pod(window.t_end);
  w.pod(window.shear_rate);
  w.pod(window.volumetric_rate);
  w.pod<std::uint64_t>(net.samples.size());
  for (const StrainSample& sample : net.samples) {
    w.pod(sample.t);
    w.mat(sample.integral);
  }

  w.pod(c.stats.wall_seconds);
  w.pod(c.stats.step_seconds);
  w.pod(c.stats.steps);
  w.pod(c.stats.invocations);
  w.pod(c.timeseries_bytes);
}

Checkpoint read_payload(Reader& r) {
  Checkpoint c;
  c.config_toml = r.text();
  State& s = c.state;
  s.step = r.pod<std::uint64_t>();
  const Mat3 h = r.mat();
  const Vec3 origin = r.vec();
  try {
    s.box = Box(h, origin);
  } catch (const InputError& e) {
    r.fail(std::string("bad cell: ") + e.what());
  }
  Particles& p = s.particles;
  p.id = r.array<std::int64_t>(Reader::any, "ids");
  const std::uint64_t n = p.id.size();
  if (n == 0) r.fail("no particles");
  p.diameter = r.array<double>(n, "diameters");
  p.radius = r.array<double>(n, "radii");
  p.density = r.array<double>(n, "densities");
  p.mass = r.array<double>(n, "masses");
  p.inertia = r.array<double>(n, "moments of inertia");
  p.position = r.array<Vec3>(n, "positions");
  p.image = r.array<IVec3>(n, "images");
  p.velocity = r.array<Vec3>(n, "velocities");
  p.omega = r.array<Vec3>(n, "angular velocities");
  p.force = r.array<Vec3>(n, "forces");
  p.torque = r.array<Vec3>(n, "torques");
  if (std::set<std::int64_t>(p.id.begin(), p.id.end()).size() != n)
    r.fail("duplicate particle ids");

  Simulation::Internals& in = c.internals;
  PairList& list = in.neighbors.list;
  list.row_start = r.array<std::uint32_t>(n + 1, "neighbour-list rows");
  list.partner = r.array<std::uint32_t>(Reader::any, "neighbour-list partners");
  list.image = r.array<std::uint8_t>(list.partner.size(), "neighbour-list images");
  in.neighbors.built_positions = r.array<Vec3>(n, "neighbour-list build positions");
  in.neighbors.built_h_inv = r.mat();
  in.neighbors.max_contact = r.pod<double>();
  in.neighbors.builds = r.pod<std::uint64_t>();
  if (list.row_start.front() != 0 || list.row_start.back() != list.partner.size()) {
    r.fail("inconsistent neighbour list");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (list.row_start[i] > list.row_start[i + 1]) r.fail("inconsistent neighbour list");
  }
  for (std::uint32_t j : list.partner) {
    if (j >= n) r.fail("neighbour-list partner out of range");
  }
  const auto pair_ids = r.array<std::int64_t>(2 * list.partner.size(), "spring pair ids");
  for (std::size_t i = 0, slot = 0; i < n; ++i) {
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k, ++slot) {
      if (pair_ids[2 * slot] != p.id[i] || pair_ids[2 * slot + 1] != p.id[list.partner[k]]) {
        r.fail(fmt::format("spring {} belongs to particles {} and {}, but the list has {} and {}",
                           slot, pair_ids[2 * slot], pair_ids[2 * slot + 1], p.id[i],
                           p.id[list.partner[k]]));
      }
    }
  }
  in.springs = r.array<Vec3>(list.partner.size(), "springs");
  in.sums.virial = r.mat();
  in.sums.elastic_energy = r.pod<double>();
  in.sums.contacts = r.pod<std::uint64_t>();
  in.last_sort_step = r.pod<std::uint64_t>();
  in.sorted_once = r.pod<std::uint8_t>() != 0;
  in.flips = r.pod<std::uint64_t>();
  if (r.pod<std::uint8_t>()) {
    StressControlledIntegrator::Snapshot k;
    k.particles = r.pod<std::uint64_t>();
    k.fixed_point = r.vec();
    k.cell_velocity = r.mat();
    k.mtk_rate = r.pod<double>();
    k.reference_h = r.mat();
    k.reference_volume = r.pod<double>();
    k.reference_stress = r.mat();
    k.internal_stress = r.mat();
    k.kinetic_tensor = r.mat();
    k.velocity_gradient_integral = r.mat();
    k.elapsed_time = r.pod<double>();
    k.steps = r.pod<std::uint64_t>();
    k.ready = r.pod<std::uint8_t>() != 0;
    if (k.particles != n) r.fail("cell state for a different particle count");
    in.cell = k;
  }

  ProtocolState& ps = c.protocol;
  ps.rows = r.pod<std::uint64_t>();
  ps.last_row_step = r.pod<std::uint64_t>();
  ps.last_row_integral = r.mat();
  ArrestStatus& a = ps.arrest;
  const auto outcome = r.pod<std::uint8_t>();
  if (outcome > static_cast<std::uint8_t>(ArrestOutcome::arrested)) r.fail("bad arrest outcome");
  a.outcome = static_cast<ArrestOutcome>(outcome);
  const bool has_t_c = r.pod<std::uint8_t>() != 0;
  const double t_c = r.pod<double>();
  if (has_t_c) a.t_c = t_c;
  const bool has_crossing = r.pod<std::uint8_t>() != 0;
  IntervalMean crossing;
  crossing.t_start = r.pod<double>();
  crossing.t_end = r.pod<double>();
  crossing.shear_rate = r.pod<double>();
  if (has_crossing) a.crossing = crossing;
  a.rejected_crossings = r.pod<std::uint64_t>();
  a.intervals = r.pod<std::uint64_t>();
  a.observed_until = r.pod<double>();
  NetStrainState& net = ps.net_arrest;
  const bool has_t_arrest = r.pod<std::uint8_t>() != 0;
  const double t_arrest = r.pod<double>();
  if (has_t_arrest) net.t_arrest = t_arrest;
  const bool has_window = r.pod<std::uint8_t>() != 0;
  WindowRate window;
  window.t_start = r.pod<double>();
  window.t_end = r.pod<double>();
  window.shear_rate = r.pod<double>();
  window.volumetric_rate = r.pod<double>();
  if (has_window) net.last_window = window;
  const auto samples = r.pod<std::uint64_t>();
  // Each sample is 80 bytes: a count beyond what is left is a corrupt file, not an allocation.
  if (samples > r.remaining() / (sizeof(double) + sizeof(Mat3)))
    r.fail("truncated in the strain window");
  for (std::uint64_t k = 0; k < samples; ++k) {
    StrainSample sample;
    sample.t = r.pod<double>();
    sample.integral = r.mat();
    if (!net.samples.empty() && !(sample.t > net.samples.back().t)) {
      r.fail("strain-window times do not increase");
    }
    net.samples.push_back(sample);
  }

  c.stats.wall_seconds = r.pod<double>();
  c.stats.step_seconds = r.pod<double>();
  c.stats.steps = r.pod<std::uint64_t>();
  c.stats.invocations = r.pod<std::uint64_t>();
  c.timeseries_bytes = r.pod<std::uint64_t>();
  if (!r.done()) r.fail("unexpected data after the end");
  if (ps.last_row_step > s.step) r.fail("the output interval starts after the checkpoint's step");
  return c;
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  Writer w;
  write_payload(w, checkpoint);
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
  return read_payload(r);
}

}  // namespace flowarrest
