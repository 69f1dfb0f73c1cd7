// libFuzzer target: the LAMMPS data file reader (io/lammps_data.hpp), which reads from a path: the
// bytes become the contents of an in-memory file (fuzz_support.hpp MemoryFile) that the reader
// opens by its /proc/self/fd path. A file it accepts then goes through the checks a run applies
// to a data file before starting from it (particles/state_checks.hpp check_starting_state, as
// run/protocol.cpp does). Both refuse bad input with InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "io/lammps_data.hpp"
#include "particles/state_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flowarrest;
  static fuzz::MemoryFile file("input.data");
  const std::string& path = file.set(data, size);
  fuzz::expect_input_errors_only("lammps_data", [&] {
    const DataFileState state = read_lammps_data(path);
    check_starting_state(state.box, state.particles, path);
  });
  return 0;
}
