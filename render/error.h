#pragma once
/// @file
/// The rendering layer's exception.

#include <stdexcept>

#include "planners/error.h"
#include <string>

namespace mrsim::render {

/// Thrown when a GL context, shader, framebuffer, image or video cannot be
/// made or written, and on misuse (bad sizes, unknown robot names). The
/// message says what failed and where (function, file, GL error code).
class RenderError : public Error {
 public:
  /// `kind`: kRuntime (the default) when GL or ffmpeg fails; kBadInput on misuse.
  explicit RenderError(const std::string& what, Kind kind = Kind::kRuntime) : Error(what, kind) {}
  std::string Message(const std::string& command) const override { return "mrsim " + command + ": error: " + what(); }
};

}  // namespace mrsim::render
