#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace flowarrest::app {
namespace {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const auto total = static_cast<long long>(s + 0.5);
  if (total >= 3600) return fmt::format("{}h{:02d}m", total / 3600, (total / 60) % 60);
  if (total >= 60) return fmt::format("{}m{:02d}s", total / 60, total % 60);
  return fmt::format("{}s", total);
}

}  // namespace

Progress::Progress(bool quiet, double plain_interval_s)
    : quiet_(quiet), tty_(::isatty(::fileno(stderr)) != 0), plain_interval_s_(plain_interval_s) {}

std::string Progress::line(const Protocol& protocol, const Row& row, bool bar) {
  const auto now = std::chrono::steady_clock::now();
  samples_.emplace_back(now, row.step);
  while (samples_.size() > 2 &&
         std::chrono::duration<double>(now - samples_.front().first).count() > 20.0) {
    samples_.pop_front();
  }
  double rate = std::nan("");
  const double span = std::chrono::duration<double>(now - samples_.front().first).count();
  if (span > 0) rate = static_cast<double>(row.step - samples_.front().second) / span;
  const std::uint64_t max_steps = protocol.schedule().max_steps;
  const double fraction =
      max_steps ? static_cast<double>(row.step) / static_cast<double>(max_steps) : 1.0;
  const double eta = rate > 0 ? static_cast<double>(max_steps - row.step) / rate : std::nan("");
  const double t_max = protocol.config().run.t_max;
  std::string text;
  if (bar) {
    constexpr int width = 20;
    const int filled = static_cast<int>(fraction * width);
    text = fmt::format("[{:#<{}}{:-<{}}] ", "", filled, "", width - filled);
  }
  text += fmt::format(
      "{:3.0f}%  t {:.6g}/{:.6g}  {} steps/s  ETA {}  phi {:.4f}  z {:.3f}  mu {:.3f}  "
      "gdot {:.2e}",
      100.0 * fraction, row.t, t_max,
      std::isfinite(rate) ? fmt::format("{:.3g}", rate) : std::string("--"), duration_text(eta),
      row.m.volume_fraction, row.m.coordination.z, row.m.stress.ratio, row.rate.shear_rate);
  const ArrestStatus& a = protocol.state().arrest;
  if (a.outcome == ArrestOutcome::undetermined)
    text += fmt::format("  (below since t = {:.6g})", *a.t_c);
  if (a.outcome == ArrestOutcome::arrested)
    text += fmt::format("  arrested at t_c = {:.6g}", *a.t_c);
  return text;
}

void Progress::on_row(const Protocol& protocol, const Row& row) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  const bool last = protocol.finished().has_value();
  if (tty_) {
    if (since < 0.25 && !last && drawn_) {
      samples_.emplace_back(now, row.step);
      return;
    }
    fmt::print(stderr, "\r{}\x1b[K", line(protocol, row, true));
    std::fflush(stderr);
    drawn_ = true;
  } else {
    if (drawn_ && since < plain_interval_s_ && !last) return;
    fmt::print(stderr, "{}\n", line(protocol, row, false));
    drawn_ = true;
  }
  last_print_ = now;
}

void Progress::finish() {
  if (!quiet_ && tty_ && drawn_) fmt::print(stderr, "\n");
  drawn_ = false;
}

}  // namespace flowarrest::app
