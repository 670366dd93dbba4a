#pragma once
/// @file
/// A small cursor over a subcommand's arguments: flag values, the one
/// positional argument, unknown options; every problem is an InputError that
/// ends with the command's usage text (exit 2).

#include <string>
#include <utility>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

class ArgCursor {
 public:
  ArgCursor(const Args& args, std::string usage) : args_(args), usage_(std::move(usage)) {}

  /// Moves to the next argument; false after the last.
  bool Next() { return ++i_ < args_.size(); }
  const std::string& arg() const { return args_[i_]; }
  /// The value that follows the current flag.
  const std::string& Value() {
    if (i_ + 1 >= args_.size()) throw InputError(arg() + ": missing value\n" + usage_);
    return args_[++i_];
  }
  /// The current argument is not a known flag: stores it in *positional if
  /// it is the first non-option argument, otherwise throws (`command` takes
  /// one `what`).
  void Positional(std::string* positional, const std::string& command, const std::string& what) const {
    if (!arg().empty() && arg()[0] == '-') throw InputError("unknown option " + arg() + "\n" + usage_);
    if (!positional->empty()) throw InputError(command + " takes one " + what + "\n" + usage_);
    *positional = arg();
  }
  /// Throws if the positional argument never came.
  void Require(const std::string& positional, const std::string& name) const {
    if (positional.empty()) throw InputError("missing " + name + "\n" + usage_);
  }

 private:
  const Args& args_;
  std::string usage_;
  size_t i_ = static_cast<size_t>(-1);
};

}  // namespace mrsim::experiments
