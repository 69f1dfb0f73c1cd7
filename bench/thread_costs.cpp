// flowarrest_thread_costs: what sharing work between two cores costs on this machine, the two
// figures that decide whether `run.threads = 2` pays for a system of a given size
// (docs/performance.md, "Two threads at N = 10^4 and 10^5"):
//   - the round trip of one cache line between two threads pinned to two cores (one thread
//     writes, the other waits to see it and answers): what each sphere written by one core and
//     read by the other costs;
//   - an empty OpenMP parallel region and a barrier on two threads: what each of the step's
//     parallel loops costs before any work is done (a step on two threads has about five);
//   - the time of one fixed piece of work on each of the two cores alone, shaped like a step's:
//     reads of a few megabytes (the state of some 10^4 spheres), each paired with a read close
//     by, as a sphere's with its neighbours'. The cores of a virtual machine need not be equally
//     fast: a core whose last-level cache another tenant shares got through it 30-50% slower
//     than the other for stretches of an evening (docs/performance.md), and two threads that
//     share the spheres equally wait for the slower one (two threads then gain at most
//     1 + slower / faster).
// A step of N spheres takes some 35 N ns on one core, so the regions alone cost about
// 5 x region / (35 N ns) of it.
#include <fmt/format.h>
#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double ns_since(Clock::time_point start, int per) {
  return std::chrono::duration<double, std::nano>(Clock::now() - start).count() / per;
}

bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// One cache line passed back and forth `trips` times between cores a and b; ns per round trip,
// or -1 if the threads could not be pinned to those cores.
// Both threads are new ones, so that the main thread, whose affinity OpenMP's threads inherit,
// stays unpinned.
double round_trip_ns(int a, int b, int trips) {
  alignas(64) std::atomic<int> turn{0};
  std::atomic<bool> pinned{true};
  std::thread answering([&] {
    if (!pin_to(b)) pinned = false;
    for (int k = 0; k < trips; ++k) {
      while (turn.load(std::memory_order_acquire) != 2 * k + 1) {
      }
      turn.store(2 * k + 2, std::memory_order_release);
    }
  });
  double ns = 0.0;
  std::thread asking([&] {
    if (!pin_to(a)) pinned = false;
    const auto start = Clock::now();
    for (int k = 0; k < trips; ++k) {
      turn.store(2 * k + 1, std::memory_order_release);
      while (turn.load(std::memory_order_acquire) != 2 * k + 2) {
      }
    }
    ns = ns_since(start, trips);
  });
  asking.join();
  answering.join();
  return pinned ? ns : -1.0;
}

// Microseconds of a fixed piece of floating-point and memory-bound work in a thread pinned to
// `cpu`, or -1 if it could not be pinned: eight passes over 8 MiB of numbers, each number
// multiplied with the square root of another within 2048 places of it (a fixed pseudo-random
// pick), eight sums at a time.
double work_us(int cpu) {
  double us = -1.0;
  std::thread worker([&] {
    if (!pin_to(cpu)) return;
    constexpr std::size_t n = std::size_t{1} << 20, window = 2048, lanes = 8;
    std::vector<double> numbers(n);
    std::vector<std::uint32_t> partner(n);
    std::uint32_t random = 1;
    for (std::size_t i = 0; i < n; ++i) {
      numbers[i] = 1.0 + 1e-3 * double(i % 97);
      random = random * 1664525u + 1013904223u;  // a linear congruential sequence
      partner[i] = static_cast<std::uint32_t>((i + (random >> 16) % window) % n);
    }
    double sum[lanes] = {};
    const auto start = Clock::now();
    for (int pass = 0; pass < 8; ++pass) {
      for (std::size_t i = 0; i < n; i += lanes) {
        for (std::size_t l = 0; l < lanes; ++l) {
          sum[l] += std::sqrt(numbers[partner[i + l]]) * numbers[i + l];
        }
      }
    }
    us = ns_since(start, 1000);
    // Used, so that the work is not optimised away.
    if (!(sum[0] + sum[lanes - 1] > 0.0)) us = -1.0;
  });
  worker.join();
  return us;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flowarrest_thread_costs: the cost of sharing work between two cores"};
  int a = 0, b = 1, repeats = 5;
  app.add_option("--first-core", a, "the core of the first thread (0)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--second-core", b, "the core of the second thread (1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("-r,--repeats", repeats, "repeats (the median is printed)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (a == b) {
    // Two threads spinning on one core would each wait for the other's time slice.
    fmt::print(stderr, "error: --first-core and --second-core are both {}: give two cores\n", a);
    return 2;
  }
  if (std::thread::hardware_concurrency() < 2) {
    fmt::print(stderr, "error: this machine has {} core(s): the costs need two\n",
               std::thread::hardware_concurrency());
    return 2;
  }

  constexpr int trips = 100000, regions = 20000;
  std::vector<double> trip, region, barrier, work_a, work_b;
  // First, before any OpenMP region: OpenMP's idle threads spin for a while after a region and
  // would take time from the work on their core.
  for (int r = 0; r < repeats; ++r) {
    work_a.push_back(work_us(a));
    work_b.push_back(work_us(b));
  }
  for (int r = 0; r < repeats; ++r) {
    trip.push_back(round_trip_ns(a, b, trips));
    if (trip.back() < 0.0) {
      fmt::print(stderr, "error: could not pin two threads to cores {} and {}\n", a, b);
      return 1;
    }
    int touched = 0;
    auto start = Clock::now();
    for (int k = 0; k < regions; ++k) {
#pragma omp parallel num_threads(2) reduction(+ : touched)
      touched += 1;
    }
    region.push_back(ns_since(start, regions));
    start = Clock::now();
    for (int k = 0; k < regions; ++k) {
#pragma omp parallel num_threads(2)
      {
#pragma omp barrier
      }
    }
    barrier.push_back(ns_since(start, regions) - region.back());
    if (touched != 2 * regions) fmt::print(stderr, "warning: regions ran on fewer threads\n");
  }
  fmt::print(
      "flowarrest_thread_costs cores={},{} repeats={} cache_line_round_trip_ns={:.0f} "
      "omp_parallel_region_ns={:.0f} omp_barrier_ns={:.0f} work_us_first_core={:.0f} "
      "work_us_second_core={:.0f}\n",
      a, b, repeats, median(trip), median(region), median(barrier), median(work_a), median(work_b));
  return 0;
}
