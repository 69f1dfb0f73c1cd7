// Wall-clock time spent in each phase of the step loop.
#pragma once

#include <array>
#include <chrono>
#include <string_view>

namespace flowarrest {

enum class Phase { neighbor, force, integrate, count };

inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> phase_names = {
    "neighbor", "force", "integrate"};

class PhaseTimers {
 public:
  using clock = std::chrono::steady_clock;

  template <class F>
  void time(Phase phase, F&& work) {
    const auto start = clock::now();
    work();
    seconds_[static_cast<int>(phase)] +=
        std::chrono::duration<double>(clock::now() - start).count();
  }
  double seconds(Phase phase) const { return seconds_[static_cast<int>(phase)]; }
  double total() const {
    double sum = 0.0;
    for (double s : seconds_) sum += s;
    return sum;
  }

 private:
  std::array<double, static_cast<int>(Phase::count)> seconds_{};
};

}  // namespace flowarrest
