#include "render/gl_context.h"

#include <GL/osmesa.h>

#include <array>
#include <cstdio>

#include "render/error.h"

namespace mrsim::render {

namespace {

using GetStringFn = const GLubyte* (*)(GLenum);

GlInfo ReadInfo(GetStringFn get_string) {
  GlInfo info;
  auto str = [get_string](GLenum e) {
    const GLubyte* s = get_string(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  info.version = str(GL_VERSION);
  info.renderer = str(GL_RENDERER);
  info.vendor = str(GL_VENDOR);
  if (std::sscanf(info.version.c_str(), "%d.%d", &info.major, &info.minor) != 2) info.major = info.minor = 0;
  return info;
}

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() {
    // Core profile 4.5: asking for 4.6 returns NULL on Mesa 22 (docs/dependencies.md).
    const int attribs[] = {OSMESA_FORMAT,         OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,     0,
                           OSMESA_STENCIL_BITS,   0,
                           OSMESA_ACCUM_BITS,     0,
                           OSMESA_PROFILE,        OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4,
                           OSMESA_CONTEXT_MINOR_VERSION, 5,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_)
      throw RenderError(
          "CreateOsmesaContext: OSMesaCreateContextAttribs(core profile 4.5, RGBA) returned NULL "
          "(is libosmesa6 from Mesa >= 20 with llvmpipe installed?)");
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      OSMesaDestroyContext(ctx_);
      throw RenderError("CreateOsmesaContext: OSMesaMakeCurrent failed on a 1x1 RGBA buffer");
    }
    const GlInfo info = ReadInfo(&glGetString);
    if (info.major * 10 + info.minor < 45) {
      OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
      OSMesaDestroyContext(ctx_);
      throw RenderError("CreateOsmesaContext: need OpenGL >= 4.5 core, got GL_VERSION \"" + info.version +
                        "\" (renderer \"" + info.renderer + "\")");
    }
    while (glGetError() != GL_NO_ERROR) {
    }
  }

  ~OsmesaContext() override {
    if (OSMesaGetCurrentContext() == ctx_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(ctx_);
  }

  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void MakeCurrent() override {
    if (OSMesaGetCurrentContext() == ctx_) return;
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw RenderError("OsmesaContext::MakeCurrent: OSMesaMakeCurrent failed");
  }

  void* GetProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
  }

  const char* backend() const override { return "osmesa"; }

 private:
  OSMesaContext ctx_ = nullptr;
  // The default framebuffer is never drawn to (the renderer uses FBOs), so
  // one pixel is enough.
  std::array<unsigned char, 4> buffer_{};
};

}  // namespace

std::unique_ptr<GlContext> CreateOsmesaContext() { return std::make_unique<OsmesaContext>(); }

std::unique_ptr<GlContext> CreateGlContext() { return CreateOsmesaContext(); }

GlInfo QueryGlInfo(GlContext& context) {
  context.MakeCurrent();
  auto get_string = reinterpret_cast<GetStringFn>(context.GetProcAddress("glGetString"));
  if (!get_string) throw RenderError(std::string("QueryGlInfo: ") + context.backend() + " has no glGetString");
  return ReadInfo(get_string);
}

}  // namespace mrsim::render
