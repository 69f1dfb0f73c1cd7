// How a run ended, in one word with its reason (docs/arrest.md): arrested, flowing, undecided
// (creeping too slowly to tell by t_max), or failed (a health check stopped it). The criterion
// that decides is the config's arrest.criterion; the other one is reported beside it.
#pragma once

#include <string>

#include "io/config.hpp"
#include "measure/arrest.hpp"
#include "measure/net_strain_arrest.hpp"

namespace flowarrest {

enum class RunOutcome { arrested, flowing, undecided, failed };
const char* to_string(RunOutcome outcome);

struct OutcomeVerdict {
  RunOutcome outcome = RunOutcome::undecided;
  std::string reason;
};

// The net-strain criterion's spec of a config.
NetStrainSpec net_strain_spec(const RunConfig::Arrest& arrest);

// Whether the config's criterion has confirmed arrest.
bool arrest_confirmed(const RunConfig::Arrest& arrest, const ArrestStatus& paper,
                      const NetStrainState& net);

// The outcome of a run that ended (or stands) with these detector states.
OutcomeVerdict classify_run(const RunConfig::Arrest& arrest, const ArrestStatus& paper,
                            const NetStrainState& net);

}  // namespace flowarrest
