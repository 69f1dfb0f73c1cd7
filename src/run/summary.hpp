// summary.json of a run: the config, the program version, the outcome (arrested, flowing,
// undecided or failed, run/run_outcome.hpp) with its reason, both arrest times (the paper's t_c
// with the averaging interval that gave it; the net-strain criterion's t_arrest) and the
// back-dated t_stop, the state at arrest (the time-series row where the deciding criterion
// confirmed it) or the means over the last run.late_fraction of the time series, and the cost.
#pragma once

#include <nlohmann/json.hpp>

#include "run/protocol.hpp"
#include "run/timeseries.hpp"

namespace flowarrest {

// The program's version (CMake project version).
const char* flowarrest_version();

nlohmann::json run_summary(const Protocol& protocol, StopReason reason, const TimeSeries& series);

}  // namespace flowarrest
