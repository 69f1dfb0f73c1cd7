// libFuzzer target: the checkpoint reader (run/checkpoint.hpp) past its checksum. The bytes are a
// checkpoint's payload; the target frames them as write_checkpoint does (magic line, format
// version, byte-order mark, payload length, payload, 64-bit FNV-1a hash of the payload) and gives
// the file to the unchanged read_checkpoint, so that every mutation reaches the payload's
// parsing and consistency checks instead of failing the checksum. The framing below mirrors
// run/checkpoint.hpp's format comment; if the format changes, the seeds (real checkpoints,
// stripped of header and hash) and this framing change with it (docs/fuzzing.md).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "checkpoint_common.hpp"

namespace {

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
void append(std::string& out, T x) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &x, sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string file = "FLOWARREST-CHECKPOINT\n";
  append<std::uint32_t>(file, flowarrest::checkpoint_format_version);
  append<std::uint32_t>(file, 0x01020304u);  // byte-order mark
  append<std::uint64_t>(file, size);
  file.append(reinterpret_cast<const char*>(data), size);
  append<std::uint64_t>(file, fnv1a(data, size));
  static flowarrest::fuzz::MemoryFile memory("checkpoint.bin");
  const std::string& path = memory.set(file.data(), file.size());
  flowarrest::fuzz::read_checkpoint_file("checkpoint_payload", path);
  return 0;
}
