// libFuzzer target: the run config (io/config.hpp). The bytes are the TOML text of a config file;
// parse_config reads it, validate(config, false) cross-checks the keys (without looking for
// initial.file on disk), and a config that passes both must survive its own canonical form:
// config.hpp promises parse_config(to_toml(c)) == c, which a run directory's config.toml and
// every checkpoint rely on (resume reads them back). Refusals must be InputError; anything else,
// or a config whose canonical TOML does not read back to the same values, is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "io/config.hpp"

namespace {

void check_round_trip(const flowarrest::RunConfig& config) {
  using namespace flowarrest;
  const std::string canonical = to_toml(config);
  RunConfig again;
  try {
    again = parse_config(canonical, "to_toml", fuzz::scratch_dir());
    validate(again, /*check_files=*/false);
  } catch (const InputError& e) {
    fuzz::finding("config", std::string("the canonical TOML of an accepted config is refused: ") +
                                e.what() + "\n--- to_toml ---\n" + canonical);
  }
  if (const auto keys = differing_keys(config, again); !keys.empty()) {
    std::string list;
    for (const auto& k : keys) {
      list += "\n  " + k + ": " + config_value(config, k) + " -> " + config_value(again, k);
    }
    fuzz::finding("config", "to_toml does not read back to the same values:" + list);
  }
  if (to_toml(again) != canonical) fuzz::finding("config", "to_toml is not a fixed point");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flowarrest;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_input_errors_only("config", [&] {
    RunConfig config = parse_config(text, "fuzz.toml", fuzz::scratch_dir());
    validate(config, /*check_files=*/false);
    check_round_trip(config);
  });
  return 0;
}
