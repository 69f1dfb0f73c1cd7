// summary.json of a run: the config, the program version, the outcome (arrested, flowing, or
// censored: below the threshold since a crossing whose hold time had not passed at the end), t_c
// with the averaging interval that gave it, the state at arrest (the time-series row at t_c) or
// the means over the last run.late_fraction of the time series, and the cost.
#pragma once

#include <nlohmann/json.hpp>

#include "run/protocol.hpp"
#include "run/timeseries.hpp"

namespace flowarrest {

// The program's version (CMake project version).
const char* flowarrest_version();

// The outcome word of an arrest status at the end of a run.
const char* outcome_name(const ArrestStatus& status);

nlohmann::json run_summary(const Protocol& protocol, StopReason reason, const TimeSeries& series);

}  // namespace flowarrest
