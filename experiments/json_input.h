#pragma once
/// @file
/// Reading JSON input files field by field, with messages that name the file
/// and the field (`FILE: field: expected ...`). Shared by the CLI's formats.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <cmath>
#include <set>
#include <string>

#include "experiments/plan_problem.h"

namespace mrsim::experiments {

/// Reads a whole file; throws InputError if it cannot be opened.
std::string ReadTextFile(const std::string& path);

/// Parses JSON text; syntax errors become InputError with `source:LINE`.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

/// Typed, checked access to the fields of one JSON document.
class Reader {
 public:
  using json = nlohmann::json;
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void Fail(const std::string& field, const std::string& msg) const {
    throw InputError(source_ + ": " + field + ": " + msg);
  }
  double Number(const json& j, const std::string& field) const {
    if (!j.is_number()) Fail(field, "expected a number, got " + std::string(j.type_name()));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(field, "expected a finite number");
    return v;
  }
  double Positive(const json& j, const std::string& field) const {
    const double v = Number(j, field);
    if (!(v > 0)) Fail(field, "expected a positive number, got " + j.dump());
    return v;
  }
  int Integer(const json& j, const std::string& field, int lo) const {
    if (!j.is_number_integer()) Fail(field, "expected an integer, got " + j.dump());
    const long long v = j.get<long long>();
    if (v < lo || v > 1000000) Fail(field, "expected an integer in [" + std::to_string(lo) + ", 1000000], got " + j.dump());
    return static_cast<int>(v);
  }
  Eigen::Vector2d Point(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 2) Fail(field, "expected [x, y] in metres");
    return {Number(j[0], field + "[0]"), Number(j[1], field + "[1]")};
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
