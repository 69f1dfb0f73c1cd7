// A sweep: one base run config, overrides for every run, lists of values to vary, and a range of
// seeds (docs/ensemble.md). It expands to one RunSpec per (values, seed), in a fixed order: seeds
// outermost, so that an ensemble cut off early holds about as many seeds of every group.
//
//   base = "../default.toml"            # a run config, relative to this file
//   [seeds]
//   first = 1                           # system.seed of the first run
//   count = 8
//   [set]                               # applied to every run
//   "run.t_max" = 20000.0
//   [vary]                              # one group per combination, in the order written here
//   "contact.mu_s" = [0.001, 1.0]
//   "stress.tau_ratio" = [0.119, 0.351]
//
// Dotted keys may also be written as TOML tables ([set.run] t_max = 2e4).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "io/config.hpp"

namespace flowarrest {

struct RunSpec {
  std::size_t index = 0;  // position in the sweep's order
  std::string group;      // the varied values, e.g. "mu_s=1,tau_ratio=0.351" ("base" if none)
  std::uint64_t seed = 0;
  std::string name;  // the run's directory relative to the ensemble's: GROUP/seed=NNNN
  // The varied keys and their values (TOML text), in the sweep's order.
  std::vector<std::pair<std::string, std::string>> values;
  RunConfig config;  // validated
};

struct Sweep {
  std::string source;  // the sweep file
  std::vector<std::string> varied_keys;
  std::vector<RunSpec> runs;
};

// Reads and expands a sweep file; every run's config is built and validated here, so that a bad
// key or value fails before anything runs. Throws InputError naming the key and value.
Sweep read_sweep_file(const std::string& path);
Sweep parse_sweep(const std::string& toml_text, const std::string& source,
                  const std::string& base_dir);

}  // namespace flowarrest
