#pragma once
/// @file
/// The `mrsim plan` problem format (JSON, documented in README.md) and its
/// result, between files and the planning library.

#include <nlohmann/json.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "planners/clearance.h"
#include "planners/error.h"
#include "planners/vmcpso.h"

namespace mrsim::experiments {

/// Bad input: the message names the file and the field; the CLI exits 2.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
};

/// A parsed planning problem. `problem.cost.obstacles` points into `obstacles`.
struct PlanProblem {
  planners::VmcpsoProblem problem;
  planners::VmcpsoOptions options;
  std::unique_ptr<planners::SafeRadiusObstacles> obstacles;
};

/// Parses a problem from JSON text; `source` names it in messages. Checks
/// every field (type, finite, range) and that start and goal are outside every
/// obstacle's safe radius. Throws InputError.
PlanProblem ParsePlanProblem(const std::string& text, const std::string& source);

/// Reads and parses a problem file. Throws InputError.
PlanProblem LoadPlanProblem(const std::string& path);

/// The result JSON of `mrsim plan`.
nlohmann::json PlanResultToJson(const planners::PlanResult& r, double plan_time_ms);

}  // namespace mrsim::experiments
