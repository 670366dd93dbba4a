#pragma once
/// @file
/// The simulation layer's exceptions. Bad input (world files, URDF, meshes,
/// non-finite poses) and misuse throw SimError or a subclass; the message says
/// where (file:line, element, robot id) and what was expected. Expected
/// outcomes (a robot stopped by a wall) are return values, not exceptions.

#include <stdexcept>

#include "planners/error.h"
#include <string>
#include <vector>

namespace mrsim::sim {

/// Thrown on misuse and bad input; the CLI turns it into one line and exit 2.
class SimError : public Error {
 public:
  explicit SimError(const std::string& what) : Error(what) {}
  /// The message alone: it starts with where the problem is.
  std::string Message(const std::string&) const override { return what(); }
};

/// One problem found in an input file: `FILE:LINE: element: message`.
struct Diagnostic {
  std::string file;
  int line = 0;         ///< 1-based; 0 when the problem is about the whole file.
  std::string element;  ///< e.g. `<box><size>`; may be empty.
  std::string message;

  /// `FILE:LINE: element: message` (the line and element parts are left out
  /// when unknown).
  std::string ToString() const;
};

/// A file (world, URDF, mesh) was rejected. Carries every problem found;
/// what() is the problems joined by newlines.
class FileError : public SimError {
 public:
  explicit FileError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace mrsim::sim
