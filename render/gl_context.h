#pragma once
/// @file
/// The one place that knows how an OpenGL context is made (docs/dependencies.md: Mesa
/// removed OSMesa in 25.1, so an EGL surfaceless backend must be able to
/// replace it). The renderer needs only a current GL >= 4.5 core context and
/// a way to look up functions; it draws into its own framebuffer objects and
/// never uses the context's default framebuffer.

#include <memory>
#include <string>

namespace mrsim::render {

/// A GL 4.5 core context. Not thread-safe: use one context per thread.
class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes this context current on the calling thread (cheap if it already is).
  virtual void MakeCurrent() = 0;
  /// Address of the GL function `name` (e.g. "glCreateShader"). May be
  /// nullptr or, with OSMesa, a do-nothing stub for names the library does
  /// not know; the renderer asks only for GL 4.5 core functions.
  virtual void* GetProcAddress(const char* name) const = 0;
  /// Backend name, e.g. "osmesa".
  virtual const char* backend() const = 0;
};

/// Version strings of a context, read with glGetString.
struct GlInfo {
  std::string version;   ///< GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6".
  std::string renderer;  ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string vendor;
  int major = 0, minor = 0;  ///< Parsed from GL_VERSION.
};

/// Creates an OSMesa (llvmpipe) core-profile 4.5 context, makes it current
/// and checks GL_VERSION. Throws RenderError saying which step failed.
std::unique_ptr<GlContext> CreateOsmesaContext();

/// The default backend for this build (OSMesa on Debian 12).
std::unique_ptr<GlContext> CreateGlContext();

/// Makes `context` current and reads its version strings.
GlInfo QueryGlInfo(GlContext& context);

}  // namespace mrsim::render
