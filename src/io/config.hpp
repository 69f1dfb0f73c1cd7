// The configuration of one run (TOML): every parameter of physics.md, with the paper's values as
// defaults, read from a file and from `key=value` overrides and validated before anything runs.
//
// Keys are "section.name" (e.g. contact.mu_s, in the file `[contact]` then `mu_s = 1.0`). The
// table of keys in config.cpp is the single source: parsing, validation, the canonical TOML that
// a run directory records, the JSON of summary.json and the key list of docs/config.md
// (`flowarrest config --markdown`) all come from it. Unknown keys, wrong types and values out of
// range throw InputError naming the key and the value.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"
#include "particles/particles.hpp"

namespace flowarrest {

struct RunConfig {
  struct System {
    std::uint64_t n = 10000;
    double diameter_min = 0.95;
    double diameter_max = 1.05;
    double density = unit_mass_density;
    std::uint64_t seed = 1;
  } system;
  struct Initial {
    std::string source = "random_gas";  // random_gas | data | checkpoint
    std::string file;                   // the data file or checkpoint to start from
    double volume_fraction = 0.05;      // of the random gas
  } initial;
  struct Contact {
    std::string model = "hooke_history";  // hooke_history | hertz_history
    double kn = 1.0;
    double kt = 1.0;
    double gamma_n = 0.5;
    double gamma_t = 0.25;
    double mu_s = 1.0;
    bool limit_damping = false;
    bool affine_velocity = false;
  } contact;
  struct Integration {
    double dt = 0.02;
    double skin = 0.3;
    double candidate_gap = 0.005;
    std::uint64_t sort_interval = 1000;
  } integration;
  struct Stress {
    double p_a = 1e-4;
    double tau_ratio = 0.348;  // tau_a / p_a
    // The full applied stress as a pressure tensor (compressive positive, LAMMPS' targets),
    // xx yy zz xy xz yz; when set it replaces p_a and tau_ratio.
    std::optional<std::array<double, 6>> applied;
  } stress;
  struct Cell {
    double omega_g = 0.1;
    // Defaults from the study in docs/stress_control.md ("Choosing the drag").
    double volumetric_drag = 3e-3;
    double shear_drag = 0.0;
    std::uint64_t reference_reset_interval = 1;
    double flip_tilt = 0.6;
    bool rotational_kinetic_stress = true;
    bool couple_diagonal = false;
  } cell;
  struct Run {
    double t_max = 1e5;
    double output_interval = 1.0;
    double snapshot_interval = 0.0;  // 0: at the start and the end only
    double checkpoint_interval = 500.0;
    bool stop_at_arrest = true;
    double late_fraction = 0.2;
    std::uint64_t threads = 1;
  } run;
  struct Arrest {
    // Which criterion decides the outcome and run.stop_at_arrest: net_strain (the cell's net
    // deformation over a window, measure/net_strain_arrest.hpp) or gamma_dot (the paper's).
    std::string criterion = "net_strain";
    double threshold = 1e-9;  // the paper's criterion: gamma_dot of an output interval
    double hold_time = 200.0;
    // Defaults from the study in docs/arrest.md (window: 2000 until 2026-12-17; 1000 finds the
    // same arrests and two more, in half the delay, with no false arrest in the study's runs).
    double window = 1000.0;
    double net_threshold = 1e-8;
    double flow_threshold = 1e-6;
    // The back-dating's strain tolerance: 2e-5, what net_threshold * window was until the window
    // became 1000, so that t_stop means what it meant in every earlier run.
    double plateau_tolerance = 2e-5;
  } arrest;
  struct Measure {
    std::uint64_t rattler_min_contacts = 4;
  } measure;
  struct Output {
    bool contacts = true;  // contact-network dumps beside the particle snapshots
  } output;

  // Keys given in the file or by overrides (the rest kept their defaults).
  std::set<std::string> explicit_keys;

  // P_a (compressive positive): `applied` if set, else p_a I - tau_a (e1 e2 + e2 e1) with
  // tau_a = tau_ratio p_a (integrate/stress_controlled.hpp, paper_stress).
  Mat3 applied_stress() const;
  // Steps of a time interval that validate() has checked to be a multiple of dt.
  std::uint64_t steps_of(double interval) const;
};

// One row of the key table (for docs and `flowarrest config`).
struct ConfigKeyInfo {
  std::string key;            // "section.name"
  std::string type;           // "float", "integer", "boolean", "string", "array of 6 floats"
  std::string unit;           // e.g. "kn/d", "1/tau0", "tau0", "-"
  std::string default_value;  // as TOML
  std::string description;
  bool resume_override;  // may be changed with --set when resuming
};
std::vector<ConfigKeyInfo> config_keys();

// Parses TOML text (source names it in errors; base_dir resolves relative paths of
// initial.file). Throws InputError for syntax errors, unknown sections or keys, and bad values.
RunConfig parse_config(std::string_view toml_text, const std::string& source = "config",
                       const std::string& base_dir = "");
RunConfig read_config_file(const std::string& path);

// Applies "key=value": the value is read as a TOML value (1e-4, true, "text", [1, 2]); a value
// that is not valid TOML is taken as a string, so `initial.source=data` works unquoted.
// Throws InputError naming the key and value. allowed_keys, when not empty, restricts the keys.
void apply_override(RunConfig& config, const std::string& assignment,
                    const std::set<std::string>& allowed_keys = {});

// The value of a key as to_toml writes it ("" for an unset stress.applied). Throws InputError for
// an unknown key.
std::string config_value(const RunConfig& config, const std::string& key);
// The keys whose values differ between two configs, in table order.
std::vector<std::string> differing_keys(const RunConfig& a, const RunConfig& b);

// Cross-checks between keys and those that need dt (intervals as multiples of it), and (with
// check_files) that initial.file exists where initial.source needs it. Throws InputError naming
// the key and the value. parse_config does not call it (overrides may follow).
void validate(const RunConfig& config, bool check_files = true);

// The canonical TOML of a config: every key, in table order, numbers in their shortest
// round-trip form, so that parse_config(to_toml(c)) == c bit for bit.
std::string to_toml(const RunConfig& config);
nlohmann::json to_json(const RunConfig& config);
// A Markdown table of all keys (docs/config.md).
std::string config_keys_markdown();

}  // namespace flowarrest
