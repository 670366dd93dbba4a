#include "render/internal/gl_functions.h"

#include <cstdio>

#include "render/error.h"

namespace mrsim::render::internal {

GlFunctions LoadGlFunctions(GlContext& context) {
  context.MakeCurrent();
  GlFunctions gl;
#define MRSIM_GL_LOAD(type, name)                                                              \
  gl.name = reinterpret_cast<type>(context.GetProcAddress("gl" #name));                        \
  if (!gl.name)                                                                                \
    throw RenderError(std::string("LoadGlFunctions: ") + context.backend() + " has no gl" #name);
  MRSIM_GL_FUNCTIONS(MRSIM_GL_LOAD)
#undef MRSIM_GL_LOAD
  return gl;
}

void CheckGlError(const GlFunctions& gl, const std::string& where) {
  GLenum first = gl.GetError();
  if (first == GL_NO_ERROR) return;
  for (int i = 0; i < 16 && gl.GetError() != GL_NO_ERROR; ++i) {
  }
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", first);
  throw RenderError(where + ": GL error " + code);
}

}  // namespace mrsim::render::internal
