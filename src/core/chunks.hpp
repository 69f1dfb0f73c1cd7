// Loops over the spheres on several threads with results that do not depend on how many: the
// index range is cut into chunks of a fixed size (not one chunk per thread), so that each sphere
// is computed by the same code at the same place of the same chunk whatever the thread count
// (a vectorised loop treats a chunk's last few elements in its scalar remainder, whose
// floating-point contractions may differ from the vector body's), and sums over chunks are
// added in chunk order. A range of one chunk (the paper's N = 1000) runs outside any parallel
// region, as the loops did before threads.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace flowarrest {

inline constexpr std::size_t chunk_size = 1024;

inline std::size_t chunk_count(std::size_t n) {
  return (n + chunk_size - 1) / chunk_size;
}

// The body of a one-chunk range, called out of line. Inlined into its caller, whose locals the
// body captures by reference and whose addresses escape to the parallel loop below, GCC left the
// stress-controlled drift scalar, reloading some twenty captured constants for every sphere (at
// N = 1000: 11.7 against 5.4 ns per particle-step, docs/performance.md). Out of line the body
// reads them through the closure as in the parallel loop and is compiled alike.
template <class Body>
[[gnu::noinline]] void call_out_of_line(Body& body, std::size_t n) {
  body(std::size_t{0}, std::size_t{0}, n);
}

// The chunks of thread t of a team of `team`: [first_chunk(chunks, team, t), first_chunk(chunks,
// team, t + 1)), contiguous runs of nearly equal length in thread order. Every loop over the
// spheres shares them out so, and the force loop knows it (contact/threaded_forces.hpp): each
// sphere's data is written by one core only, the one that integrates it.
inline std::size_t first_chunk(std::size_t chunks, int team, int t) {
  return chunks * static_cast<std::size_t>(t) / static_cast<std::size_t>(team);
}

// What a loop over the spheres does to one chunk, (chunk, begin, end), for a caller that hands out
// the chunks itself: the force loop gives each chunk to the integrator's second half-kick as soon
// as the chunk's forces are final (contact/pair_forces.hpp).
using ChunkWork = std::function<void(std::size_t chunk, std::size_t begin, std::size_t end)>;

// Calls body(chunk, begin, end) for every chunk of [0, n), spread over `threads` threads.
template <class Body>
void for_each_chunk(std::size_t n, int threads, Body&& body) {
  if (n <= chunk_size) {
    call_out_of_line(body, n);
    return;
  }
  const std::size_t chunks = chunk_count(n);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int team = omp_get_num_threads(), t = omp_get_thread_num();
    for (std::size_t c = first_chunk(chunks, team, t); c < first_chunk(chunks, team, t + 1); ++c) {
      const std::size_t begin = c * chunk_size;
      body(c, begin, std::min(n, begin + chunk_size));
    }
  }
}

}  // namespace flowarrest
