// How much memory a run needs, and whether the machine has it: checked before anything is
// allocated, so that a run far too large for the machine is refused with a message instead of
// swapping for hours or being killed by the kernel in its set-up.
#pragma once

#include <cstddef>

namespace flowarrest {

// Peak resident memory of `flowarrest run` with n spheres, in bytes, with a margin (the
// measurements are in memory_estimate.cpp).
std::size_t estimated_run_bytes(std::size_t n_particles);

// The memory this process may use at most: the machine's physical memory, or the control
// group's limit (a container, a batch job's allocation) where that is lower. 0 if unknown.
std::size_t machine_memory_bytes();

// Throws InputError("system.n", n, ...) naming the estimate and the memory when
// estimated_run_bytes(n) exceeds `available` (bytes; 0: unknown, nothing is checked).
void check_memory(std::size_t n, std::size_t available);

}  // namespace flowarrest
