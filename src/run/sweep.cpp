#include "run/sweep.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/errors.hpp"

namespace flowarrest {
namespace fs = std::filesystem;
namespace {

// A number as short as it reads back exactly (0.351, not 0.35099999999999998).
std::string number_text(double x) {
  return fmt::format("{}", x);
}

// A TOML value as the text of an override (key=value); floats keep a '.' or an exponent so that
// they read back as floats.
std::string value_text(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) {
    std::string s = number_text(f->get());
    if (std::isfinite(f->get()) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* str = node.as_string()) {
    std::string quoted = "\"";
    for (char c : str->get()) {
      if (c == '"' || c == '\\') quoted += '\\';
      quoted += c;
    }
    return quoted + "\"";
  }
  if (const auto* a = node.as_array()) {
    std::string s = "[";
    for (const toml::node& v : *a) s += (s.size() > 1 ? ", " : "") + value_text(v);
    return s + "]";
  }
  throw InputError("sweep", node.source().path ? *node.source().path : "",
                   fmt::format("line {}: unsupported value", node.source().begin.line));
}

// The value as it appears in a directory name: numbers as short as they read, strings bare, and
// no characters a shell or file system would trip on.
std::string label_text(const toml::node& node) {
  std::string s = node.is_string()           ? node.as_string()->get()
                  : node.is_floating_point() ? number_text(node.as_floating_point()->get())
                                             : value_text(node);
  for (char& c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ||
          c == '_')) {
      c = '_';
    }
  }
  return s;
}

// Flattens nested tables into "a.b" keys, keeping each entry's line for the order of writing.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [key, node] : t) {
    const std::string name =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      flatten(*sub, name, out);
    } else {
      out.emplace_back(name, &node);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin.line < b.second->source().begin.line;
  });
}

std::uint64_t positive_integer(const toml::table& t, const char* key, const std::string& field,
                               std::int64_t fallback) {
  const toml::node* n = t.get(key);
  if (!n) return static_cast<std::uint64_t>(fallback);
  const auto v = n->value<std::int64_t>();
  if (!n->is_integer() || !v || *v < 0) {
    throw InputError(field, value_text(*n), "must be a non-negative integer");
  }
  return static_cast<std::uint64_t>(*v);
}

}  // namespace

Sweep parse_sweep(const std::string& text, const std::string& source, const std::string& base_dir) {
  toml::table doc;
  try {
    doc = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError("sweep", source,
                     fmt::format("line {}: {}", e.source().begin.line, e.description()));
  }
  for (const auto& [key, node] : doc) {
    const std::string k(key.str());
    if (k != "base" && k != "seeds" && k != "set" && k != "vary") {
      throw InputError(k, source, "unknown sweep key (expected base, [seeds], [set], [vary])");
    }
  }
  const toml::node* base = doc.get("base");
  if (!base || !base->is_string()) {
    throw InputError("base", source, "the sweep needs base = \"RUN_CONFIG.toml\"");
  }
  fs::path base_path = base->as_string()->get();
  if (base_path.is_relative() && !base_dir.empty()) base_path = fs::path(base_dir) / base_path;
  const RunConfig base_config = read_config_file(base_path.string());

  std::vector<std::pair<std::string, const toml::node*>> sets, varies;
  for (const char* section : {"set", "vary"}) {
    const toml::node* n = doc.get(section);
    if (!n) continue;
    if (!n->is_table()) throw InputError(section, source, "must be a table");
    flatten(*n->as_table(), "", section == std::string("set") ? sets : varies);
  }
  Sweep sweep;
  sweep.source = source;
  std::vector<std::vector<const toml::node*>> lists;
  for (const auto& [key, node] : varies) {
    const toml::array* a = node->as_array();
    if (!a || a->empty()) {
      throw InputError("vary." + key, value_text(*node), "must be a non-empty list of values");
    }
    if (key == "system.seed") {
      throw InputError("vary." + key, value_text(*node), "seeds are given by [seeds]");
    }
    sweep.varied_keys.push_back(key);
    lists.emplace_back();
    for (const toml::node& v : *a) lists.back().push_back(&v);
  }

  std::uint64_t first_seed = base_config.system.seed, seed_count = 1;
  if (const toml::node* s = doc.get("seeds")) {
    if (!s->is_table()) throw InputError("seeds", source, "must be a table (first, count)");
    for (const auto& [key, node] : *s->as_table()) {
      if (key.str() != "first" && key.str() != "count") {
        throw InputError("seeds." + std::string(key.str()), value_text(node),
                         "unknown key (expected first, count)");
      }
    }
    first_seed = positive_integer(*s->as_table(), "first", "seeds.first",
                                  static_cast<std::int64_t>(first_seed));
    seed_count = positive_integer(*s->as_table(), "count", "seeds.count", 1);
    if (seed_count == 0) throw InputError("seeds.count", "0", "must be at least 1");
  }

  // Every combination of the lists (the first key varies slowest), seeds outermost.
  // Every run is expanded and validated here (about 2 KB and 25 us each): a sweep of more than
  // max_runs is a typo, and a product that overflowed would expand to no runs at all.
  constexpr std::uint64_t max_runs = 100000;
  std::size_t groups = 1;
  for (const auto& l : lists) {
    if (l.size() > max_runs / groups) {
      throw InputError("vary", source, fmt::format("more than {} combinations", max_runs));
    }
    groups *= l.size();
  }
  if (seed_count > max_runs / groups) {
    throw InputError(
        "seeds.count", std::to_string(seed_count),
        fmt::format("{} seeds x {} groups is more than {} runs", seed_count, groups, max_runs));
  }
  const int seed_digits =
      std::max<int>(4, static_cast<int>(std::to_string(first_seed + seed_count - 1).size()));
  for (std::uint64_t s = 0; s < seed_count; ++s) {
    for (std::size_t g = 0; g < groups; ++g) {
      RunSpec run;
      run.index = sweep.runs.size();
      run.seed = first_seed + s;
      run.config = base_config;
      for (const auto& [key, node] : sets)
        apply_override(run.config, key + "=" + value_text(*node));
      std::size_t rest = g;
      std::vector<std::size_t> pick(lists.size());
      for (std::size_t k = lists.size(); k-- > 0;) {
        pick[k] = rest % lists[k].size();
        rest /= lists[k].size();
      }
      std::string group;
      for (std::size_t k = 0; k < lists.size(); ++k) {
        const toml::node& v = *lists[k][pick[k]];
        const std::string& key = sweep.varied_keys[k];
        apply_override(run.config, key + "=" + value_text(v));
        run.values.emplace_back(key, value_text(v));
        if (!group.empty()) group += ',';
        group += key.substr(key.find('.') + 1) + "=" + label_text(v);
      }
      run.group = group.empty() ? "base" : group;
      apply_override(run.config, fmt::format("system.seed={}", run.seed));
      validate(run.config);
      run.name = fmt::format("{}/seed={:0{}d}", run.group, run.seed, seed_digits);
      sweep.runs.push_back(std::move(run));
    }
  }
  // Two varied keys with the same last name would give the same directory to two runs.
  std::map<std::string, std::size_t> names;
  for (const RunSpec& r : sweep.runs) {
    if (!names.emplace(r.name, r.index).second) {
      throw InputError("vary", source,
                       fmt::format("two runs would share the directory '{}' (varied keys with "
                                   "the same name after the section, or repeated values)",
                                   r.name));
    }
  }
  return sweep;
}

Sweep read_sweep_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("sweep file", path, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_sweep(text.str(), path, fs::absolute(path).parent_path().string());
}

}  // namespace flowarrest
