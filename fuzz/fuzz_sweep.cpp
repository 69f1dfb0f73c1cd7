// libFuzzer target: the sweep reader (run/sweep.hpp). The bytes are the text of a sweep file;
// parse_sweep reads it from the scratch folder, where a small valid run config, base.toml, is
// written once for `base = "base.toml"` to refer to (the seeds do). parse_sweep expands and
// validates every run; it refuses bad input with InputError; anything else, and an expansion
// that runs past -timeout or -rss_limit_mb, is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "run/sweep.hpp"

namespace {

constexpr const char* base_config = R"([system]
n = 20
seed = 3

[initial]
volume_fraction = 0.35

[contact]
mu_s = 1.0

[stress]
p_a = 1e-2
tau_ratio = 0.2

[run]
t_max = 10.0
output_interval = 1.0
snapshot_interval = 5.0
checkpoint_interval = 5.0
)";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  flowarrest::fuzz::write_scratch("base.toml", base_config);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flowarrest;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string& dir = fuzz::scratch_dir();
  fuzz::expect_input_errors_only("sweep", [&] { parse_sweep(text, dir + "/sweep.toml", dir); });
  return 0;
}
