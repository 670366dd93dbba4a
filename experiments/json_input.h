#pragma once
/// @file
/// Reading JSON input files field by field, with messages that name the file
/// and the field (`FILE: field: expected ...`). Shared by the CLI's formats.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <cmath>
#include <cstddef>
#include <set>
#include <string>

#include "experiments/plan_problem.h"

namespace mrsim::experiments {

/// Largest JSON input file [bytes] and deepest nesting of arrays and objects
/// accepted (docs/: plan problems, CBBA instances, checkpoints).
inline constexpr std::size_t kMaxJsonBytes = std::size_t{16} << 20;
inline constexpr int kMaxJsonDepth = 32;

/// Reads a whole file of at most kMaxJsonBytes; throws InputError if it
/// cannot be opened or read, is a directory or is larger (/dev/zero included).
std::string ReadTextFile(const std::string& path);

/// Parses JSON text of at most kMaxJsonBytes nested at most kMaxJsonDepth
/// levels; syntax errors and limits become InputError with `source:LINE`.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

/// A JSON value for an error message: numbers, booleans and null in full,
/// strings cut to 40 characters, arrays and objects by their size only.
/// Never calls dump() on a container (dump() recurses: a deeply nested
/// hostile value would overflow the stack).
std::string Describe(const nlohmann::json& j);

/// Typed, checked access to the fields of one JSON document.
class Reader {
 public:
  using json = nlohmann::json;
  explicit Reader(std::string source) : source_(std::move(source)) {}
  /// Throws InputError `source: field: msg`; field and message are cut to a
  /// readable length (keys come from the file).
  [[noreturn]] void Fail(const std::string& field, const std::string& msg) const;
  double Number(const json& j, const std::string& field) const {
    if (!j.is_number()) Fail(field, "expected a number, got " + std::string(j.type_name()));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(field, "expected a finite number");
    return v;
  }
  double Positive(const json& j, const std::string& field) const {
    const double v = Number(j, field);
    if (!(v > 0)) Fail(field, "expected a positive number, got " + Describe(j));
    return v;
  }
  /// An integer in [lo, hi] (whole: 3.0 and 1e3 are refused, like "3").
  int Integer(const json& j, const std::string& field, int lo, int hi = 1000000) const {
    if (!j.is_number_integer()) Fail(field, "expected an integer, got " + Describe(j));
    if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
      Fail(field, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + Describe(j));
    const long long v = j.get<long long>();
    if (v < lo || v > hi)
      Fail(field, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + Describe(j));
    return static_cast<int>(v);
  }
  /// A finite number in [lo, hi].
  double NumberIn(const json& j, const std::string& field, double lo, double hi) const {
    const double v = Number(j, field);
    if (v < lo || v > hi) Fail(field, "expected a number in [" + Short(lo) + ", " + Short(hi) + "], got " + Describe(j));
    return v;
  }
  static std::string Short(double v);
  /// [x, y] with |x|, |y| <= 1e6 m.
  Eigen::Vector2d Point(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 2) Fail(field, "expected [x, y] in metres, got " + Describe(j));
    return {NumberIn(j[0], field + "[0]", -1e6, 1e6), NumberIn(j[1], field + "[1]", -1e6, 1e6)};
  }
  const json& Required(const json& obj, const std::string& key) const {
    if (!obj.contains(key)) Fail(key, "missing required field");
    return obj.at(key);
  }
  void OnlyKeys(const json& obj, const std::set<std::string>& keys, const std::string& where) const {
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!keys.count(it.key())) Fail(where + it.key(), "unknown field");
  }

 private:
  std::string source_;
};


}  // namespace mrsim::experiments
