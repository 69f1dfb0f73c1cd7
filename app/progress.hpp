// Progress of a run on stderr: a one-line bar redrawn in place when stderr is a terminal, plain
// lines at intervals otherwise (logs of batch jobs), nothing with --quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>

#include "run/protocol.hpp"

namespace flowarrest::app {

class Progress : public ProtocolObserver {
 public:
  // plain_interval_s: seconds between plain lines when stderr is not a terminal.
  Progress(bool quiet, double plain_interval_s = 30.0);
  void on_row(const Protocol& protocol, const Row& row) override;
  // Ends the bar (a newline after the last redraw).
  void finish();

 private:
  std::string line(const Protocol& protocol, const Row& row, bool bar);
  bool quiet_;
  bool tty_;
  double plain_interval_s_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_print_{};
  // (wall time, step) samples of the last few seconds, for the rate and the ETA.
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>> samples_;
};

}  // namespace flowarrest::app
