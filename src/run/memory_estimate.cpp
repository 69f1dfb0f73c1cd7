#include "run/memory_estimate.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

// Peak resident memory ("Maximum resident set size" of /usr/bin/time -v, KiB) of `flowarrest
// run ... --stop-at-step 20` (so with a snapshot at the start and a checkpoint at the stop),
// Release build of commit f5a2b99, measured on the 2-core development machine:
//
//   state                                  n = 1e4     1e5        1e6
//   random gas, phi = 0.05                 14364       97220      748348   (8 s)
//   dense packing, phi = 0.569 (data file) 24308       193924     1666236  (23 s)
//
// (the dense packing: a compacted gas of 1e4 spheres at tau_a/p_a = 0.2, t = 1500, tiled
// periodically; the whole run that compacted it peaked at 28628 KiB). A dense packing needs
// about twice the gas (its neighbour list, contact springs and contact dumps), and every run
// from a gas becomes one, so the estimate is the dense one: 1675 bytes per sphere between 1e5
// and 1e6 (1.706e9 - 0.199e9 bytes over 9e5 spheres) plus ~30 MB, rounded up to 2000 bytes per
// sphere plus 32 MB: 19% above the dense peak at 1e6, 17% at 1e5, twice it at 1e4.
constexpr double bytes_per_particle = 2000.0;
constexpr double fixed_bytes = 32e6;

// A limit file of a control group: a number of bytes, or "max" (none).
std::optional<std::size_t> read_limit(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string word;
  if (!(in >> word) || word.empty() || word.find_first_not_of("0123456789") != std::string::npos) {
    return std::nullopt;
  }
  try {
    return static_cast<std::size_t>(std::stoull(word));
  } catch (const std::exception&) {
    return std::nullopt;  // beyond 64 bits: no limit
  }
}

// The lowest limit on the way from the process's control group up to the root of the hierarchy
// (a parent's limit binds its children): cgroup v2 (memory.max) and v1 (memory.limit_in_bytes,
// with an enormous number for none).
std::optional<std::size_t> cgroup_limit() {
  std::ifstream in("/proc/self/cgroup");
  std::optional<std::size_t> lowest;
  for (std::string line; std::getline(in, line);) {
    // "hierarchy:controllers:path": v2 has the hierarchy 0 and no controllers.
    const auto first = line.find(':');
    const auto second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    std::filesystem::path root, file;
    if (line.substr(0, first) == "0" && controllers.empty()) {
      root = "/sys/fs/cgroup";
      file = "memory.max";
    } else if (controllers == "memory" || controllers.find("memory,") == 0 ||
               controllers.find(",memory") != std::string::npos) {
      root = "/sys/fs/cgroup/memory";
      file = "memory.limit_in_bytes";
    } else {
      continue;
    }
    std::filesystem::path group = std::filesystem::path(line.substr(second + 1)).relative_path();
    while (true) {
      if (const auto limit = read_limit(root / group / file)) {
        lowest = std::min(lowest.value_or(*limit), *limit);
      }
      if (group.empty()) break;
      group = group.parent_path();
    }
  }
  return lowest;
}

std::string gigabytes(std::size_t bytes) {
  return fmt::format("{:.1f} GB", static_cast<double>(bytes) / 1e9);
}

}  // namespace

std::size_t estimated_run_bytes(std::size_t n_particles) {
  return static_cast<std::size_t>(fixed_bytes +
                                  bytes_per_particle * static_cast<double>(n_particles));
}

// The physical memory rather than /proc/meminfo's MemAvailable: what is available changes from
// one moment to the next (page cache, the other runs of an ensemble starting at the same time),
// so a refusal against it would depend on what else happens to be running; a run larger than
// the machine's memory can never fit. The control group's limit counts where it is lower: the
// kernel kills a process of a container or batch job that passes it.
std::size_t machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  std::size_t bytes = pages > 0 && page_size > 0
                          ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size)
                          : 0;
  if (const auto limit = cgroup_limit(); limit && *limit > 0) {
    bytes = bytes == 0 ? *limit : std::min(bytes, *limit);
  }
  return bytes;
}

void check_memory(std::size_t n, std::size_t available) {
  if (available == 0) return;
  const std::size_t needed = estimated_run_bytes(n);
  if (needed <= available) return;
  throw InputError(
      "system.n", std::to_string(n),
      fmt::format("a run of {} spheres needs about {} of memory ({:.0f} bytes per sphere), more "
                  "than the {} this machine has (its physical memory or the limit of its "
                  "control group); at most about {} spheres fit",
                  n, gigabytes(needed), bytes_per_particle, gigabytes(available),
                  static_cast<std::size_t>(std::max(
                      0.0, (static_cast<double>(available) - fixed_bytes) / bytes_per_particle))));
}

}  // namespace flowarrest
