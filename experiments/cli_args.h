#pragma once
/// @file
/// A small cursor over a subcommand's arguments: flag values, the one
/// positional argument, unknown options; every problem is an InputError that
/// ends with the command's usage text (exit 2). `--help` / `-h` print the
/// usage and exit 0.
///   ArgCursor cur(args, usage);
///   while (cur.Next()) { if (cur.arg() == "--out") out = cur.Value(); else cur.Unknown(); }

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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
  /// Value() as a finite number in (0, max].
  double PositiveNumber(double max = std::numeric_limits<double>::max()) {
    const std::string name = arg();
    const std::string& v = Value();
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(x) || !(x > 0) || x > max)
      throw InputError(name + ": expected a number > 0" +
                       (max < std::numeric_limits<double>::max() ? " and <= " + std::to_string(max) : std::string()) +
                       ", got \"" + v + "\"");
    return x;
  }
  /// Value() split at its commas (empty when the value is empty).
  std::vector<std::string> Names() {
    std::stringstream ss(Value());
    std::vector<std::string> out;
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    return out;
  }
  /// Value() as a comma-separated list of times >= 0 [s].
  std::vector<double> Times() {
    const std::string name = arg();
    std::stringstream ss(Value());
    std::vector<double> out;
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double t = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0' || !std::isfinite(t) || t < 0)
        throw InputError(name + ": expected times in seconds separated by commas, got \"" + item + "\"");
      out.push_back(t);
    }
    return out;
  }
  /// Value() as ROWSxCOLS (or WxH), each in [1, max_each].
  std::pair<int, int> Pair(int max_each) {
    const std::string name = arg();
    const std::string& v = Value();
    int a = 0, b = 0;
    char x = 0, extra = 0;
    if (std::sscanf(v.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || x != 'x' || a < 1 || b < 1 || a > max_each ||
        b > max_each)
      throw InputError(name + ": expected AxB with 1.." + std::to_string(max_each) + " each, got \"" + v + "\"");
    return {a, b};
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
