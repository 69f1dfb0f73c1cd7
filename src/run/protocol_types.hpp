// Values of one run of the protocol that the outputs share: a time-series row, the protocol's own
// state (what a checkpoint holds beside the simulation), and the run's cost.
#pragma once

#include <cstdint>

#include "core/types.hpp"
#include "measure/arrest.hpp"
#include "measure/measurements.hpp"
#include "measure/net_strain_arrest.hpp"
#include "measure/strain_rate.hpp"

namespace flowarrest {

// One row of timeseries.csv: the state at the end of an output interval.
struct Row {
  std::uint64_t step = 0;
  double t = 0.0;
  // Mean over the output interval that ends here (from the integral of L dt); NaN at t = 0.
  StrainRate rate;
  Measurements m;
  double kinetic_energy = 0.0;      // sum m v^2 / 2
  double rotational_energy = 0.0;   // sum I omega^2 / 2
  double elastic_energy = 0.0;      // springs of the last force computation
  double cell_energy = 0.0;         // StressControlledIntegrator::cell_energy
  Mat3 drag_stress = Mat3::Zero();  // stress carried by the cell drag (kn/d)
  // The internal stress (contact virial + kinetic) / V that the cell saw at its last kick, from
  // the forces of the dynamics (half-step velocities in the dashpots) (kn/d).
  Mat3 cell_internal_stress = Mat3::Zero();
  Mat3 h = Mat3::Identity();  // the cell
  std::uint64_t flips = 0;
};

// The protocol's state beside the simulation's.
struct ProtocolState {
  std::uint64_t rows = 0;                 // rows written so far (row 0 is the initial state)
  std::uint64_t last_row_step = 0;        // where the current output interval began
  Mat3 last_row_integral = Mat3::Zero();  // integral of L dt there
  ArrestStatus arrest;        // the paper's criterion (gamma_dot of each output interval)
  NetStrainState net_arrest;  // the net-strain criterion, fed the integral of L at every row
};

// Wall-clock accounting, summed over the invocations (run and resumes) of one run.
struct RunStats {
  double wall_seconds = 0.0;  // whole invocations (setup, outputs, step loop)
  double step_seconds = 0.0;  // the step loop alone, outputs excluded
  std::uint64_t steps = 0;    // steps taken in those loops
  std::uint64_t invocations = 0;
};

enum class StopReason {
  t_max,        // reached run.t_max
  arrested,     // arrest confirmed and run.stop_at_arrest
  interrupted,  // a stop was requested (SIGINT, SIGTERM, or a step limit)
  failed,       // a health check failed (run/health_check.hpp): the state went numerically wrong
};
const char* to_string(StopReason reason);

}  // namespace flowarrest
