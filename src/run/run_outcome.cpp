#include "run/run_outcome.hpp"

#include <fmt/format.h>

#include <cmath>

namespace flowarrest {

const char* to_string(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::arrested:
      return "arrested";
    case RunOutcome::flowing:
      return "flowing";
    case RunOutcome::undecided:
      return "undecided";
    case RunOutcome::failed:
      return "failed";
  }
  return "unknown";
}

NetStrainSpec net_strain_spec(const RunConfig::Arrest& a) {
  return NetStrainSpec{a.window, a.net_threshold, a.flow_threshold, a.plateau_tolerance};
}

bool arrest_confirmed(const RunConfig::Arrest& a, const ArrestStatus& paper,
                      const NetStrainState& net) {
  return a.criterion == "gamma_dot" ? paper.outcome == ArrestOutcome::arrested : net.arrested();
}

OutcomeVerdict classify_run(const RunConfig::Arrest& a, const ArrestStatus& paper,
                            const NetStrainState& net) {
  if (arrest_confirmed(a, paper, net)) {
    if (a.criterion == "gamma_dot") {
      return {RunOutcome::arrested,
              fmt::format("gamma_dot of the output interval ending at t_c = {:.6g} fell below {:g} "
                          "and stayed below for {:g} tau0",
                          *paper.t_c, a.threshold, a.hold_time)};
    }
    const WindowRate& w = *net.last_window;
    return {RunOutcome::arrested,
            fmt::format("net shear rate {:.3g} and net volumetric rate {:.3g} over [{:.6g}, "
                        "{:.6g}] are below {:g}",
                        w.shear_rate, w.volumetric_rate, w.t_start, w.t_end, a.net_threshold)};
  }
  // Not arrested by the deciding criterion: flowing or undecided by the last window's net rate,
  // whichever criterion decides, so that the two criteria classify flows alike.
  if (!net.last_window) {
    return {
        RunOutcome::undecided,
        fmt::format("the run ended before one arrest.window ({:g} tau0) was observed", a.window)};
  }
  if (net.arrested()) {  // the paper's criterion decides and has not confirmed
    return {RunOutcome::undecided,
            fmt::format("the net strain stopped (arrest.window criterion at t = {:.6g}), but "
                        "gamma_dot has not stayed below {:g} for {:g} tau0",
                        *net.t_arrest, a.threshold, a.hold_time)};
  }
  const WindowRate& w = *net.last_window;
  if (w.shear_rate >= a.flow_threshold) {
    return {RunOutcome::flowing,
            fmt::format("net shear rate {:.3g} over the last window [{:.6g}, {:.6g}] is at least "
                        "{:g}",
                        w.shear_rate, w.t_start, w.t_end, a.flow_threshold)};
  }
  return {RunOutcome::undecided,
          fmt::format("net shear rate {:.3g} and net volumetric rate {:.3g} over the last window "
                      "[{:.6g}, {:.6g}]: below the flow threshold {:g}, not below the arrest "
                      "threshold {:g}{}",
                      w.shear_rate, w.volumetric_rate, w.t_start, w.t_end, a.flow_threshold,
                      a.net_threshold,
                      a.criterion == "gamma_dot" ? " (the paper's criterion decides here)" : "")};
}

}  // namespace flowarrest
