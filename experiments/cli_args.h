#pragma once
/// @file
/// A small cursor over a subcommand's arguments: flag values, the one
/// positional argument, unknown options; every problem is an InputError that
/// ends with the command's usage text (exit 2). `--help` / `-h` print the
/// usage and exit 0.
///   ArgCursor cur(args, usage);
///   while (cur.Next()) { if (cur.arg() == "--out") out = cur.Value(); else cur.Unknown(); }

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>

#include "experiments/cli.h"
#include "experiments/plan_problem.h"

namespace mrsim::experiments {

class ArgCursor {
 public:
  ArgCursor(const Args& args, std::string usage) : args_(args), usage_(std::move(usage)) {}

  /// Moves to the next argument; false after the last. On --help / -h
  /// prints the usage and exits 0.
  bool Next() {
    if (++i_ >= args_.size()) return false;
    if (arg() == "--help" || arg() == "-h") {
      std::cout << usage_;
      std::exit(0);
    }
    return true;
  }
  const std::string& arg() const { return args_[i_]; }
  /// The value that follows the current flag.
  const std::string& Value() {
    if (i_ + 1 >= args_.size()) throw InputError(arg() + ": missing value\n" + usage_);
    return args_[++i_];
  }
  /// Value() as an integer in [1, 10^6].
  int PositiveInt() {
    const std::string name = arg();
    const std::string& v = Value();
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < 1 || n > 1000000)
      throw InputError(name + ": expected a positive integer, got \"" + v + "\"");
    return static_cast<int>(n);
  }
  /// Value() as a finite number > 0.
  double PositiveNumber() {
    const std::string name = arg();
    const std::string& v = Value();
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x) || !(x > 0))
      throw InputError(name + ": expected a number > 0, got \"" + v + "\"");
    return x;
  }
  /// The current argument is not one the command knows.
  [[noreturn]] void Unknown() const { throw InputError("unknown argument " + arg() + "\n" + usage_); }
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
