// Checkpoints: everything the future of a run depends on, so that a resumed run continues bit for
// bit as the uninterrupted one (tests/run/resume_test.cpp): the config, the State with the
// particles in their current memory order (forces and torques included: the next half kick uses
// them), the simulation's internals (neighbour list as built, tangential springs, last force
// sums, sort schedule, flips, the cell integrator's state), the protocol's state (output interval,
// arrest detector) and the length of timeseries.csv at the checkpoint.
//
// Format (binary, little endian, version 1): the magic "FLOWARREST-CHECKPOINT\n", a u32 format
// version, a u32 byte-order mark, a u64 payload length, the payload, and a 64-bit FNV-1a hash of
// the payload. Written atomically (temporary file renamed into place). Reading checks the magic,
// version, byte order, length and hash, then the consistency of the contents (array sizes, ids,
// springs keyed by the particle ids of their pair), and throws InputError naming the file and
// what is wrong.
#pragma once

#include <cstdint>
#include <string>

#include "run/protocol_types.hpp"
#include "run/simulation.hpp"

namespace flowarrest {

inline constexpr std::uint32_t checkpoint_format_version = 2;

struct Checkpoint {
  std::string config_toml;  // the canonical config of the run (io/config.hpp to_toml)
  State state{Box::cube(1.0), Particles{}, 0};
  Simulation::Internals internals;
  ProtocolState protocol;
  RunStats stats;
  std::uint64_t timeseries_bytes = 0;  // length of timeseries.csv at the checkpoint
};

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::string& path);

}  // namespace flowarrest
