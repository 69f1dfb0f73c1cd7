// Typed errors: input is validated at the boundary and reported with the offending field and value;
// the library itself prints nothing.
#pragma once

#include <stdexcept>
#include <string>

namespace flowarrest {

// Bad user input (config, command line, data file): names the field and the value.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& field, const std::string& value, const std::string& why)
      : std::runtime_error(field + " = '" + value + "': " + why), field_(field), value_(value) {}
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }

 private:
  std::string field_;
  std::string value_;
};

// A state the engine cannot continue from (e.g. a cell too small for the cutoff).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace flowarrest
