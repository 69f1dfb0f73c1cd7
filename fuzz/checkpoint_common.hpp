// What the two checkpoint targets do with a file: read_checkpoint (run/checkpoint.hpp), then, for
// a checkpoint it accepts, what a run does next with one: the config it carries is parsed and
// validated (as `flowarrest resume` does without a config.toml), and its state goes through the
// starting-state checks (as a run with initial.source = checkpoint does). All refuse bad input
// with InputError; anything else is a finding.
#pragma once

#include <string>

#include "fuzz_support.hpp"
#include "io/config.hpp"
#include "particles/state_checks.hpp"
#include "run/checkpoint.hpp"

namespace flowarrest::fuzz {

inline void read_checkpoint_file(const char* target, const std::string& path) {
  expect_input_errors_only(target, [&] {
    const Checkpoint checkpoint = read_checkpoint(path);
    try {
      const RunConfig config = parse_config(checkpoint.config_toml, path + " (config)");
      validate(config, /*check_files=*/false);
    } catch (const InputError&) {
      // A checkpoint with a bad config is refused; its state is checked all the same.
    }
    check_starting_state(checkpoint.state.box, checkpoint.state.particles, path);
  });
}

}  // namespace flowarrest::fuzz
