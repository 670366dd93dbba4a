#pragma once
/// @file
/// mrsim's exceptions share one base, mrsim::Error, whose exit code the CLI
/// returns: 2 for bad input and misuse (the default), 1 for a runtime
/// failure (a GL context or ffmpeg that cannot be started). Each layer
/// derives its own: planners::PlannerError here, sim::SimError /
/// sim::FileError (sim/error.h), render::RenderError (render/error.h),
/// experiments::InputError (experiments/plan_problem.h). Expected outcomes
/// (a planner that did not converge, a robot destroyed) are return values.
#include <stdexcept>
#include <string>

namespace mrsim {

class Error : public std::runtime_error {
 public:
  enum class Kind { kBadInput, kRuntime };
  explicit Error(const std::string& what, Kind kind = Kind::kBadInput) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }
  /// The CLI's exit code: 2 for bad input, 1 for a runtime failure.
  int exit_code() const { return kind_ == Kind::kBadInput ? 2 : 1; }
  /// The one line the CLI prints for `command`: "mrsim COMMAND: what" unless
  /// the message already starts with its location (sim::SimError).
  virtual std::string Message(const std::string& command) const { return "mrsim " + command + ": " + what(); }

 private:
  Kind kind_;
};

}  // namespace mrsim

namespace mrsim::planners {

/// Thrown on invalid arguments; the message says what was expected.
class PlannerError : public Error {
 public:
  explicit PlannerError(const std::string& what) : Error(what) {}
};

}  // namespace mrsim::planners
