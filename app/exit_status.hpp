// The program's exit statuses besides 0 (finished) and 2 (bad input, app/main.cpp), shared by
// the commands so that `run` and `ensemble` report a stop the same way (docs/run.md).
#pragma once

namespace flowarrest::app {

// A checkpoint was written and the stop was asked for (EX_TEMPFAIL: try again with `resume`).
inline constexpr int exit_stopped = 75;
// A health check stopped the run (run/health_check.hpp); its summary says why.
inline constexpr int exit_failed = 3;
// An ensemble ended with runs that failed, or that are lost (interrupted, their checkpoint gone
// since); the others are done.
inline constexpr int exit_failed_runs = 1;

}  // namespace flowarrest::app
