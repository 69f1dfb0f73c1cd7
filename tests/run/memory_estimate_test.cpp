// The memory check before a run (run/memory_estimate.hpp): the estimate covers the measured peaks,
// a run too large for the memory is refused naming n, the estimate and the memory.
#include "run/memory_estimate.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "core/errors.hpp"

namespace flowarrest {
namespace {

TEST(MemoryEstimate, CoversTheMeasuredPeaks) {
  // Peak resident memory of `flowarrest run` as measured (memory_estimate.cpp: dense packings, and
  // the run that compacted one): the estimate must not be below any of them, nor far above (it
  // would refuse runs that fit).
  const struct {
    std::size_t n;
    double measured_bytes;
  } peaks[] = {{10'000, 24308 * 1024.0},
               {100'000, 193924 * 1024.0},
               {1'000'000, 1666236 * 1024.0},
               {10'000, 28628 * 1024.0}};
  for (const auto& p : peaks) {
    SCOPED_TRACE("n = " + std::to_string(p.n));
    const double estimate = static_cast<double>(estimated_run_bytes(p.n));
    EXPECT_GE(estimate, p.measured_bytes);
    EXPECT_LE(estimate, 2.0 * p.measured_bytes + 100e6);
  }
  EXPECT_LT(estimated_run_bytes(1000), estimated_run_bytes(2000));
}

TEST(MemoryEstimate, ARunTooLargeForTheMachineIsRefused) {
  // The case: n = 1e8 on a 24 GB machine.
  const std::size_t memory = 24'000'000'000;
  try {
    check_memory(100'000'000, memory);
    FAIL() << "not refused";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.field(), "system.n");
    EXPECT_EQ(e.value(), "100000000");
    EXPECT_NE(message.find("24.0 GB"), std::string::npos) << message;
    const std::string estimate =
        std::to_string(static_cast<int>(estimated_run_bytes(100'000'000) / 1'000'000'000));
    EXPECT_NE(message.find(estimate), std::string::npos) << message;
  }
  EXPECT_NO_THROW(check_memory(10'000, memory));
  EXPECT_NO_THROW(check_memory(1'000'000, memory));
  EXPECT_NO_THROW(check_memory(100'000'000, 0));  // unknown memory: not checked
}

TEST(MemoryEstimate, MachineMemoryIsAtMostThePhysicalMemory) {
  const std::size_t physical =
      static_cast<std::size_t>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGE_SIZE);
  const std::size_t memory = machine_memory_bytes();
  EXPECT_GT(memory, 100'000'000u);
  EXPECT_LE(memory, physical);
}

}  // namespace
}  // namespace flowarrest
