#include "io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>
#include <variant>

#include "core/errors.hpp"
#include "integrate/stress_controlled.hpp"

namespace flowarrest {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = -inf;
  double hi = inf;
  bool lo_open = false;
  bool hi_open = false;
  // Whether inf is a value of the key (cell.flip_tilt = inf: never); for every other key a
  // non-finite value is refused as such.
  bool infinity_allowed = false;
};

using F64 = double* (*)(RunConfig&);
using U64 = std::uint64_t* (*)(RunConfig&);
using Flag = bool* (*)(RunConfig&);
using Text = std::string* (*)(RunConfig&);
using Tensor = std::optional<std::array<double, 6>>* (*)(RunConfig&);

struct Key {
  const char* key;
  const char* unit;
  const char* description;
  std::variant<F64, U64, Flag, Text, Tensor> field;
  Range range{};
  std::vector<const char*> choices{};
  bool resume_override = false;
};

// The one table of configuration keys. Units: d (mean diameter), m (mass of a sphere of
// diameter d), kn, tau0 = sqrt(m/kn); stress in kn/d (physics.md "Units").
const std::vector<Key>& table() {
  static const std::vector<Key> keys = {
      {"system.n", "-", "number of spheres (random_gas; a data file or checkpoint brings its own)",
       U64{[](RunConfig& c) { return &c.system.n; }}, Range{2, 1e8}},
      {"system.diameter_min", "d", "smallest diameter (uniform distribution)",
       F64{[](RunConfig& c) { return &c.system.diameter_min; }}, Range{0, inf, true}},
      {"system.diameter_max", "d", "largest diameter",
       F64{[](RunConfig& c) { return &c.system.diameter_max; }}, Range{0, inf, true}},
      {"system.density", "m/d^3", "mass density (6/pi: a sphere of diameter 1 has mass 1)",
       F64{[](RunConfig& c) { return &c.system.density; }}, Range{0, inf, true, true}},
      {"system.seed", "-", "seed of the random initial gas (each seed a distinct state)",
       U64{[](RunConfig& c) { return &c.system.seed; }}},
      {"initial.source",
       "-",
       "initial state: random_gas (N spheres at rest at initial.volume_fraction), data (a "
       "LAMMPS data file, atom_style sphere), checkpoint (the state of a flowarrest checkpoint: "
       "spheres, springs and cell, with the clock restarted at t = 0)",
       Text{[](RunConfig& c) { return &c.initial.source; }},
       Range{},
       {"random_gas", "data", "checkpoint"}},
      {"initial.file", "-",
       "the data file or checkpoint for initial.source = data or checkpoint (relative paths: from "
       "the config file's folder)",
       Text{[](RunConfig& c) { return &c.initial.file; }}},
      {"initial.volume_fraction", "-", "volume fraction of the random gas",
       F64{[](RunConfig& c) { return &c.initial.volume_fraction; }}, Range{0, 0.5, true}},
      {"contact.model",
       "-",
       "contact law: hooke_history (Hookean spring-dashpot with Coulomb friction, LAMMPS "
       "gran/hooke/history; the paper's) or hertz_history (Hertz-Mindlin: every stiffness and "
       "damping times sqrt(delta R_i R_j / (R_i + R_j)), LAMMPS gran/hertz/history; kn is then a "
       "modulus); docs/model.md",
       Text{[](RunConfig& c) { return &c.contact.model; }},
       Range{},
       {"hooke_history", "hertz_history"}},
      {"contact.kn", "kn", "normal spring stiffness",
       F64{[](RunConfig& c) { return &c.contact.kn; }}, Range{0, inf, true, true}},
      {"contact.kt", "kn",
       "tangential spring stiffness (positive: the Coulomb limit resets the spring by dividing by "
       "it; mu_s = 0 for frictionless contacts)",
       F64{[](RunConfig& c) { return &c.contact.kt; }}, Range{0, inf, true, true}},
      {"contact.gamma_n", "1/tau0", "normal damping rate (multiplied by m_eff)",
       F64{[](RunConfig& c) { return &c.contact.gamma_n; }}, Range{0, inf, false, true}},
      {"contact.gamma_t", "1/tau0", "tangential damping rate (multiplied by m_eff)",
       F64{[](RunConfig& c) { return &c.contact.gamma_t; }}, Range{0, inf, false, true}},
      {"contact.mu_s", "-", "sliding friction coefficient (paper: 0.001, 0.065, 1; 0 frictionless)",
       F64{[](RunConfig& c) { return &c.contact.mu_s; }}, Range{0, inf, false, true}},
      {"contact.limit_damping", "-",
       "set a normal force that damping would make attractive to zero (LAMMPS limit_damping)",
       Flag{[](RunConfig& c) { return &c.contact.limit_damping; }}},
      {"contact.affine_velocity", "-",
       "contacts see the cell's affine flow L r_ij on top of the peculiar velocities, so that "
       "their "
       "dashpots damp the cell's motion too (off: LAMMPS fix nph/sphere and the paper)",
       Flag{[](RunConfig& c) { return &c.contact.affine_velocity; }}},
      {"integration.dt", "tau0", "time step", F64{[](RunConfig& c) { return &c.integration.dt; }},
       Range{0, 1, true}},
      {"integration.skin", "d", "neighbour-list skin",
       F64{[](RunConfig& c) { return &c.integration.skin; }}, Range{0, 10, true}},
      {"integration.candidate_gap",
       "d",
       "listed pairs closer than this gap (at most the skin; a larger gap is the skin) are tested "
       "for contact at every step, chosen again as the spheres move; a speed setting, results do "
       "not depend on it",
       F64{[](RunConfig& c) { return &c.integration.candidate_gap; }},
       Range{0, 10, true},
       {},
       true},
      {"integration.sort_interval", "steps",
       "reorder the spheres in memory along space every this many steps (0: never)",
       U64{[](RunConfig& c) { return &c.integration.sort_interval; }}},
      {"stress.p_a", "kn/d", "applied pressure", F64{[](RunConfig& c) { return &c.stress.p_a; }},
       Range{0, inf, true, true}},
      {"stress.tau_ratio", "-",
       "applied shear stress over pressure, tau_a / p_a (Cauchy shear stress in xy)",
       F64{[](RunConfig& c) { return &c.stress.tau_ratio; }}, Range{-inf, inf, true, true}},
      {"stress.applied", "kn/d",
       "full applied stress instead of p_a and tau_ratio: [xx, yy, zz, xy, xz, yz] of the "
       "pressure tensor (compressive positive, LAMMPS' targets; the paper's protocol is [p_a, "
       "p_a, p_a, -tau_a, 0, 0])",
       Tensor{[](RunConfig& c) { return &c.stress.applied; }}},
      {"cell.omega_g", "1/tau0", "cell frequency: cell mass W_g = N kn d^2 / omega_g^2",
       F64{[](RunConfig& c) { return &c.cell.omega_g; }}, Range{0, inf, true, true}},
      {"cell.volumetric_drag", "1/tau0",
       "drag rate on the diagonal (dilation) components of the cell velocity (LAMMPS drag D "
       "with Pdamp: 2 D / Pdamp)",
       F64{[](RunConfig& c) { return &c.cell.volumetric_drag; }}, Range{0, inf, false, true}},
      {"cell.shear_drag", "1/tau0",
       "drag rate on the off-diagonal (shear) components (0: the drag carries none of the "
       "applied shear stress; docs/stress_control.md)",
       F64{[](RunConfig& c) { return &c.cell.shear_drag; }}, Range{0, inf, false, true}},
      {"cell.reference_reset_interval", "steps",
       "reset the reference cell H0 every this many steps (LAMMPS nreset; 0: never)",
       U64{[](RunConfig& c) { return &c.cell.reference_reset_interval; }}},
      {"cell.flip_tilt", "-",
       "flip (reduce) the cell when a tilt passes this fraction of its length (inf: never)",
       F64{[](RunConfig& c) { return &c.cell.flip_tilt; }}, Range{0.5, inf, false, false, true}},
      {"cell.rotational_kinetic_stress", "-",
       "include sum I omega omega in the kinetic stress the cell sees (LAMMPS temp/sphere)",
       Flag{[](RunConfig& c) { return &c.cell.rotational_kinetic_stress; }}},
      {"cell.couple_diagonal", "-",
       "move the three diagonal components of the cell together (LAMMPS couple xyz): the cell "
       "keeps its aspect ratios, so a long flow cannot flatten it, and only the mean normal "
       "stress is held at p_a (needs equal diagonal applied stresses; docs/stress_control.md)",
       Flag{[](RunConfig& c) { return &c.cell.couple_diagonal; }}},
      {"run.t_max",
       "tau0",
       "end of the run if it has not stopped at arrest before",
       F64{[](RunConfig& c) { return &c.run.t_max; }},
       Range{0, inf, true, true},
       {},
       true},
      {"run.output_interval", "tau0",
       "time-series interval; gamma_dot is averaged over it and the arrest detector sees these "
       "means",
       F64{[](RunConfig& c) { return &c.run.output_interval; }}, Range{0, inf, true, true}},
      {"run.snapshot_interval",
       "tau0",
       "LAMMPS dump snapshots every this long (0: at the start and the end only)",
       F64{[](RunConfig& c) { return &c.run.snapshot_interval; }},
       Range{0, inf, false, true},
       {},
       true},
      {"run.checkpoint_interval",
       "tau0",
       "checkpoint every this long (0: only at the end and on SIGINT/SIGTERM)",
       F64{[](RunConfig& c) { return &c.run.checkpoint_interval; }},
       Range{0, inf, false, true},
       {},
       true},
      {"run.stop_at_arrest", "-", "stop once arrest is confirmed (after arrest.hold_time)",
       Flag{[](RunConfig& c) { return &c.run.stop_at_arrest; }}},
      {"run.late_fraction",
       "-",
       "summary of a run that did not arrest: means over this last fraction of its time series",
       F64{[](RunConfig& c) { return &c.run.late_fraction; }},
       Range{0, 1, true},
       {},
       true},
      {"run.threads",
       "-",
       "threads of the run (OpenMP); results are bitwise the same for any number",
       U64{[](RunConfig& c) { return &c.run.threads; }},
       Range{1, 1024},
       {},
       true},
      {"arrest.criterion",
       "-",
       "what decides the outcome and run.stop_at_arrest: net_strain (the cell's net deformation "
       "over arrest.window below arrest.net_threshold; needs no shear drag) or gamma_dot (the "
       "paper's: an output interval's mean gamma_dot below arrest.threshold, held for "
       "arrest.hold_time); both arrest times are reported either way (docs/arrest.md)",
       Text{[](RunConfig& c) { return &c.arrest.criterion; }},
       Range{},
       {"net_strain", "gamma_dot"}},
      {"arrest.window", "tau0",
       "net-strain criterion: the window over which the cell's net deformation is measured (long "
       "against the cell's oscillation, ~350 tau0 at omega_g = 0.1)",
       F64{[](RunConfig& c) { return &c.arrest.window; }}, Range{0, inf, true, true}},
      {"arrest.net_threshold", "1/tau0",
       "net-strain criterion: arrested once the net shear rate and |net volumetric rate| of a "
       "window are both below this",
       F64{[](RunConfig& c) { return &c.arrest.net_threshold; }}, Range{0, inf, true, true}},
      {"arrest.flow_threshold", "1/tau0",
       "a run that ends unarrested is flowing if the net shear rate of its last window is at "
       "least this, undecided (creeping too slowly to tell) if below",
       F64{[](RunConfig& c) { return &c.arrest.flow_threshold; }}, Range{0, inf, true, true}},
      {"arrest.plateau_tolerance",
       "-",
       "the back-dated arrest time t_stop is the start of the final strain plateau: from there "
       "the strain (shear and volume) stays within this of its value when arrest was confirmed",
       F64{[](RunConfig& c) { return &c.arrest.plateau_tolerance; }},
       Range{0, inf, true, true},
       {},
       true},
      {"arrest.threshold", "1/tau0",
       "the paper's criterion: t_c is the end of the first output interval with mean gamma_dot "
       "below this",
       F64{[](RunConfig& c) { return &c.arrest.threshold; }}, Range{0, inf, true, true}},
      {"arrest.hold_time", "tau0",
       "arrest is confirmed when gamma_dot stays below the threshold this long after t_c (0: "
       "the first crossing is final)",
       F64{[](RunConfig& c) { return &c.arrest.hold_time; }}, Range{0, inf, false, true}},
      {"measure.rattler_min_contacts", "-",
       "k of the rattler removal: particles with fewer contacts are removed repeatedly",
       U64{[](RunConfig& c) { return &c.measure.rattler_min_contacts; }}, Range{1, 12}},
      {"output.contacts", "-", "write the contact network (dump local) with each snapshot",
       Flag{[](RunConfig& c) { return &c.output.contacts; }}},
  };
  return keys;
}

const Key* find_key(std::string_view name) {
  for (const Key& k : table()) {
    if (name == k.key) return &k;
  }
  return nullptr;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string unknown_key_message(std::string_view name) {
  const Key* best = nullptr;
  std::size_t best_distance = 7;  // in half edits
  for (const Key& k : table()) {
    const std::string_view key = k.key;
    std::size_t d = 2 * edit_distance(name, key);
    // A key given without its section, or in the wrong one, matches by its name; a name that
    // starts a key's name (mu for mu_s) is close too.
    const std::string_view short_name = key.substr(key.find('.') + 1);
    const std::string_view given =
        name.substr(name.find('.') == std::string_view::npos ? 0 : name.find('.') + 1);
    if (given == short_name) d = 0;
    if (!given.empty() && short_name.substr(0, given.size()) == given)
      d = std::min<std::size_t>(d, 1);
    if (d < best_distance) {
      best_distance = d;
      best = &k;
    }
  }
  std::string why = "unknown key";
  if (best) why += fmt::format(" (did you mean '{}'?)", best->key);
  return why + "; `flowarrest config --markdown` lists the keys";
}

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    // TOML basic strings allow no control character but tab unescaped.
    const auto code = static_cast<unsigned char>(ch);
    if ((code < 0x20 && ch != '\t') || code == 0x7f) {
      out += fmt::format("\\u{:04X}", code);
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string node_text(const toml::node& node) {
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* f = node.as_floating_point()) return format_double(f->get());
  // Arrays and tables element by element: toml++ 3.3.0's formatter has undefined behaviour for
  // arrays holding floats below 0.1 (marzer/tomlplusplus#276).
  if (const auto* a = node.as_array()) {
    std::string text = "[";
    for (const toml::node& v : *a) text += (text.size() > 1 ? ", " : "") + node_text(v);
    return text + "]";
  }
  if (const auto* t = node.as_table()) {
    std::string text = "{";
    for (const auto& [k, v] : *t) {
      text += (text.size() > 1 ? ", " : "") + std::string(k.str()) + " = " + node_text(v);
    }
    return text + "}";
  }
  std::ostringstream out;
  node.visit([&](const auto& n) { out << n; });
  std::string text = out.str();
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

std::string range_text(const Range& r) {
  if (r.lo == 0 && r.lo_open && r.hi == inf) return "must be positive";
  if (r.lo == 0 && !r.lo_open && r.hi == inf) return "must not be negative";
  if (r.lo == r.hi) return fmt::format("must be {}", r.lo);
  std::string lo = r.lo == -inf ? "(-inf" : fmt::format("{}{}", r.lo_open ? "(" : "[", r.lo);
  std::string hi = r.hi == inf ? "inf)" : fmt::format("{}{}", r.hi, r.hi_open ? ")" : "]");
  return "must be in " + lo + ", " + hi;
}

bool in_range(double x, const Range& r) {
  if (std::isnan(x)) return false;
  if (r.lo_open ? !(x > r.lo) : !(x >= r.lo)) return false;
  if (r.hi_open ? !(x < r.hi) : !(x <= r.hi)) return false;
  return true;
}

std::optional<double> number_of(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// Sets one key from a TOML node, checking type and range.
void set_key(RunConfig& c, const Key& k, const toml::node& node, const std::string& base_dir) {
  const std::string value = node_text(node);
  auto fail = [&](const std::string& why) { throw InputError(k.key, value, why); };
  if (auto f = std::get_if<F64>(&k.field)) {
    const auto x = number_of(node);
    if (!x) fail("must be a number");
    // Before the range, which would call mu_s = inf "negative".
    if (!std::isfinite(*x) && !(std::isinf(*x) && k.range.infinity_allowed)) {
      fail("must be finite");
    }
    if (!in_range(*x, k.range)) fail(range_text(k.range));
    *(*f)(c) = *x;
  } else if (auto u = std::get_if<U64>(&k.field)) {
    const auto x = number_of(node);
    if (!x) fail("must be an integer");
    if (!std::isfinite(*x)) fail("must be finite");
    if (*x != std::floor(*x)) fail("must be an integer");
    if (*x < 0) fail("must be a non-negative integer");
    // A TOML integer is taken exactly (9007199254740993 is no double) and is below 2^63, as the
    // canonical TOML needs; a float only where it is exact.
    if (!node.as_integer() && *x > 9007199254740992.0) {
      fail("must be written as an integer (a float is exact only up to 2^53)");
    }
    if (!in_range(*x, k.range)) fail(range_text(k.range));
    const auto* i = node.as_integer();
    *(*u)(c) = i ? static_cast<std::uint64_t>(i->get()) : static_cast<std::uint64_t>(*x);
  } else if (auto b = std::get_if<Flag>(&k.field)) {
    const auto* flag = node.as_boolean();
    if (!flag) fail("must be true or false");
    *(*b)(c) = flag->get();
  } else if (auto t = std::get_if<Text>(&k.field)) {
    const auto* s = node.as_string();
    if (!s) fail("must be a string");
    std::string text = s->get();
    if (!k.choices.empty() && std::none_of(k.choices.begin(), k.choices.end(),
                                           [&](const char* ch) { return text == ch; })) {
      std::string list;
      for (const char* ch : k.choices) list += std::string(list.empty() ? "" : ", ") + ch;
      fail("must be one of: " + list);
    }
    if (std::string_view(k.key) == "initial.file" && !text.empty()) {
      std::filesystem::path p(text);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      text = std::filesystem::absolute(p).lexically_normal().string();
    }
    *(*t)(c) = text;
  } else if (auto a = std::get_if<Tensor>(&k.field)) {
    const auto* array = node.as_array();
    if (!array || array->size() != 6)
      fail("must be an array of 6 numbers [xx, yy, zz, xy, xz, yz]");
    std::array<double, 6> v{};
    for (std::size_t i = 0; i < 6; ++i) {
      const auto x = number_of(*array->get(i));
      if (!x || !std::isfinite(*x))
        fail("must be an array of 6 finite numbers [xx, yy, zz, xy, xz, yz]");
      v[i] = *x;
    }
    *(*a)(c) = v;
  }
  c.explicit_keys.insert(k.key);
}

std::string value_toml(const RunConfig& config, const Key& k) {
  RunConfig& c = const_cast<RunConfig&>(config);  // the accessors only read here
  if (auto f = std::get_if<F64>(&k.field)) return format_double(*(*f)(c));
  if (auto u = std::get_if<U64>(&k.field)) return fmt::format("{}", *(*u)(c));
  if (auto b = std::get_if<Flag>(&k.field)) return *(*b)(c) ? "true" : "false";
  if (auto t = std::get_if<Text>(&k.field)) return quote(*(*t)(c));
  const auto& tensor = *(*std::get<Tensor>(k.field))(c);
  if (!tensor) return "";
  std::string s = "[";
  for (std::size_t i = 0; i < 6; ++i) s += (i ? ", " : "") + format_double((*tensor)[i]);
  return s + "]";
}

nlohmann::json value_json(const RunConfig& config, const Key& k) {
  RunConfig& c = const_cast<RunConfig&>(config);
  if (auto f = std::get_if<F64>(&k.field)) {
    const double x = *(*f)(c);
    if (std::isfinite(x)) return x;
    return format_double(x);  // JSON has no infinity
  }
  if (auto u = std::get_if<U64>(&k.field)) return *(*u)(c);
  if (auto b = std::get_if<Flag>(&k.field)) return *(*b)(c);
  if (auto t = std::get_if<Text>(&k.field)) return *(*t)(c);
  const auto& tensor = *(*std::get<Tensor>(k.field))(c);
  if (!tensor) return nullptr;
  return *tensor;
}

std::string type_name(const Key& k) {
  if (std::holds_alternative<F64>(k.field)) return "float";
  if (std::holds_alternative<U64>(k.field)) return "integer";
  if (std::holds_alternative<Flag>(k.field)) return "boolean";
  if (std::holds_alternative<Text>(k.field)) return "string";
  return "array of 6 floats";
}

void check_multiple_of_dt(const RunConfig& c, const char* key, double interval, bool zero_allowed) {
  if (zero_allowed && interval == 0.0) return;
  const double k = interval / c.integration.dt;
  if (!(k >= 0.5) || std::abs(k - std::round(k)) > 1e-9 * std::max(1.0, k)) {
    throw InputError(key, format_double(interval),
                     fmt::format("must be a positive multiple of integration.dt = {}",
                                 format_double(c.integration.dt)));
  }
}

}  // namespace

Mat3 RunConfig::applied_stress() const {
  if (stress.applied) {
    const auto& a = *stress.applied;
    Mat3 p;
    p << a[0], a[3], a[4], a[3], a[1], a[5], a[4], a[5], a[2];
    return p;
  }
  return StressControlSpec::paper_stress(stress.p_a, stress.tau_ratio * stress.p_a);
}

std::uint64_t RunConfig::steps_of(double interval) const {
  return static_cast<std::uint64_t>(std::llround(interval / integration.dt));
}

std::string config_value(const RunConfig& config, const std::string& key) {
  const Key* k = find_key(key);
  if (!k) throw InputError(key, "", unknown_key_message(key));
  return value_toml(config, *k);
}

std::vector<std::string> differing_keys(const RunConfig& a, const RunConfig& b) {
  std::vector<std::string> out;
  for (const Key& k : table()) {
    if (value_toml(a, k) != value_toml(b, k)) out.push_back(k.key);
  }
  return out;
}

std::vector<ConfigKeyInfo> config_keys() {
  const RunConfig defaults;
  std::vector<ConfigKeyInfo> out;
  for (const Key& k : table()) {
    std::string d = value_toml(defaults, k);
    out.push_back(
        {k.key, type_name(k), k.unit, d.empty() ? "(unset)" : d, k.description, k.resume_override});
  }
  return out;
}

RunConfig parse_config(std::string_view toml_text, const std::string& source,
                       const std::string& base_dir) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw InputError(source, fmt::format("line {}, column {}", at.line, at.column),
                     std::string(e.description()));
  }
  RunConfig config;
  for (const auto& [section_key, section_node] : root) {
    const std::string section(section_key.str());
    const toml::table* entries = section_node.as_table();
    if (!entries) {
      throw InputError(
          section, node_text(section_node),
          find_key(section) ? "must be inside its section" : unknown_key_message(section));
    }
    const bool known_section = std::any_of(table().begin(), table().end(), [&](const Key& k) {
      return std::string_view(k.key).substr(0, std::string_view(k.key).find('.')) == section;
    });
    for (const auto& [name, node] : *entries) {
      const std::string key = section + "." + std::string(name.str());
      const Key* k = find_key(key);
      if (!k) {
        const std::string why =
            known_section ? unknown_key_message(key)
                          : "unknown section [" + section + "]; " + unknown_key_message(key);
        throw InputError(key, node_text(node), why);
      }
      set_key(config, *k, node, base_dir);
    }
  }
  return config;
}

RunConfig read_config_file(const std::string& path) {
  // Checked here rather than by the command line (CLI11's ExistingFile exits with its own status,
  // 105, not the documented 2 of bad input), and a folder is refused: opening one succeeds on
  // Linux and reading it gives no text, which would be the defaults.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec) {
    throw InputError("config file", path,
                     ec == std::errc::no_such_file_or_directory
                         ? "no such file"
                         : "cannot be read: " + ec.message());
  }
  if (std::filesystem::is_directory(status)) {
    throw InputError("config file", path, "is a directory, not a config file");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(
        "config file", path,
        "cannot be read" + (errno ? ": " + std::generic_category().message(errno) : std::string()));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError("config file", path, "cannot be read");
  const std::filesystem::path p = std::filesystem::absolute(path);
  return parse_config(text.str(), path, p.parent_path().string());
}

void apply_override(RunConfig& config, const std::string& assignment,
                    const std::set<std::string>& allowed_keys) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set", assignment, "must be key=value, e.g. contact.mu_s=0.5");
  }
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string key = trim(assignment.substr(0, eq));
  const std::string value = trim(assignment.substr(eq + 1));
  const Key* k = find_key(key);
  if (!k) throw InputError(key, value, unknown_key_message(key));
  if (!allowed_keys.empty() && !allowed_keys.count(key)) {
    std::string list;
    for (const auto& a : allowed_keys) list += (list.empty() ? "" : ", ") + a;
    throw InputError(key, value, "cannot be changed when resuming (only " + list + ")");
  }
  toml::table parsed;
  bool is_toml = true;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    is_toml = false;
  }
  if (is_toml && parsed.size() == 1 && parsed.get("v")) {
    set_key(config, *k, *parsed.get("v"), "");
  } else {
    set_key(config, *k, toml::value<std::string>(value), "");
  }
}

void validate(const RunConfig& c, bool check_files) {
  if (c.system.diameter_min > c.system.diameter_max) {
    throw InputError("system.diameter_min", format_double(c.system.diameter_min),
                     fmt::format("must not exceed system.diameter_max = {}",
                                 format_double(c.system.diameter_max)));
  }
  if (c.initial.source != "random_gas") {
    if (c.initial.file.empty()) {
      throw InputError("initial.file", "",
                       "initial.source = " + c.initial.source + " needs a file");
    }
    std::error_code ec;
    if (check_files && !std::filesystem::is_regular_file(c.initial.file, ec)) {
      throw InputError("initial.file", c.initial.file, "no such file");
    }
  }
  if (c.stress.applied) {
    for (const char* k : {"stress.p_a", "stress.tau_ratio"}) {
      if (c.explicit_keys.count(k)) {
        throw InputError(k, value_toml(c, *find_key(k)),
                         "give either stress.applied or stress.p_a and stress.tau_ratio");
      }
    }
  }
  if (c.cell.couple_diagonal) {
    const Vec3 diagonal = c.applied_stress().diagonal();
    if (diagonal.maxCoeff() != diagonal.minCoeff()) {
      throw InputError("cell.couple_diagonal", "true",
                       "needs an applied stress with equal diagonal (xx = yy = zz)");
    }
  }
  const double dt = c.integration.dt;
  for (const auto& [key, gamma] : {std::pair{"cell.volumetric_drag", c.cell.volumetric_drag},
                                   std::pair{"cell.shear_drag", c.cell.shear_drag}}) {
    if (!(gamma * dt < 2.0)) {
      throw InputError(
          key, format_double(gamma),
          fmt::format("must be below 2 / integration.dt = {}", format_double(2.0 / dt)));
    }
  }
  if (c.arrest.flow_threshold < c.arrest.net_threshold) {
    throw InputError("arrest.flow_threshold", format_double(c.arrest.flow_threshold),
                     fmt::format("must be at least arrest.net_threshold = {}",
                                 format_double(c.arrest.net_threshold)));
  }
  if (c.arrest.window < c.run.output_interval) {
    throw InputError("arrest.window", format_double(c.arrest.window),
                     fmt::format("must be at least run.output_interval = {} (the criterion sees "
                                 "one sample per time-series row)",
                                 format_double(c.run.output_interval)));
  }
  check_multiple_of_dt(c, "run.t_max", c.run.t_max, false);
  check_multiple_of_dt(c, "run.output_interval", c.run.output_interval, false);
  check_multiple_of_dt(c, "run.snapshot_interval", c.run.snapshot_interval, true);
  check_multiple_of_dt(c, "run.checkpoint_interval", c.run.checkpoint_interval, true);
  const std::uint64_t output_steps = c.steps_of(c.run.output_interval);
  if (c.steps_of(c.run.t_max) % output_steps != 0) {
    throw InputError("run.t_max", format_double(c.run.t_max),
                     fmt::format("must be a multiple of run.output_interval = {}",
                                 format_double(c.run.output_interval)));
  }
}

std::string to_toml(const RunConfig& c) {
  std::string out;
  std::string section;
  for (const Key& k : table()) {
    const std::string_view key = k.key;
    const std::string s(key.substr(0, key.find('.')));
    if (s != section) {
      out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", s);
      section = s;
    }
    const std::string value = value_toml(c, k);
    const std::string name(key.substr(key.find('.') + 1));
    if (c.stress.applied && (key == "stress.p_a" || key == "stress.tau_ratio")) {
      out += fmt::format("# {} = {}  (replaced by applied)\n", name, value);
    } else if (value.empty()) {
      out += fmt::format("# {} = [xx, yy, zz, xy, xz, yz]  (unset)\n", name);
    } else {
      out += fmt::format("{} = {}\n", name, value);
    }
  }
  return out;
}

nlohmann::json to_json(const RunConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const Key& k : table()) {
    const std::string_view key = k.key;
    j[std::string(key.substr(0, key.find('.')))][std::string(key.substr(key.find('.') + 1))] =
        value_json(c, k);
  }
  return j;
}

std::string config_keys_markdown() {
  std::string out =
      "| key | type | default | unit | description |\n| --- | --- | --- | --- | --- |\n";
  for (const ConfigKeyInfo& k : config_keys()) {
    out += fmt::format("| `{}` | {} | `{}` | {} | {}{} |\n", k.key, k.type, k.default_value, k.unit,
                       k.description, k.resume_override ? " (may be changed on resume)" : "");
  }
  return out;
}

}  // namespace flowarrest
