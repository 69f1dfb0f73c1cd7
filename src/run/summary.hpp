// summary.json of a run: the config, the program version and build, the outcome (arrested, flowing,
// undecided or failed, run/run_outcome.hpp) with its reason, both arrest times (the paper's t_c
// with the averaging interval that gave it; the net-strain criterion's t_arrest) and the
// back-dated t_stop, the state at arrest (the time-series row where the deciding criterion
// confirmed it) or the means over the last run.late_fraction of the time series: results only,
// so that a resumed run's summary.json equals the uninterrupted run's byte for byte.
// performance.json beside it: the cost (wall-clock times, invocations, neighbour builds, flips),
// which depends on the machine and on how often the run was resumed.
#pragma once

#include <nlohmann/json.hpp>

#include "run/protocol.hpp"
#include "run/timeseries.hpp"

namespace flowarrest {

// The program's version (CMake project version).
const char* flowarrest_version();
// The compiler and the force loop's vector stages this binary was built with, e.g. "Clang 16.0.6
// (15~deb12u1), AVX-512 stages": round-off, and with it a run's trajectory, depends on both
// (docs/performance.md, "Clang 16"), so two builds give different runs from one config and seed.
const char* flowarrest_build();

nlohmann::json run_summary(const Protocol& protocol, StopReason reason, const TimeSeries& series);
nlohmann::json run_performance(const Protocol& protocol);

}  // namespace flowarrest
