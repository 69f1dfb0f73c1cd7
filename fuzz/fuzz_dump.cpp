// libFuzzer target: the LAMMPS dump snapshot reader (io/snapshot_dump.hpp), from a path as the
// reader takes it (an in-memory file, fuzz_support.hpp MemoryFile): read_lammps_dump reads every
// frame, and particles_from_dump turns each particle frame into spheres (as a tool that starts
// from a snapshot would). Both document InputError for malformed input; anything else is a
// finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "io/snapshot_dump.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flowarrest;
  static fuzz::MemoryFile file("input.dump");
  const std::string& path = file.set(data, size);
  fuzz::expect_input_errors_only("dump", [&] {
    for (const DumpFrame& frame : read_lammps_dump(path)) {
      if (!frame.local) particles_from_dump(frame);
    }
  });
  return 0;
}
