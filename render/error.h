#pragma once
/// @file
/// The rendering layer's exception.

#include <stdexcept>
#include <string>

namespace mrsim::render {

/// Thrown when a GL context, shader, framebuffer, image or video cannot be
/// made or written, and on misuse (bad sizes, unknown robot names). The
/// message says what failed and where (function, file, GL error code).
class RenderError : public std::runtime_error {
 public:
  explicit RenderError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace mrsim::render
