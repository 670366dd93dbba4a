#pragma once
/// @file
/// The planners' exception for misuse and bad input (never for expected
/// outcomes such as "did not converge", which are return values).

#include <stdexcept>
#include <string>

namespace mrsim::planners {

/// Thrown on invalid arguments; the message says what was expected.
class PlannerError : public std::invalid_argument {
 public:
  explicit PlannerError(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace mrsim::planners
