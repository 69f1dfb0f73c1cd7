// libFuzzer target: the checkpoint reader (run/checkpoint.hpp) on raw file bytes. The header (magic
// line, version, byte-order mark, payload length) and the FNV-1a checksum of the payload are
// checked first, so a mutated checkpoint almost always ends at the checksum: this target covers
// the framing. fuzz_checkpoint_payload covers the payload behind it.
#include <cstddef>
#include <cstdint>

#include "checkpoint_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flowarrest::fuzz::MemoryFile file("checkpoint.bin");
  const std::string& path = file.set(data, size);
  flowarrest::fuzz::read_checkpoint_file("checkpoint", path);
  return 0;
}
