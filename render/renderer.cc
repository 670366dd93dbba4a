#include "render/renderer.h"

#include "sim/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "render/colormap.h"
#include "render/error.h"
#include "render/font.h"
#include "render/internal/canvas.h"
#include "render/internal/gl_functions.h"
#include "render/internal/label_layout.h"
#include "render/internal/mesh_builder.h"
#include "render/internal/robot_visuals.h"
#include "sim/error.h"
#include "sim/mesh.h"

namespace mrsim::render {

namespace {

using internal::Canvas;
using internal::CanvasVertex;
using internal::GlFunctions;
using internal::LitVertex;
using internal::MeshBuilder;

constexpr const char* kLitVs = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;
uniform mat4 u_vp;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform vec4 u_body_color;
uniform vec4 u_override;
out vec3 v_normal;
out vec4 v_color;
void main() {
  gl_Position = u_vp * (u_model * vec4(a_pos, 1.0));
  v_normal = u_normal_matrix * a_normal;
  vec4 c = a_color.a < 0.0 ? u_body_color : a_color;
  c.rgb = mix(c.rgb, u_override.rgb, u_override.a);
  v_color = c;
}
)";

constexpr const char* kLitFs = R"(#version 450 core
in vec3 v_normal;
in vec4 v_color;
uniform vec3 u_light_dir;
uniform float u_lighting;
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float diffuse = max(dot(n, u_light_dir), 0.0);
  float sky = 0.5 + 0.5 * n.z;
  float k = mix(1.0, 0.34 + 0.56 * diffuse + 0.16 * sky, u_lighting);
  o_color = vec4(v_color.rgb * k, v_color.a);
}
)";

constexpr const char* kGroundVs = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_vp;
out vec2 v_xy;
void main() {
  gl_Position = u_vp * vec4(a_pos, 1.0);
  v_xy = a_pos.xy;
}
)";

constexpr const char* kGroundFs = R"(#version 450 core
in vec2 v_xy;
uniform vec3 u_inside;
uniform vec3 u_outside;
uniform vec2 u_arena_min;
uniform vec2 u_arena_max;
uniform float u_step;
uniform float u_major;
uniform float u_grid;
out vec4 o_color;
float LineCoverage(vec2 xy, float step, float half_width_px) {
  vec2 g = xy / step;
  vec2 fw = max(fwidth(g), vec2(1e-6));
  vec2 d = abs(fract(g + 0.5) - 0.5) / fw;  // distance to the nearest line [px]
  return 1.0 - clamp(min(d.x, d.y) - half_width_px + 0.5, 0.0, 1.0);
}
void main() {
  bool inside = all(greaterThanEqual(v_xy, u_arena_min)) && all(lessThanEqual(v_xy, u_arena_max));
  vec3 c = inside ? u_inside : u_outside;
  if (u_grid > 0.5) {
    float minor = LineCoverage(v_xy, u_step, 0.5);
    float major = LineCoverage(v_xy, u_step * u_major, 0.9);
    c = mix(c, c * 0.84, minor);
    c = mix(c, c * 0.68, major);
  }
  o_color = vec4(c, 1.0);
}
)";

constexpr const char* kSheetVs = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_vp;
uniform vec4 u_rect;  // min x, min y, max x, max y
uniform float u_z;
out vec2 v_uv;
void main() {
  vec2 xy = mix(u_rect.xy, u_rect.zw, a_pos.xy);
  gl_Position = u_vp * vec4(xy, u_z, 1.0);
  v_uv = a_pos.xy;
}
)";

constexpr const char* kSheetFs = R"(#version 450 core
in vec2 v_uv;
uniform sampler2D u_tex;
out vec4 o_color;
void main() {
  vec4 c = texture(u_tex, v_uv);
  if (c.a <= 0.0) discard;
  o_color = c;
}
)";

constexpr const char* kOverlayVs = R"(#version 450 core
layout(location = 0) in vec3 a_xyz;
layout(location = 1) in vec4 a_color;
layout(location = 2) in vec2 a_uv;
uniform vec2 u_size;
out vec4 v_color;
out vec2 v_uv;
void main() {
  gl_Position = vec4(a_xyz.x / u_size.x * 2.0 - 1.0, 1.0 - a_xyz.y / u_size.y * 2.0, a_xyz.z, 1.0);
  v_color = a_color;
  v_uv = a_uv;
}
)";

// Solid where u < 0; else a glyph of the font atlas (texel units, nearest).
constexpr const char* kOverlayFs = R"(#version 450 core
in vec4 v_color;
in vec2 v_uv;
uniform sampler2D u_font;
out vec4 o_color;
void main() {
  if (v_uv.x >= 0.0 && texelFetch(u_font, ivec2(v_uv), 0).r < 0.5) discard;
  o_color = v_color;
}
)";

Rgba ThreatColor(int type) {
  switch (type) {
    case 1: return Rgba{0.95f, 0.55f, 0.1f, 1};
    case 2: return Rgba{0.6f, 0.25f, 0.75f, 1};
    case 3: return Rgba{0.55f, 0.08f, 0.12f, 1};
    default: return Rgba{0.4f, 0.4f, 0.4f, 1};
  }
}

constexpr Rgba kDestroyed{0.25f, 0.25f, 0.25f, 1};
constexpr double kPylonBaseM = 0.03;  // radius of a threat pylon's base disc

Rgba WithAlpha(Rgba c, float a) {
  c.a = a;
  return c;
}

// 1, 2 or 5 x 10^k closest to x from below.
double NiceStep(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct Buffer {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

// A robot's rigid parts (render/internal/robot_visuals.h) on the GPU.
struct RobotPartGpu {
  Buffer buffer;
  int parent = -1;
  std::string joint;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

struct RobotModel {
  std::vector<RobotPartGpu> parts;
  Eigen::AlignedBox3d bounds;  // at zero joint positions, base frame
};

struct RobotInstance {
  std::string name;
  bool uav = false;
  int type = 1;
  Rgba color;
  Eigen::Isometry3d X_WB0 = Eigen::Isometry3d::Identity();
  const RobotModel* model = nullptr;
  double radius_m = 0.035;
};

struct ThreatInstance {
  std::string name;
  int type = 1;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  double range_m = 0;
};

}  // namespace

struct Renderer::Impl {
  std::unique_ptr<GlContext> ctx;
  GlFunctions gl;
  RendererOptions opt;

  GLuint lit = 0, ground = 0, sheet = 0, overlay = 0;
  struct {
    GLint vp, model, normal_matrix, body_color, override_color, light_dir, lighting;
  } lit_u{};
  struct {
    GLint vp, inside, outside, arena_min, arena_max, step, major, grid;
  } ground_u{};
  struct {
    GLint vp, rect, z, tex;
  } sheet_u{};
  GLint overlay_size = -1, overlay_font = -1;
  GLuint font_tex = 0;  // the glyphs of render/font.h side by side (internal::FontAtlas)

  Buffer statics, ground_quad, threat_cone, unit_quad, overlay_buf;
  std::map<std::string, RobotModel> robot_models;
  std::vector<RobotInstance> robots;
  std::unordered_map<std::string, int> robot_index;
  std::vector<ThreatInstance> threats;
  std::unordered_map<std::string, int> threat_index;
  sim::WorldDef world;  // arena, mission, UAV routes (no meshes)
  Eigen::AlignedBox3d bounds;
  long long static_triangles = 0;
  double grid_step = 0.1;

  // The frame: multisampled colour and depth (fbo_ms, when msaa_samples > 1)
  // and single-sampled (fbo), where the overlays are drawn and which is read back.
  GLuint fbo_ms = 0, color_ms = 0, depth_ms = 0, fbo = 0, color = 0, depth = 0;
  // The background (ground, grid lines, obstacles, threats) of the two cameras
  // seen most recently twice in a row (split view alternates two): resolved
  // colour and depth (ss) and, with multisampling, the samples (ms).
  struct Background {
    GLuint ss_fbo = 0, ss_color = 0, ss_depth = 0, ms_fbo = 0, ms_color = 0, ms_depth = 0;
    Eigen::Matrix4d vp = Eigen::Matrix4d::Zero();
    std::vector<char> destroyed;  // the threats' state it shows
    float panel_left = -1;        // and the side panel's edge
    bool valid = false;
    long used = 0;
  };
  Background bg[2];
  Eigen::Matrix4d seen[2] = {Eigen::Matrix4d::Zero(), Eigen::Matrix4d::Zero()};  // the last two frames' cameras
  long frame_no = 0;
  int fb_w = 0, fb_h = 0, samples = 0;
  std::vector<GLuint> grid_texs;  // one per scalar grid of the frame
  std::vector<std::uint8_t> readback, texels;
  Canvas canvas;

  ~Impl() {
    if (!ctx) return;
    ctx->MakeCurrent();
    DeleteFramebuffer();
    for (Buffer* b : {&statics, &ground_quad, &threat_cone, &unit_quad, &overlay_buf}) DeleteBuffer(*b);
    for (auto& [path, m] : robot_models)
      for (RobotPartGpu& part : m.parts) DeleteBuffer(part.buffer);
    if (!grid_texs.empty()) gl.DeleteTextures(static_cast<GLsizei>(grid_texs.size()), grid_texs.data());
    if (font_tex) gl.DeleteTextures(1, &font_tex);
    for (GLuint p : {lit, ground, sheet, overlay})
      if (p) gl.DeleteProgram(p);
  }

  void DeleteBuffer(Buffer& b) {
    if (b.vbo) gl.DeleteBuffers(1, &b.vbo);
    if (b.vao) gl.DeleteVertexArrays(1, &b.vao);
    b = Buffer{};
  }

  void DeleteFramebuffer() {
    std::vector<GLuint> fbs = {fbo_ms, fbo}, rbs = {color_ms, depth_ms, color, depth};
    for (const Background& b : bg) {
      fbs.insert(fbs.end(), {b.ss_fbo, b.ms_fbo});
      rbs.insert(rbs.end(), {b.ss_color, b.ss_depth, b.ms_color, b.ms_depth});
    }
    for (GLuint f : fbs)
      if (f) gl.DeleteFramebuffers(1, &f);
    for (GLuint r : rbs)
      if (r) gl.DeleteRenderbuffers(1, &r);
    fbo_ms = color_ms = depth_ms = fbo = color = depth = 0;
    for (Background& b : bg) b = Background{};
    fb_w = fb_h = 0;
  }

  GLuint Compile(GLenum type, const char* src, const char* name) {
    const GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      gl.DeleteShader(s);
      throw RenderError(std::string("Renderer: compiling shader ") + name + " failed: " + log);
    }
    return s;
  }

  GLuint Program(const char* vs, const char* fs, const char* name) {
    const GLuint v = Compile(GL_VERTEX_SHADER, vs, name);
    const GLuint f = Compile(GL_FRAGMENT_SHADER, fs, name);
    const GLuint p = gl.CreateProgram();
    gl.AttachShader(p, v);
    gl.AttachShader(p, f);
    gl.LinkProgram(p);
    gl.DeleteShader(v);
    gl.DeleteShader(f);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
      gl.DeleteProgram(p);
      throw RenderError(std::string("Renderer: linking program ") + name + " failed: " + log);
    }
    return p;
  }

  Buffer UploadLit(const std::vector<LitVertex>& v) {
    Buffer b;
    gl.GenVertexArrays(1, &b.vao);
    gl.BindVertexArray(b.vao);
    gl.GenBuffers(1, &b.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, b.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(LitVertex)), v.data(), GL_STATIC_DRAW);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LitVertex), reinterpret_cast<void*>(offsetof(LitVertex, p)));
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(LitVertex), reinterpret_cast<void*>(offsetof(LitVertex, n)));
    gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(LitVertex), reinterpret_cast<void*>(offsetof(LitVertex, c)));
    for (GLuint i = 0; i < 3; ++i) gl.EnableVertexAttribArray(i);
    b.count = static_cast<GLsizei>(v.size());
    return b;
  }

  Buffer UploadPositions(const std::vector<float>& xyz) {
    Buffer b;
    gl.GenVertexArrays(1, &b.vao);
    gl.BindVertexArray(b.vao);
    gl.GenBuffers(1, &b.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, b.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(xyz.size() * sizeof(float)), xyz.data(), GL_STATIC_DRAW);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(0);
    b.count = static_cast<GLsizei>(xyz.size() / 3);
    return b;
  }

  void Build(const sim::Model& model) {
    const sim::WorldDef& def = model.def();
    world.name = def.name;
    world.arena_min_m = def.arena_min_m;
    world.arena_max_m = def.arena_max_m;
    world.mission = def.mission;
    world.uavs = def.uavs;
    if (!def.arena_min_m.allFinite() || !def.arena_max_m.allFinite() ||
        !(def.arena_max_m.array() > def.arena_min_m.array()).all())
      throw RenderError("Renderer: world \"" + def.name + "\" has an empty or non-finite arena");
    bounds.setEmpty();
    bounds.extend(Eigen::Vector3d(def.arena_min_m.x(), def.arena_min_m.y(), 0));
    bounds.extend(Eigen::Vector3d(def.arena_max_m.x(), def.arena_max_m.y(), 0));

    // Static obstacles, baked in world coordinates.
    MeshBuilder mb;
    for (size_t i = 0; i < def.obstacles.size(); ++i) {
      const sim::ObstacleDef& o = def.obstacles[i];
      if (!o.X_WS.matrix().allFinite())
        throw RenderError("Renderer: obstacle \"" + o.name + "\" has a non-finite pose");
      const Rgba c{static_cast<float>(o.rgba[0]), static_cast<float>(o.rgba[1]), static_cast<float>(o.rgba[2]),
                   static_cast<float>(o.rgba[3])};
      switch (o.shape) {
        case sim::ShapeKind::kBox: mb.AddBox(o.box_size_m, o.X_WS, c); break;
        case sim::ShapeKind::kCylinder: mb.AddCylinder(o.radius_m, o.length_m, o.X_WS, c, 48); break;
        case sim::ShapeKind::kSphere: mb.AddSphere(o.radius_m, o.X_WS, c, 16, 32); break;
        case sim::ShapeKind::kMesh: mb.AddMesh(*model.assets().Mesh(o.mesh_path, o.mesh_scale, "Renderer"), o.X_WS, c); break;
      }
    }
    static_triangles = static_cast<long long>(mb.vertices().size() / 3);
    if (!mb.vertices().empty()) {
      statics = UploadLit(mb.vertices());
      bounds.extend(mb.bounds());
    }

    // Robots: one vertex buffer per URDF, drawn per instance.
    auto model_for = [&](const std::string& urdf) -> const RobotModel* {
      auto it = robot_models.find(urdf);
      if (it != robot_models.end()) return &it->second;
      const std::vector<internal::RobotPart> parts = internal::BuildRobotParts(model.assets().Urdf(urdf, "Renderer"), model.assets());
      RobotModel m;
      m.bounds.setEmpty();
      std::vector<Eigen::Isometry3d> X_BP(parts.size(), Eigen::Isometry3d::Identity());
      for (size_t i = 0; i < parts.size(); ++i) {
        if (i > 0) X_BP[i] = X_BP[parts[i].parent] * parts[i].X_PJ;
        const Eigen::AlignedBox3d& b = parts[i].mesh.bounds();
        if (!b.isEmpty())
          for (int k = 0; k < 8; ++k) m.bounds.extend(X_BP[i] * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
        RobotPartGpu g;
        g.parent = parts[i].parent;
        g.joint = parts[i].joint;
        g.X_PJ = parts[i].X_PJ;
        g.axis = parts[i].axis;
        if (!parts[i].mesh.vertices().empty()) g.buffer = UploadLit(parts[i].mesh.vertices());
        m.parts.push_back(g);
      }
      return &robot_models.emplace(urdf, std::move(m)).first->second;
    };
    auto add_robot = [&](const std::string& name, bool uav, int type, const sim::PoseDef& pose,
                         const std::string& urdf) {
      RobotInstance r;
      r.name = name;
      r.uav = uav;
      r.type = type;
      if (uav) {
        int k = 0;
        for (const sim::UavDef& u : model.uavs()) k += u.name < name;
        r.color = UavColor(k);
      } else {
        r.color = RobotColor(std::max(0, model.FindUgv(name)));
      }
      r.X_WB0 = sim::ToIsometry(pose);
      if (!r.X_WB0.matrix().allFinite()) throw RenderError("Renderer: robot \"" + name + "\" has a non-finite pose");
      r.model = model_for(urdf);
      if (!r.model->bounds.isEmpty()) {
        const Eigen::Vector3d s = r.model->bounds.sizes();
        r.radius_m = 0.5 * std::max(s.x(), s.y());
      }
      if (!robot_index.emplace(name, static_cast<int>(robots.size())).second)
        throw RenderError("Renderer: two robots are called \"" + name + "\"");
      robots.push_back(r);
      bounds.extend(r.X_WB0.translation());
    };
    for (const auto& u : def.ugvs) add_robot(u.name, false, u.type, u.pose, u.urdf_path);
    for (const auto& u : def.uavs) {
      add_robot(u.name, true, u.type, u.pose, u.urdf_path);
      for (const auto& w : u.waypoints_m) bounds.extend(Eigen::Vector3d(w.x(), w.y(), u.altitude_m));
    }

    for (const auto& t : def.threats) {
      ThreatInstance ti;
      ti.name = t.name;
      ti.type = t.type;
      ti.p_m = t.position_m;
      if (t.type >= 1 && t.type <= 3) ti.range_m = def.mission.engagement.threat_types[t.type - 1].attack_range_m;
      threat_index.emplace(t.name, static_cast<int>(threats.size()));
      threats.push_back(ti);
      bounds.extend(t.position_m);
    }
    {
      MeshBuilder cone;
      // A pylon: cone on a short base disc (frame at its foot).
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation().z() = 0.005;
      cone.AddCylinder(kPylonBaseM, 0.01, X, Rgba{1, 1, 1, -1}, 24);
      X.translation().z() = 0.01;
      cone.AddCone(0.022, 0.07, X, Rgba{1, 1, 1, -1}, 24);
      threat_cone = UploadLit(cone.vertices());
    }

    // Ground: the arena grown by its larger side on every border.
    const Eigen::Vector2d lo = def.arena_min_m, hi = def.arena_max_m;
    const double grow = 2 * (hi - lo).maxCoeff();
    const float x0 = static_cast<float>(lo.x() - grow), y0 = static_cast<float>(lo.y() - grow);
    const float x1 = static_cast<float>(hi.x() + grow), y1 = static_cast<float>(hi.y() + grow);
    ground_quad = UploadPositions({x0, y0, 0, x1, y0, 0, x1, y1, 0, x0, y0, 0, x1, y1, 0, x0, y1, 0});
    unit_quad = UploadPositions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0});
    grid_step = opt.grid_step_m > 0 ? opt.grid_step_m : NiceStep((hi - lo).maxCoeff() / 20);

    // Overlay buffer, refilled every frame.
    gl.GenVertexArrays(1, &overlay_buf.vao);
    gl.BindVertexArray(overlay_buf.vao);
    gl.GenBuffers(1, &overlay_buf.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, overlay_buf.vbo);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(CanvasVertex), reinterpret_cast<void*>(offsetof(CanvasVertex, x)));
    gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(CanvasVertex), reinterpret_cast<void*>(offsetof(CanvasVertex, r)));
    gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(CanvasVertex), reinterpret_cast<void*>(offsetof(CanvasVertex, u)));
    gl.EnableVertexAttribArray(0);
    gl.EnableVertexAttribArray(1);
    gl.EnableVertexAttribArray(2);
    const std::vector<std::uint8_t> atlas = internal::FontAtlas();
    gl.GenTextures(1, &font_tex);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, internal::kFontAtlasWidth, kGlyphHeight, 0, GL_RED, GL_UNSIGNED_BYTE, atlas.data());

    gl.BindVertexArray(0);
    internal::CheckGlError(gl, "Renderer: building buffers for world \"" + def.name + "\"");
  }

  void EnsureFramebuffer(int w, int h) {
    if (w == fb_w && h == fb_h && fbo) return;
    DeleteFramebuffer();
    GLint max_samples = 0, max_rb = 0;
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    if (w > max_rb || h > max_rb)
      throw RenderError("Renderer: image " + std::to_string(w) + "x" + std::to_string(h) +
                        " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_rb));
    samples = opt.msaa_samples > 1 ? std::min(opt.msaa_samples, static_cast<int>(max_samples)) : 0;
    auto make = [&](GLuint* f, GLuint* c, GLuint* d, int s) {
      gl.GenFramebuffers(1, f);
      gl.BindFramebuffer(GL_FRAMEBUFFER, *f);
      gl.GenRenderbuffers(1, c);
      gl.BindRenderbuffer(GL_RENDERBUFFER, *c);
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA8, w, h);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *c);
      if (d) {
        gl.GenRenderbuffers(1, d);
        gl.BindRenderbuffer(GL_RENDERBUFFER, *d);
        gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT24, w, h);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *d);
      }
      const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE) {
        char code[16];
        std::snprintf(code, sizeof code, "0x%04x", status);
        throw RenderError("Renderer: framebuffer " + std::to_string(w) + "x" + std::to_string(h) + " with " +
                          std::to_string(s) + " samples is incomplete (status " + code + ")");
      }
    };
    if (samples > 1) make(&fbo_ms, &color_ms, &depth_ms, samples);
    make(&fbo, &color, &depth, 0);
    for (Background& b : bg) {
      make(&b.ss_fbo, &b.ss_color, &b.ss_depth, 0);
      if (samples > 1) make(&b.ms_fbo, &b.ms_color, &b.ms_depth, samples);
    }
    fb_w = w;
    fb_h = h;
    internal::CheckGlError(gl, "Renderer: making the framebuffer");
  }

  // ---- 3-D pass ----------------------------------------------------------

  void SetModel(const Eigen::Isometry3d& X) {
    const Eigen::Matrix4f m = X.matrix().cast<float>();
    const Eigen::Matrix3f n = X.linear().inverse().transpose().cast<float>();
    gl.UniformMatrix4fv(lit_u.model, 1, GL_FALSE, m.data());
    gl.UniformMatrix3fv(lit_u.normal_matrix, 1, GL_FALSE, n.data());
  }

  void SetColor(GLint loc, const Rgba& c) { gl.Uniform4f(loc, c.r, c.g, c.b, c.a); }

  void SetDepthState() {
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_CULL_FACE);
  }

  void UseLit(const Eigen::Matrix4f& vp) {
    gl.UseProgram(lit);
    gl.UniformMatrix4fv(lit_u.vp, 1, GL_FALSE, vp.data());
    const Eigen::Vector3f light = Eigen::Vector3f(0.35f, -0.5f, 0.8f).normalized();
    gl.Uniform3f(lit_u.light_dir, light.x(), light.y(), light.z());
    gl.Uniform1f(lit_u.lighting, opt.lighting ? 1.0f : 0.0f);
    SetColor(lit_u.override_color, Rgba{0, 0, 0, 0});
    SetColor(lit_u.body_color, Rgba{0.6f, 0.6f, 0.6f, 1});
  }

  // What never changes for a camera: the ground with its grid lines, the
  // static obstacles and the threats (their state is part of the cache key).
  void DrawBackground(const Eigen::Matrix4f& vp) {
    SetDepthState();
    if (opt.ground) {
      gl.UseProgram(ground);
      gl.UniformMatrix4fv(ground_u.vp, 1, GL_FALSE, vp.data());
      gl.Uniform3f(ground_u.inside, 0.86f, 0.87f, 0.84f);
      gl.Uniform3f(ground_u.outside, 0.78f, 0.79f, 0.77f);
      gl.Uniform2f(ground_u.arena_min, static_cast<float>(world.arena_min_m.x()), static_cast<float>(world.arena_min_m.y()));
      gl.Uniform2f(ground_u.arena_max, static_cast<float>(world.arena_max_m.x()), static_cast<float>(world.arena_max_m.y()));
      gl.Uniform1f(ground_u.step, static_cast<float>(grid_step));
      gl.Uniform1f(ground_u.major, 5.0f);
      gl.Uniform1f(ground_u.grid, opt.grid ? 1.0f : 0.0f);
      gl.BindVertexArray(ground_quad.vao);
      gl.DrawArrays(GL_TRIANGLES, 0, ground_quad.count);
    }
    UseLit(vp);
    if (statics.count > 0) {
      SetModel(Eigen::Isometry3d::Identity());
      gl.BindVertexArray(statics.vao);
      gl.DrawArrays(GL_TRIANGLES, 0, statics.count);
    }
    gl.BindVertexArray(threat_cone.vao);
    for (size_t i = 0; i < threats.size(); ++i) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = threats[i].p_m;
      SetModel(X);
      SetColor(lit_u.body_color, threat_destroyed[i] ? kDestroyed : ThreatColor(threats[i].type));
      gl.DrawArrays(GL_TRIANGLES, 0, threat_cone.count);
    }
  }

  // The frame's scalar grids into textures (once per frame, drawn up to twice).
  void UploadGrids(const SceneState& state) {
    if (grid_texs.size() < state.grids.size()) {
      const size_t old = grid_texs.size();
      grid_texs.resize(state.grids.size());
      gl.GenTextures(static_cast<GLsizei>(grid_texs.size() - old), grid_texs.data() + old);
      for (size_t i = old; i < grid_texs.size(); ++i) {
        gl.BindTexture(GL_TEXTURE_2D, grid_texs[i]);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      }
    }
    for (size_t i = 0; i < state.grids.size(); ++i) {
      const ScalarGrid& g = state.grids[i];
      const auto [lo, hi] = GridRange(g, i);
      texels.resize(static_cast<size_t>(g.nx) * g.ny * 4);
      for (size_t k = 0; k < g.values.size(); ++k) {
        const double v = g.values[k];
        const Rgba c = std::isfinite(v) ? MapColor(g.colormap, hi > lo ? (v - lo) / (hi - lo) : 0.5) : Rgba{0, 0, 0, 0};
        const float a = std::isfinite(v) ? std::clamp(g.alpha, 0.0f, 1.0f) : 0.0f;
        texels[4 * k + 0] = static_cast<std::uint8_t>(std::lround(c.r * 255));
        texels[4 * k + 1] = static_cast<std::uint8_t>(std::lround(c.g * 255));
        texels[4 * k + 2] = static_cast<std::uint8_t>(std::lround(c.b * 255));
        texels[4 * k + 3] = static_cast<std::uint8_t>(std::lround(a * 255));
      }
      gl.BindTexture(GL_TEXTURE_2D, grid_texs[i]);
      gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, g.nx, g.ny, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels.data());
    }
  }

  // Scalar grids lie on the ground: blended, no depth writes; the
  // obstacles' depth hides them.
  void DrawGrids(const Eigen::Matrix4f& vp, const SceneState& state) {
    if (state.grids.empty()) return;
    SetDepthState();
    gl.UseProgram(sheet);
    gl.UniformMatrix4fv(sheet_u.vp, 1, GL_FALSE, vp.data());
    gl.Uniform1i(sheet_u.tex, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    // Pulled towards the camera by its depth slope: the single-sampled depth
    // here is one sample's of the resolved background, which a sheet 1 mm
    // above a sloping ground can miss between samples.
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(-2.0f, -4.0f);
    gl.BindVertexArray(unit_quad.vao);
    for (size_t i = 0; i < state.grids.size(); ++i) {
      const ScalarGrid& g = state.grids[i];
      gl.BindTexture(GL_TEXTURE_2D, grid_texs[i]);
      gl.Uniform4f(sheet_u.rect, static_cast<float>(g.min_m.x()), static_cast<float>(g.min_m.y()),
                   static_cast<float>(g.max_m.x()), static_cast<float>(g.max_m.y()));
      gl.Uniform1f(sheet_u.z, static_cast<float>(g.z_m));
      gl.DrawArrays(GL_TRIANGLES, 0, unit_quad.count);
    }
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
  }

  void DrawRobots(const Eigen::Matrix4f& vp) {
    SetDepthState();
    UseLit(vp);
    for (size_t i = 0; i < robots.size(); ++i) {
      const RobotInstance& r = robots[i];
      SetColor(lit_u.body_color, r.color);
      SetColor(lit_u.override_color, robot_alive[i] ? Rgba{0, 0, 0, 0} : Rgba{0.22f, 0.22f, 0.22f, 0.85f});
      const std::vector<RobotPartGpu>& parts = r.model->parts;
      part_pose.resize(parts.size());
      for (size_t k = 0; k < parts.size(); ++k) {
        if (k == 0) {
          part_pose[k] = robot_pose[i];
        } else {
          part_pose[k] = part_pose[parts[k].parent] * parts[k].X_PJ;
          part_pose[k].rotate(Eigen::AngleAxisd(robot_joints[i][k], parts[k].axis));
        }
        if (parts[k].buffer.count == 0) continue;
        SetModel(part_pose[k]);
        gl.BindVertexArray(parts[k].buffer.vao);
        gl.DrawArrays(GL_TRIANGLES, 0, parts[k].buffer.count);
      }
    }
    SetColor(lit_u.override_color, Rgba{0, 0, 0, 0});
  }

  // GL window rectangles (x, y from the bottom left, w, h) around the
  // robots' projected visual bounds, 3 px larger, overlapping ones merged;
  // one rectangle for the whole frame if a robot reaches behind the camera.
  struct WinRect {
    int x0, y0, x1, y1;
  };
  std::vector<WinRect> RobotRects(const Eigen::Matrix4d& vp, int w, int h, int right) const {
    std::vector<WinRect> rects;
    for (size_t i = 0; i < robots.size(); ++i) {
      const Eigen::AlignedBox3d& b = robots[i].model->bounds;
      if (b.isEmpty()) continue;
      // Wheels and gimbals turn inside the sphere around the box.
      const Eigen::Vector3d c = robot_pose[i] * b.center();
      const double r = 0.5 * b.sizes().norm();
      double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
      bool behind = false;
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d p = c + r * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
        const Eigen::Vector4d q = vp * p.homogeneous();
        if (!(q.w() > 1e-6)) {
          behind = true;
          break;
        }
        const double x = (q.x() / q.w() + 1) / 2 * w, y = (q.y() / q.w() + 1) / 2 * h;
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
      if (behind) return {{0, 0, right, h}};
      WinRect rr{std::max(0, static_cast<int>(std::floor(x0)) - 3), std::max(0, static_cast<int>(std::floor(y0)) - 3),
                 std::min(right, static_cast<int>(std::ceil(x1)) + 3), std::min(h, static_cast<int>(std::ceil(y1)) + 3)};
      if (rr.x1 > rr.x0 && rr.y1 > rr.y0) rects.push_back(rr);
    }
    // Merge overlapping rectangles until none overlap.
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t i = 0; i < rects.size() && !merged; ++i)
        for (size_t j = i + 1; j < rects.size() && !merged; ++j) {
          WinRect& a = rects[i];
          const WinRect& b = rects[j];
          if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
            a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
            rects.erase(rects.begin() + static_cast<long>(j));
            merged = true;
          }
        }
    }
    return rects;
  }

  std::pair<double, double> GridRange(const ScalarGrid& g, size_t i) const {
    double lo = g.lo, hi = g.hi;
    if (std::isnan(lo) || std::isnan(hi)) {
      double mn = INFINITY, mx = -INFINITY;
      for (double v : g.values)
        if (std::isfinite(v)) {
          mn = std::min(mn, v);
          mx = std::max(mx, v);
        }
      if (!std::isfinite(mn)) mn = mx = 0;
      if (std::isnan(lo)) lo = mn;
      if (std::isnan(hi)) hi = mx;
    }
    if (!std::isfinite(lo) || !std::isfinite(hi))
      throw RenderError("Renderer: SceneState.grids[" + std::to_string(i) + "]: lo and hi must be finite or NaN");
    return {lo, hi};
  }

  // ---- per-frame state -----------------------------------------------------

  std::vector<Eigen::Isometry3d> robot_pose, part_pose;
  std::vector<std::vector<double>> robot_joints;  // per robot, per part: its joint position [rad]
  std::vector<char> robot_alive, threat_destroyed;

  void ResolveState(const SceneState& state) {
    robot_pose.resize(robots.size());
    robot_joints.resize(robots.size());
    robot_alive.assign(robots.size(), 1);
    threat_destroyed.assign(threats.size(), 0);
    for (size_t i = 0; i < robots.size(); ++i) {
      robot_pose[i] = robots[i].X_WB0;
      robot_joints[i].assign(robots[i].model->parts.size(), 0.0);
    }
    for (const RobotPose& p : state.robots) {
      const auto it = robot_index.find(p.name);
      if (it == robot_index.end())
        throw RenderError("Renderer: SceneState.robots: no robot \"" + p.name + "\" in world \"" + world.name + "\"");
      if (!p.X_WB.matrix().allFinite())
        throw RenderError("Renderer: SceneState.robots: robot \"" + p.name + "\" has a non-finite pose");
      robot_pose[it->second] = p.X_WB;
      robot_alive[it->second] = p.alive;
      const std::vector<RobotPartGpu>& parts = robots[it->second].model->parts;
      for (const auto& [joint, q] : p.joints_rad) {
        if (!std::isfinite(q))
          throw RenderError("Renderer: SceneState.robots: robot \"" + p.name + "\" joint \"" + joint + "\" is not finite");
        for (size_t k = 1; k < parts.size(); ++k)
          if (parts[k].joint == joint) robot_joints[it->second][k] = q;
      }
    }
    for (const std::string& name : state.destroyed) {
      if (auto it = threat_index.find(name); it != threat_index.end()) threat_destroyed[it->second] = 1;
      else if (auto r = robot_index.find(name); r != robot_index.end()) robot_alive[r->second] = 0;
      else
        throw RenderError("Renderer: SceneState.destroyed: no threat or robot \"" + name + "\" in world \"" +
                          world.name + "\"");
    }
    for (size_t i = 0; i < state.grids.size(); ++i) {
      const ScalarGrid& g = state.grids[i];
      const std::string where = "Renderer: SceneState.grids[" + std::to_string(i) + "]";
      if (g.nx < 1 || g.ny < 1 || g.nx > 8192 || g.ny > 8192)
        throw RenderError(where + ": nx and ny must be in 1..8192");
      if (g.values.size() != static_cast<size_t>(g.nx) * g.ny)
        throw RenderError(where + ": " + std::to_string(g.values.size()) + " values for a " + std::to_string(g.nx) +
                          "x" + std::to_string(g.ny) + " grid");
      if (!g.min_m.allFinite() || !g.max_m.allFinite() || !(g.max_m.array() > g.min_m.array()).all() ||
          !std::isfinite(g.z_m))
        throw RenderError(where + ": min_m < max_m and z_m must be finite");
    }
  }

  // ---- overlay pass ----------------------------------------------------------

  struct Projector {
    Eigen::Matrix4d vp;
    int w, h;
    bool depth_test = false;  // perspective views: overlays carry their depth
    Eigen::Vector3d eye = Eigen::Vector3d::Zero();
    // Clip-space point; visible in front when w > kNearW.
    Eigen::Vector4d Clip(const Eigen::Vector3d& p) const { return vp * p.homogeneous(); }
    Eigen::Vector2f Screen(const Eigen::Vector4d& c) const {
      return Eigen::Vector2f(static_cast<float>((c.x() / c.w() + 1) / 2 * w),
                             static_cast<float>((1 - c.y() / c.w()) / 2 * h));
    }
    bool Project(const Eigen::Vector3d& p, Eigen::Vector2f* s) const {
      const Eigen::Vector4d c = Clip(p);
      if (!(c.w() > 1e-6)) return false;
      *s = Screen(c);
      return s->allFinite();
    }
    // Normalized-device depth of world point p, pulled 1.5 % of its distance
    // towards the eye so that lines on the ground stay in front of it; -1
    // (never hidden) without depth test.
    float Depth(const Eigen::Vector3d& p) const {
      if (!depth_test) return -1.0f;
      const Eigen::Vector4d c = Clip(p + 0.015 * (eye - p));
      if (!(c.w() > 1e-9)) return -1.0f;
      return static_cast<float>(std::clamp(c.z() / c.w(), -1.0, 1.0));
    }
  };

  struct Piece {
    std::vector<Eigen::Vector2f> xy;
    std::vector<float> z;
  };

  // Visible pieces of a 3-D polyline (clipped at the near side w = eps),
  // with the depth of each point.
  std::vector<Piece> ProjectPolyline(const Projector& pr, const std::vector<Eigen::Vector3d>& pts, bool closed) const {
    std::vector<Piece> pieces(1);
    const size_t n = pts.size();
    const size_t segments = closed ? n : (n > 0 ? n - 1 : 0);
    constexpr double kEps = 1e-6;
    // Points closer than 0.75 px to the last one kept are dropped (a trail
    // sampled every control period crowds them), except a piece's last.
    bool pending = false;
    Eigen::Vector2f pending_xy;
    float pending_z = 0;
    auto push = [&](const Eigen::Vector3d& p) {
      Piece& piece = pieces.back();
      const Eigen::Vector2f s = pr.Screen(pr.Clip(p));
      if (!piece.xy.empty() && (piece.xy.back() - s).norm() <= 0.75f) {
        pending = true;
        pending_xy = s;
        pending_z = pr.Depth(p);
        return;
      }
      pending = false;
      piece.xy.push_back(s);
      piece.z.push_back(pr.Depth(p));
    };
    auto finish = [&]() {
      if (pending && !pieces.back().xy.empty() && (pieces.back().xy.back() - pending_xy).norm() > 1e-3f) {
        pieces.back().xy.push_back(pending_xy);
        pieces.back().z.push_back(pending_z);
      }
      pending = false;
    };
    for (size_t i = 0; i < segments; ++i) {
      Eigen::Vector3d pa = pts[i], pb = pts[(i + 1) % n];
      const double wa = pr.Clip(pa).w(), wb = pr.Clip(pb).w();
      if (wa <= kEps && wb <= kEps) {
        finish();
        if (!pieces.back().xy.empty()) pieces.emplace_back();
        continue;
      }
      // Clip is linear in the world point: cut where w = 2 eps.
      bool cut_start = false, cut_end = false;
      if (wa <= kEps) {
        pa = pa + (kEps * 2 - wa) / (wb - wa) * (pb - pa);
        cut_start = true;
      } else if (wb <= kEps) {
        pb = pa + (kEps * 2 - wa) / (wb - wa) * (pb - pa);
        cut_end = true;
      }
      if (cut_start) {
        finish();
        if (!pieces.back().xy.empty()) pieces.emplace_back();
      }
      push(pa);
      push(pb);
      if (cut_end) {
        finish();
        pieces.emplace_back();
      }
    }
    finish();
    if (n == 1) {
      Eigen::Vector2f s;
      if (pr.Project(pts[0], &s)) {
        pieces.back().xy.push_back(s);
        pieces.back().z.push_back(pr.Depth(pts[0]));
      }
    }
    return pieces;
  }

  void DrawPieces(const std::vector<Piece>& pieces, float width, const Rgba& color, bool closed, bool dashed) {
    for (const Piece& p : pieces) canvas.Polyline(p.xy, width, color, closed && pieces.size() == 1, dashed, &p.z);
  }

  // ---- labels ------------------------------------------------------------------

  int frame_w = 1, frame_h = 1;
  float map_right = 1;     // right edge of the view (the side panel's left edge)
  float panel_bottom = 0;  // bottom of the side panel's contents
  float panel_left = -1;   // the side panel's left edge this frame (-1: none)

  using Box = internal::LabelBox;
  using Disc2 = internal::KeepClear;
  struct LabelRequest {
    Eigen::Vector2f anchor;
    float anchor_r;  // the anchor's own radius [px]: the label keeps clear of it
    std::string text;
    int scale;
    Rgba color;
    bool background;
    std::optional<Eigen::Vector2f> asked;  // top-left corner asked for, tried first
    float depth;
  };
  std::vector<Disc2> keep_clear;  // robots and markers of this frame
  std::vector<Box> placed;        // labels placed in this frame
  std::vector<Box> hud_boxes;     // floating HUD boxes of this frame
  std::vector<LabelRequest> label_requests;

  static float Overlap(const Box& a, const Box& b) { return internal::Overlap(a, b); }
  static float Overlap(const Box& a, const Disc2& d) { return internal::Overlap(a, d); }

  // Every label of the frame, in request order (robots first), by the greedy
  // placement of render/internal/label_layout.h; a label placed away from its
  // anchor gets a thin leader line.
  void PlaceLabels() {
    for (const LabelRequest& q : label_requests) {
      const auto size = TextSize(q.text, q.scale);
      const float pad = 2.0f * q.scale, bw = size[0] + 2 * pad, bh = size[1] + 2 * pad;
      std::optional<Eigen::Vector2f> asked;
      if (q.asked) asked = *q.asked - Eigen::Vector2f(pad, pad);
      const Box best = internal::PlaceLabel(q.anchor, q.anchor_r, bw, bh, 2.0f * q.scale, asked, keep_clear, placed,
                                            Box{0, 0, map_right, static_cast<float>(frame_h)});
      placed.push_back(best);
      canvas.SetDepth(-1.0f);
      const Eigen::Vector2f near(std::clamp(q.anchor.x(), best.x0, best.x1), std::clamp(q.anchor.y(), best.y0, best.y1));
      if ((near - q.anchor).norm() > q.anchor_r + 4.0f * q.scale) {
        const Eigen::Vector2f from = q.anchor + (near - q.anchor).normalized() * q.anchor_r;
        canvas.Line(from, near, std::max(1.0f, 0.6f * q.scale), Rgba{0.1f, 0.1f, 0.1f, 0.7f});
      }
      if (q.background) canvas.Rect(best.x0, best.y0, best.x1, best.y1, Rgba{1, 1, 1, 0.78f});
      canvas.Text(best.x0 + pad, best.y0 + pad, q.text, q.scale, q.color);
    }
  }

  // Text with its top-left corner at (x, y), moved inside the image (HUD).
  void DrawText(float x, float y, const std::string& text, int scale, const Rgba& color, bool background) {
    const auto size = TextSize(text, scale);
    const float pad = 3.0f * scale;
    x = std::clamp(x, pad, std::max(pad, static_cast<float>(frame_w - size[0]) - pad));
    y = std::clamp(y, pad, std::max(pad, static_cast<float>(frame_h - size[1]) - pad));
    canvas.SetDepth(-1.0f);
    if (background)
      canvas.Rect(x - 2 * scale, y - 2 * scale, x + size[0] + 2 * scale, y + size[1] + scale, Rgba{1, 1, 1, 0.7f});
    canvas.Text(x, y, text, scale, color);
  }

  // A screen-space marker shape at s (no label, no depth change).
  void DrawShape(const Eigen::Vector2f& s, MarkerShape shape, float r, const Rgba& color, bool filled,
                 const Rgba& outline) {
    if (!filled && shape != MarkerShape::kCross) {
      const float lw = std::max(1.5f, r / 5);
      std::vector<Eigen::Vector2f> pts;
      switch (shape) {
        case MarkerShape::kDisc:
          canvas.Ring(s, r, lw + 2, outline);
          canvas.Ring(s, r, lw, color);
          break;
        case MarkerShape::kSquare: pts = {{-r, -r}, {r, -r}, {r, r}, {-r, r}}; break;
        case MarkerShape::kDiamond: pts = {{0, -1.2f * r}, {1.2f * r, 0}, {0, 1.2f * r}, {-1.2f * r, 0}}; break;
        case MarkerShape::kTriangle: pts = {{0, -1.15f * r}, {r, 0.8f * r}, {-r, 0.8f * r}}; break;
        case MarkerShape::kCross: break;
      }
      for (auto& p : pts) p += s;
      if (!pts.empty()) {
        canvas.Polyline(pts, lw + 2, outline, true, false);
        canvas.Polyline(pts, lw, color, true, false);
      }
      return;
    }
    switch (shape) {
      case MarkerShape::kDisc:
        canvas.Disc(s, r + 1, outline);
        canvas.Disc(s, r, color);
        break;
      case MarkerShape::kSquare:
        canvas.Rect(s.x() - r - 1, s.y() - r - 1, s.x() + r + 1, s.y() + r + 1, outline);
        canvas.Rect(s.x() - r, s.y() - r, s.x() + r, s.y() + r, color);
        break;
      case MarkerShape::kDiamond: {
        const float o = r + 1.5f;
        canvas.ConvexPolygon({s + Eigen::Vector2f(0, -o), s + Eigen::Vector2f(o, 0), s + Eigen::Vector2f(0, o),
                              s + Eigen::Vector2f(-o, 0)},
                             outline);
        canvas.ConvexPolygon({s + Eigen::Vector2f(0, -r), s + Eigen::Vector2f(r, 0), s + Eigen::Vector2f(0, r),
                              s + Eigen::Vector2f(-r, 0)},
                             color);
        break;
      }
      case MarkerShape::kCross: {
        const float w = std::max(2.0f, r / 3);
        canvas.Line(s + Eigen::Vector2f(-r, -r), s + Eigen::Vector2f(r, r), w, color);
        canvas.Line(s + Eigen::Vector2f(-r, r), s + Eigen::Vector2f(r, -r), w, color);
        break;
      }
      case MarkerShape::kTriangle: {
        const float o = r + 1.5f;
        canvas.Triangle(s + Eigen::Vector2f(0, -o * 1.15f), s + Eigen::Vector2f(o, o * 0.8f),
                        s + Eigen::Vector2f(-o, o * 0.8f), outline);
        canvas.Triangle(s + Eigen::Vector2f(0, -r * 1.15f), s + Eigen::Vector2f(r, r * 0.8f),
                        s + Eigen::Vector2f(-r, r * 0.8f), color);
        break;
      }
    }
  }

  // A marker: its shape if `draw`; its disc (kept clear of labels) and its
  // label's request if `label`.
  void DrawMarker(const Projector& pr, const Marker& m, int hud, bool draw = true, bool label = true) {
    Eigen::Vector2f s;
    if (!pr.Project(m.p_m, &s)) return;
    const float r = std::max(1.0f, m.size_px / 2);
    if (label) {
      keep_clear.push_back({s, r + 1});
      if (!m.label.empty())
        label_requests.push_back({s, r + 2, m.label, hud, Rgba{0.05f, 0.05f, 0.05f, 1}, true, std::nullopt, -1});
    }
    if (!draw) return;
    canvas.SetDepth(pr.Depth(m.p_m));
    DrawShape(s, m.shape, r, m.color, m.filled, Rgba{0.05f, 0.05f, 0.05f, m.color.a});
    if (m.heading_rad && std::isfinite(*m.heading_rad)) {
      Eigen::Vector2f dir;
      if (ScreenDirection(pr, m.p_m, *m.heading_rad, &dir))
        canvas.Arrow(s, dir, std::max(2.2f * r, 12.0f), std::max(1.5f, r / 4), Rgba{0.05f, 0.05f, 0.05f, m.color.a});
    }
  }

  // Screen direction of the world heading at p (unit), false if degenerate.
  bool ScreenDirection(const Projector& pr, const Eigen::Vector3d& p, double heading, Eigen::Vector2f* dir) const {
    Eigen::Vector2f a, b;
    const double step = 0.01 * std::max(1e-3, (world.arena_max_m - world.arena_min_m).maxCoeff());
    if (!pr.Project(p, &a) || !pr.Project(p + step * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0), &b))
      return false;
    const Eigen::Vector2f d = b - a;
    if (!(d.norm() > 1e-4f)) return false;
    *dir = d.normalized();
    return true;
  }

  // The outline of RobotTypeShape(type) on the ground around p, turned by yaw, of circumradius r.
  static std::vector<Eigen::Vector3d> TypeOutline(int type, const Eigen::Vector3d& p, double yaw, double r) {
    std::vector<Eigen::Vector3d> pts;
    auto ring = [&](int n, double phase, double radius) {
      for (int k = 0; k < n; ++k) {
        const double a = yaw + phase + 2 * std::numbers::pi * k / n;
        pts.push_back(p + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.001));
      }
    };
    switch (RobotTypeShape(type)) {
      case MarkerShape::kDisc: ring(40, 0, r); break;
      case MarkerShape::kSquare: ring(4, std::numbers::pi / 4, r * 1.25); break;
      case MarkerShape::kDiamond: ring(4, 0, r * 1.3); break;
      default: ring(3, 0, r * 1.4); break;
    }
    return pts;
  }

  // ---- HUD -------------------------------------------------------------------------

  // The symbol of a legend entry in a sw x sh box at (x, y).
  void DrawLegendSymbol(const LegendEntry& e, float x, float y, float sw, float sh, int hud) {
    const float cy = y + sh / 2;
    switch (e.symbol) {
      case LegendSymbol::kLine: canvas.Line({x, cy}, {x + sw, cy}, 2.0f * hud, e.color); break;
      case LegendSymbol::kDashedLine: canvas.Polyline({{x, cy}, {x + sw, cy}}, 1.5f * hud, e.color, false, true); break;
      case LegendSymbol::kMarker:
        DrawShape({x + sw / 2, cy}, e.shape, sh * 0.38f, e.color, e.filled, Rgba{0.05f, 0.05f, 0.05f, 1});
        break;
    }
  }

  // Height of a legend / status list of n lines at scale s.
  static float ListHeight(size_t n, int s) { return static_cast<float>(n) * (kLineAdvance + 2) * s; }

  // The legend at (x, y), at most `width` wide; returns its height.
  float DrawLegend(const std::vector<LegendEntry>& legend, float x, float y, int hud) {
    const float line = (kLineAdvance + 2.0f) * hud, sw = 16.0f * hud, sh = kGlyphHeight * hud;
    for (size_t i = 0; i < legend.size(); ++i) {
      const float yy = y + i * line;
      DrawLegendSymbol(legend[i], x, yy, sw, sh, hud);
      canvas.Text(x + sw + 5.0f * hud, yy, legend[i].text, hud, Rgba{0.05f, 0.05f, 0.05f, 1});
    }
    return ListHeight(legend.size(), hud);
  }

  float DrawStatus(const std::vector<StatusLine>& status, float x, float y, int hud) {
    const float line = (kLineAdvance + 2.0f) * hud, sh = kGlyphHeight * hud;
    for (size_t i = 0; i < status.size(); ++i) {
      const float yy = y + i * line;
      float tx = x;
      if (status[i].color.a > 0) {
        canvas.Rect(x - 1, yy - 1, x + sh + 1, yy + sh + 1, Rgba{0.05f, 0.05f, 0.05f, 1});
        canvas.Rect(x, yy, x + sh, yy + sh, status[i].color);
        tx += sh + 5.0f * hud;
      }
      canvas.Text(tx, yy, status[i].text, hud, Rgba{0.05f, 0.05f, 0.05f, 1});
    }
    return ListHeight(status.size(), hud);
  }

  static float LegendWidth(const std::vector<LegendEntry>& legend, int hud) {
    int w = 0;
    for (const auto& e : legend) w = std::max(w, TextSize(e.text, hud)[0]);
    return static_cast<float>(w) + 21.0f * hud;
  }
  static float StatusWidth(const std::vector<StatusLine>& status, int hud) {
    float w = 0;
    for (const auto& l : status)
      w = std::max(w, static_cast<float>(TextSize(l.text, hud)[0]) + (l.color.a > 0 ? 13.0f * hud : 0.0f));
    return w;
  }

  // A colour bar, vertical (x0, y0)-(x1, y1) with the range at its right, or
  // horizontal with the range under it; the title above.
  void DrawColorBar(const ScalarGrid& g, size_t i, float x0, float y0, float x1, float y1, bool vertical, int hud) {
    const Rgba ink{0.05f, 0.05f, 0.05f, 1};
    const auto [lo, hi] = GridRange(g, i);
    const std::string top = FormatNumber(hi), bottom = FormatNumber(lo);
    constexpr int kSteps = 48;
    if (vertical) {
      for (int k = 0; k < kSteps; ++k) {
        const float a = y0 + (y1 - y0) * k / kSteps, b = y0 + (y1 - y0) * (k + 1) / kSteps;
        canvas.GradientRect(x0, a, x1, b, MapColor(g.colormap, 1.0 - static_cast<double>(k) / kSteps),
                            MapColor(g.colormap, 1.0 - static_cast<double>(k + 1) / kSteps));
      }
      canvas.Text(x1 + 3.0f * hud, y0 - 3.0f * hud, top, hud, ink);
      canvas.Text(x1 + 3.0f * hud, y1 - 5.0f * hud, bottom, hud, ink);
    } else {
      for (int k = 0; k < kSteps; ++k) {
        const float a = x0 + (x1 - x0) * k / kSteps, b = x0 + (x1 - x0) * (k + 1) / kSteps;
        const Rgba c = MapColor(g.colormap, (k + 0.5) / kSteps);
        canvas.Rect(a, y0, b + 0.5f, y1, c);
      }
      canvas.Text(x0, y1 + 3.0f * hud, bottom, hud, ink);
      canvas.Text(x1 - TextSize(top, hud)[0], y1 + 3.0f * hud, top, hud, ink);
    }
    if (!g.title.empty()) canvas.Text(x0, y0 - 11.0f * hud, g.title, hud, ink);
  }

  static float PanelLeft(const SceneState& state, const HudLayout& layout) {
    return std::isnan(layout.panel_left_px) ? state.hud.panel_left_px : layout.panel_left_px;
  }

  // The side panel's background and the scale bar.
  void DrawFixedHud(const Camera& camera, int hud) {
    const int w = frame_w, h = frame_h;
    const Rgba ink{0.05f, 0.05f, 0.05f, 1};
    canvas.SetDepth(-1.0f);
    if (panel_left >= 0) {
      const float x0 = panel_left;
      canvas.Rect(x0, 0, static_cast<float>(w), static_cast<float>(h), Rgba{0.97f, 0.97f, 0.96f, 1});
      canvas.Rect(x0, 0, x0 + std::max(1.0f, 0.5f * hud), static_cast<float>(h), Rgba{0.55f, 0.55f, 0.55f, 1});
    }
    if (opt.scale_bar && camera.projection == ProjectionKind::kOrthographic) {
      const double mpp = MetresPerPixel(camera, w, h);
      const double length_m = NiceStep(0.22 * map_right * mpp);
      const float length_px = static_cast<float>(length_m / mpp);
      const float x0 = map_right - 12.0f * hud - length_px, y = static_cast<float>(h) - 10.0f * hud;
      char buf[32];
      if (length_m < 1) std::snprintf(buf, sizeof buf, "%g cm", length_m * 100);
      else std::snprintf(buf, sizeof buf, "%g m", length_m);
      canvas.Rect(x0 - 4.0f * hud, y - 16.0f * hud, x0 + length_px + 4.0f * hud, y + 4.0f * hud, Rgba{1, 1, 1, 0.7f});
      canvas.Rect(x0, y - 2.0f * hud, x0 + length_px, y, ink);
      canvas.Rect(x0, y - 6.0f * hud, x0 + 1.5f * hud, y, ink);
      canvas.Rect(x0 + length_px - 1.5f * hud, y - 6.0f * hud, x0 + length_px, y, ink);
      canvas.Text(x0 + length_px / 2 - TextSize(buf, hud)[0] / 2.0f, y - 14.0f * hud, buf, hud, ink);
    }
  }

  // The clock, note, legend, status, colour bars and banner, as `layout` lets them.
  void DrawHud(const SceneState& state, const HudLayout& layout, int hud) {
    const int w = frame_w, h = frame_h;
    const Rgba ink{0.05f, 0.05f, 0.05f, 1};
    Hud H = state.hud;  // small: texts and lists
    if (!layout.clock) H.clock = false;
    if (!layout.note) H.note.clear();
    if (!layout.legend) H.legend.clear();
    if (!layout.status) H.status.clear();
    if (!layout.banner) H.banner.clear();
    H.panel_left_px = panel_left;
    auto bar = [&](const ScalarGrid& g) { return layout.color_bars && g.color_bar; };
    canvas.SetDepth(-1.0f);
    char clock[48] = "";
    if (H.clock && std::isfinite(state.time_s)) std::snprintf(clock, sizeof clock, "t = %.2f s", state.time_s);
    const int big = hud + (w >= 900 ? 1 : 0);

    if (H.panel_left_px >= 0) {
      // The side panel: clock, note, legend, status, colour bars, top down.
      const float x0 = H.panel_left_px, pad = 10.0f * hud;
      float y = pad;
      const float x = x0 + pad;
      if (clock[0]) {
        canvas.Text(x, y, clock, big, ink);
        y += (kLineAdvance + 2.0f) * big;
      }
      if (!H.note.empty()) {
        canvas.Text(x, y, H.note, hud, Rgba{0.7f, 0.1f, 0.05f, 1});
        y += (kLineAdvance + 2.0f) * hud;
      }
      if (!H.legend.empty()) {
        y += 0.8f * pad;
        y += DrawLegend(H.legend, x, y, hud);
      }
      if (!H.status.empty()) {
        y += 0.8f * pad;
        y += DrawStatus(H.status, x, y, hud);
      }
      for (size_t i = 0; i < state.grids.size(); ++i) {
        if (!bar(state.grids[i])) continue;
        y += 0.8f * pad + 11.0f * hud;
        const float bar_h = 10.0f * hud;
        DrawColorBar(state.grids[i], i, x, y, static_cast<float>(w) - pad, y + bar_h, false, hud);
        y += bar_h + 12.0f * hud;
      }
      panel_bottom = y;
    } else {
      // Floating: clock and note top left; status top right; legend bottom
      // left; colour bars along the right edge under the status.
      float ly = 6.0f * hud;
      if (clock[0]) {
        DrawText(6.0f * hud, ly, clock, big, ink, true);
        hud_boxes.push_back({0, 0, 8.0f * hud + TextSize(clock, big)[0], ly + TextSize(clock, big)[1] + 2.0f * hud});
        ly += (kLineAdvance + 3.0f) * big;
      }
      if (!H.note.empty()) {
        DrawText(6.0f * hud, ly, H.note, hud, Rgba{0.7f, 0.1f, 0.05f, 1}, true);
        hud_boxes.push_back({0, ly, 8.0f * hud + TextSize(H.note, hud)[0], ly + TextSize(H.note, hud)[1] + 2.0f * hud});
      }
      const float pad = 5.0f * hud;
      float right_y = 6.0f * hud;
      if (!H.status.empty()) {
        const float sw = StatusWidth(H.status, hud), sh = ListHeight(H.status.size(), hud);
        const float x = static_cast<float>(w) - 6.0f * hud - sw - pad;
        canvas.Rect(x - pad, right_y, x + sw + pad, right_y + sh + 2 * pad, Rgba{1, 1, 1, 0.8f});
        hud_boxes.push_back({x - pad, right_y, x + sw + pad, right_y + sh + 2 * pad});
        DrawStatus(H.status, x, right_y + pad, hud);
        right_y += sh + 2 * pad + 6.0f * hud;
      }
      if (!H.legend.empty()) {
        const float lw = LegendWidth(H.legend, hud), lh = ListHeight(H.legend.size(), hud);
        const float x = 6.0f * hud + pad, y = static_cast<float>(h) - 6.0f * hud - lh - 2 * pad;
        canvas.Rect(x - pad, y, x + lw + pad, y + lh + 2 * pad, Rgba{1, 1, 1, 0.8f});
        hud_boxes.push_back({x - pad, y, x + lw + pad, y + lh + 2 * pad});
        DrawLegend(H.legend, x, y + pad, hud);
      }
      float right = static_cast<float>(w) - 8.0f * hud;
      for (size_t i = 0; i < state.grids.size(); ++i) {
        const ScalarGrid& g = state.grids[i];
        if (!bar(g)) continue;
        const auto [lo, hi] = GridRange(g, i);
        const int label_w = std::max(TextSize(FormatNumber(hi), hud)[0], TextSize(FormatNumber(lo), hud)[0]);
        const float bar_w = 12.0f * hud;
        const float y0 = std::max(0.2f * h, right_y + 18.0f * hud), y1 = std::max(y0 + 20.0f * hud, 0.75f * h);
        const float x1 = right - label_w - 4.0f * hud, x0 = x1 - bar_w;
        canvas.Rect(x0 - 4.0f * hud, y0 - 16.0f * hud, right + 2.0f * hud, y1 + 14.0f * hud, Rgba{1, 1, 1, 0.75f});
        DrawColorBar(g, i, x0, y0, x1, y1, true, hud);
        right = x0 - 10.0f * hud;
      }
    }

    if (!H.banner.empty()) {
      // The banner: in the side panel under the status, else centred over
      // the view at the top or the bottom, wherever it covers fewer robots.
      const int s = H.panel_left_px >= 0 ? big : big + 1;
      int bw = 0;
      for (const auto& l : H.banner) bw = std::max(bw, TextSize(l, s)[0]);
      const float line = (kLineAdvance + 2.0f) * s, pad = 6.0f * s;
      const float bh = line * H.banner.size() - 2.0f * s;
      Box box;
      const bool in_panel = H.panel_left_px >= 0 && panel_bottom + 12.0f * hud + bh + 2 * pad <= h - 4.0f * hud &&
                            H.panel_left_px + 10.0f * hud + bw + 2 * pad <= w;
      if (in_panel) {
        const float x0 = H.panel_left_px + 10.0f * hud;
        box = {x0, panel_bottom + 12.0f * hud, x0 + bw + 2 * pad, panel_bottom + 12.0f * hud + bh + 2 * pad};
      } else {
        // Over the view (left of the panel, if any), where it covers least.
        const float view_w = H.panel_left_px >= 0 ? H.panel_left_px : static_cast<float>(w);
        const float x0 = std::max(2.0f, view_w / 2.0f - bw / 2.0f - pad);
        const float bx = x0 + bw + 2 * pad, by = bh + 2 * pad;
        const Box candidates[] = {{x0, 0.06f * h, bx, 0.06f * h + by},
                                  {x0, 0.94f * h - by, bx, 0.94f * h},
                                  {x0, 0.5f * (h - by), bx, 0.5f * (h + by)}};
        float best = 0;
        for (size_t c = 0; c < 3; ++c) {
          float score = 0;
          for (const Disc2& d : keep_clear) score += 8 * Overlap(candidates[c], d);
          for (const Box& b : hud_boxes) score += Overlap(candidates[c], b);
          if (c == 0 || score < best) {
            best = score;
            box = candidates[c];
          }
        }
      }
      hud_boxes.push_back(box);
      canvas.Rect(box.x0 - 2, box.y0 - 2, box.x1 + 2, box.y1 + 2, Rgba{0.1f, 0.1f, 0.1f, 0.9f});
      canvas.Rect(box.x0, box.y0, box.x1, box.y1, Rgba{1, 1, 0.92f, 0.95f});
      for (size_t i = 0; i < H.banner.size(); ++i) canvas.Text(box.x0 + pad, box.y0 + pad + i * line, H.banner[i], s, ink);
    }

  }

  // ---- all overlays ------------------------------------------------------------------

  // The overlays in two passes. kStatic: what only the camera, the frame's
  // layout and the threats' state decide (arena outline, attack ranges, UAV
  // routes, fixed mission markers, crossed-out threats, the scale bar, the
  // side panel's background), drawn with the cached background. kDynamic:
  // the rest, the labels and the HUD, every frame.
  enum class Pass { kStatic, kDynamic };

  void DrawOverlays(const Camera& camera, const Projector& pr, const SceneState& state, const HudLayout& layout,
                    Pass pass) {
    canvas.Clear();
    const bool fixed = pass == Pass::kStatic, moving = pass == Pass::kDynamic;
    const int w = pr.w, h = pr.h;
    frame_w = w;
    frame_h = h;
    panel_left = PanelLeft(state, layout);
    map_right = panel_left >= 0 ? std::min(panel_left, static_cast<float>(w)) : w;
    placed.clear();
    keep_clear.clear();
    hud_boxes.clear();
    label_requests.clear();
    const int hud = std::max(1, static_cast<int>(std::lround(std::min(w, h) / 300.0)));
    const Rgba ink{0.05f, 0.05f, 0.05f, 1};

    // Robots on screen first: labels keep clear of them.
    robot_screen.assign(robots.size(), Disc2{Eigen::Vector2f::Zero(), -1});
    for (size_t i = 0; i < robots.size() && moving; ++i) {
      const Eigen::Vector3d p = robot_pose[i].translation();
      Eigen::Vector2f s;
      if (!pr.Project(p, &s)) continue;
      const float radius_px = static_cast<float>(robots[i].radius_m * PixelsPerMetre(camera, pr, p));
      robot_screen[i] = {s, std::max(radius_px, 3.0f) * 1.3f + 3.0f * hud};
      keep_clear.push_back(robot_screen[i]);
      if (opt.robot_labels)
        label_requests.push_back({s, robot_screen[i].r, robots[i].name, hud, ink, true, std::nullopt, -1});
    }

    if (opt.arena_outline && fixed) {
      const Eigen::Vector2d lo = world.arena_min_m, hi = world.arena_max_m;
      const std::vector<Eigen::Vector3d> rect = {{lo.x(), lo.y(), 0}, {hi.x(), lo.y(), 0}, {hi.x(), hi.y(), 0}, {lo.x(), hi.y(), 0}};
      DrawPieces(ProjectPolyline(pr, rect, true), 1.5f * hud, Rgba{0.3f, 0.3f, 0.32f, 0.9f}, true, false);
    }
    auto circle_points = [](const Eigen::Vector3d& c, double r) {
      std::vector<Eigen::Vector3d> pts(72);
      for (int k = 0; k < 72; ++k) {
        const double a = 2 * std::numbers::pi * k / 72;
        pts[k] = c + r * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      }
      return pts;
    };
    auto draw_circle = [&](const Circle& c) {
      if (!c.center_m.allFinite() || !(c.radius_m > 0) || !std::isfinite(c.radius_m)) return;
      const auto pts = circle_points(c.center_m, c.radius_m);
      if (c.fill) {
        // A fan from the centre, each vertex at its own depth.
        Eigen::Vector2f sc;
        if (pr.Project(c.center_m, &sc)) {
          const float zc = pr.Depth(c.center_m);
          std::vector<Eigen::Vector2f> s(pts.size());
          std::vector<float> z(pts.size());
          bool all = true;
          for (size_t k = 0; k < pts.size() && all; ++k) {
            all = pr.Project(pts[k], &s[k]);
            z[k] = pr.Depth(pts[k]);
          }
          if (all) {
            canvas.SetDepth(zc);
            canvas.ConvexPolygon(s, *c.fill);
          }
        }
      }
      DrawPieces(ProjectPolyline(pr, pts, true), c.width_px, c.color, true, false);
    };
    if (opt.threat_ranges && fixed)
      for (size_t i = 0; i < threats.size(); ++i) {
        if (!(threats[i].range_m > 0)) continue;
        Circle c;
        c.center_m = Eigen::Vector3d(threats[i].p_m.x(), threats[i].p_m.y(), 0.002);
        c.radius_m = threats[i].range_m;
        const Rgba tc = threat_destroyed[i] ? kDestroyed : ThreatColor(threats[i].type);
        c.color = WithAlpha(tc, 0.9f);
        c.fill = WithAlpha(tc, 0.12f);
        c.width_px = 1.5f * hud;
        draw_circle(c);
      }
    if (moving)
      for (const Circle& c : state.circles) draw_circle(c);

    if (opt.uav_routes && fixed)
      for (const auto& u : world.uavs) {
        if (u.waypoints_m.size() < 2) continue;
        std::vector<Eigen::Vector3d> pts;
        for (const auto& p : u.waypoints_m) pts.emplace_back(p.x(), p.y(), u.altitude_m);
        const int k = robot_index.count(u.name) ? robot_index.at(u.name) : -1;
        const Rgba c = k >= 0 ? robots[k].color : RobotTypeColor(u.type);
        DrawPieces(ProjectPolyline(pr, pts, u.loop), 1.2f * hud, WithAlpha(c, 0.7f), u.loop, true);
      }
    for (size_t i = 0; i < state.polylines.size() && moving; ++i) {
      const Polyline& l = state.polylines[i];
      for (const auto& p : l.points_m)
        if (!p.allFinite())
          throw RenderError("Renderer: SceneState.polylines[" + std::to_string(i) + "] has a non-finite point");
      DrawPieces(ProjectPolyline(pr, l.points_m, l.closed), l.width_px, l.color, l.closed, l.dashed);
    }

    if (opt.mission) {
      const auto& m = world.mission;
      const float size = 9.0f * hud;
      if (m.start_m) {
        Marker k;
        k.p_m = Eigen::Vector3d(m.start_m->x(), m.start_m->y(), 0);
        k.shape = MarkerShape::kSquare;
        k.color = Rgba{0.95f, 0.95f, 0.95f, 1};
        k.filled = false;
        k.size_px = size * 2;
        k.label = "start";
        DrawMarker(pr, k, hud, fixed, moving);
      }
      if (m.goal_m) {
        Marker k;
        k.p_m = Eigen::Vector3d(m.goal_m->x(), m.goal_m->y(), 0);
        k.shape = MarkerShape::kDiamond;
        k.color = Rgba{1.0f, 0.85f, 0.1f, 1};
        k.filled = false;
        k.size_px = size * 2.2f;
        k.label = "goal";
        for (const auto& r : m.rendezvous)  // a target at the goal names it already
          if ((r.position_m - *m.goal_m).norm() < 1e-6 && r.velocity_mps.norm() == 0) k.label.clear();
        DrawMarker(pr, k, hud, fixed, moving);
      }
      const double t = std::isfinite(state.time_s) ? state.time_s : 0.0;
      for (const auto& r : m.rendezvous) {
        Marker k;
        const Eigen::Vector2d p = r.position_m + t * r.velocity_mps;
        k.p_m = Eigen::Vector3d(p.x(), p.y(), 0);
        k.shape = MarkerShape::kTriangle;
        k.color = Rgba{0.1f, 0.75f, 0.8f, 1};
        k.size_px = size;
        if (r.velocity_mps.norm() > 0) k.heading_rad = std::atan2(r.velocity_mps.y(), r.velocity_mps.x());
        for (const auto& a : m.arrivals)  // desired arrival heading, if any
          if (a.target == r.name && a.heading_rad && !k.heading_rad) k.heading_rad = *a.heading_rad;
        k.label = r.name;
        const bool still = r.velocity_mps.norm() == 0;  // a moving target moves with the frames
        DrawMarker(pr, k, hud, still ? fixed : moving, moving);
      }
    }
    for (const Marker& m : state.markers) {
      if (!moving) break;
      if (!m.p_m.allFinite()) throw RenderError("Renderer: SceneState.markers: non-finite position");
      DrawMarker(pr, m, hud);
    }

    // Destroyed threats crossed out: a dark cross on a light one, reaching
    // past the pylon's base (radius kPylonBaseM), so that it reads on the
    // dark pylon and on the ground; robots: type outline, heading arrow, name.
    for (size_t i = 0; i < threats.size(); ++i) {
      if (!threat_destroyed[i]) continue;
      const float base_px = static_cast<float>(kPylonBaseM * PixelsPerMetre(camera, pr, threats[i].p_m));
      Marker k;
      k.p_m = threats[i].p_m;
      k.shape = MarkerShape::kCross;
      k.size_px = std::max(10.0f * hud, 3.2f * base_px);
      Marker halo = k;
      halo.color = Rgba{1, 1, 1, 0.9f};
      halo.size_px = k.size_px + 4.0f * hud;
      DrawMarker(pr, halo, hud, fixed, false);
      k.color = Rgba{0.1f, 0.1f, 0.1f, 0.95f};
      DrawMarker(pr, k, hud, fixed, false);
    }
    for (size_t i = 0; i < robots.size(); ++i) {
      if (robot_screen[i].r < 0) continue;
      const Eigen::Vector3d p = robot_pose[i].translation();
      const Eigen::Vector3d ground(p.x(), p.y(), robots[i].uav ? p.z() : 0.0);
      const Eigen::Vector2f s = robot_screen[i].c;
      const float ring = robot_screen[i].r - 2.0f * hud;
      const double yaw = std::atan2(robot_pose[i](1, 0), robot_pose[i](0, 0));
      canvas.SetDepth(pr.Depth(ground));
      if (opt.robot_types) {
        const Rgba c = robot_alive[i] ? robots[i].color : kDestroyed;
        if (pr.depth_test) {
          // 3-D views: the outline lies on the ground around the robot, turned with it.
          const std::vector<Eigen::Vector3d> outline = TypeOutline(robots[i].type, ground, yaw, 1.45 * robots[i].radius_m);
          DrawPieces(ProjectPolyline(pr, outline, true), 4.0f * hud, Rgba{0.05f, 0.05f, 0.05f, 0.9f}, true, false);
          DrawPieces(ProjectPolyline(pr, outline, true), 2.0f * hud, WithAlpha(c, 0.95f), true, false);
        } else {
          DrawShape(s, RobotTypeShape(robots[i].type), ring, WithAlpha(c, 0.95f), false, Rgba{0.05f, 0.05f, 0.05f, 0.9f});
        }
      }
      if (opt.robot_headings && pr.depth_test) {
        // 3-D views: an arrow on the ground ahead of the robot.
        const Eigen::Vector3d u(std::cos(yaw), std::sin(yaw), 0), n(-u.y(), u.x(), 0);
        const double r = robots[i].radius_m;
        const Eigen::Vector3d a = ground + 1.5 * r * u + Eigen::Vector3d(0, 0, 0.001), tip = a + 1.3 * r * u;
        const Rgba ink_arrow{0.05f, 0.05f, 0.05f, 0.9f};
        DrawPieces(ProjectPolyline(pr, {a, tip}, false), 2.0f * hud, ink_arrow, false, false);
        DrawPieces(ProjectPolyline(pr, {tip - 0.5 * r * u + 0.35 * r * n, tip, tip - 0.5 * r * u - 0.35 * r * n}, false),
                   2.0f * hud, ink_arrow, false, false);
      } else if (opt.robot_headings) {
        Eigen::Vector2f dir;
        if (ScreenDirection(pr, p, yaw, &dir))
          canvas.Arrow(s, dir, std::max(ring * 1.35f, 9.0f * hud), 1.5f * hud, Rgba{0.05f, 0.05f, 0.05f, 0.9f});
      }
    }
    for (const Label& l : state.labels) {
      if (!moving) break;
      Eigen::Vector2f s;
      if (!l.p_m.allFinite()) throw RenderError("Renderer: SceneState.labels: non-finite position");
      if (!pr.Project(l.p_m, &s)) continue;
      label_requests.push_back({s, std::max(2.0f, std::min(std::abs(l.offset_px.x()), std::abs(l.offset_px.y())) - 2),
                                l.text, std::max(1, l.scale), l.color, l.background, Eigen::Vector2f(s + l.offset_px), -1});
    }
    // Labels after every shape (over them, placed among them), then the HUD.
    // What lies in the world stays left of the side panel (a scissor).
    const size_t world_vertices = canvas.vertices().size();
    if (moving) {
      // The HUD first, so that the labels keep clear of its boxes.
      DrawHud(state, layout, hud);
      placed = hud_boxes;
      PlaceLabels();
    } else {
      DrawFixedHud(camera, hud);
    }

    if (canvas.vertices().empty()) return;
    if (pr.depth_test) {
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_LEQUAL);
    } else {
      gl.Disable(GL_DEPTH_TEST);
    }
    gl.DepthMask(GL_FALSE);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.UseProgram(overlay);
    gl.Uniform2f(overlay_size, static_cast<float>(w), static_cast<float>(h));
    gl.Uniform1i(overlay_font, 1);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindVertexArray(overlay_buf.vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, overlay_buf.vbo);
    const auto& v = canvas.vertices();
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(CanvasVertex)), v.data(), GL_STREAM_DRAW);
    if (panel_left >= 0 && world_vertices > 0) {
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(0, 0, static_cast<GLsizei>(std::lround(map_right)), h);
      gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(world_vertices));
      gl.Disable(GL_SCISSOR_TEST);
      if (v.size() > world_vertices)
        gl.DrawArrays(GL_TRIANGLES, static_cast<GLint>(world_vertices), static_cast<GLsizei>(v.size() - world_vertices));
    } else {
      gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size()));
    }
    gl.Disable(GL_BLEND);
    gl.DepthMask(GL_TRUE);
  }

  std::vector<Disc2> robot_screen;  // robots' screen discs this frame (r < 0: not on screen)

  static double PixelsPerMetre(const Camera& camera, const Projector& pr, const Eigen::Vector3d& p) {
    if (camera.projection == ProjectionKind::kOrthographic) return 1.0 / MetresPerPixel(camera, pr.w, pr.h);
    const double depth = std::max(1e-6, -(camera.X_WE.inverse(Eigen::Isometry) * p).z());
    return 1.0 / (MetresPerPixel(camera, pr.w, pr.h) * depth);
  }

  static bool pr_depth_needed(const Camera& camera, const SceneState& state) {
    return camera.projection == ProjectionKind::kPerspective || !state.grids.empty();
  }

  void Blit(GLuint from, GLuint to, const WinRect& r, GLbitfield what) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, from);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
    gl.BlitFramebuffer(r.x0, r.y0, r.x1, r.y1, r.x0, r.y0, r.x1, r.y1, what, GL_NEAREST);
  }

  // One frame. The background of a camera that stays is drawn once and
  // copied afterwards. With multisampling only what moves in 3-D (robots,
  // and the grids under them) is drawn multisampled, inside rectangles
  // around the robots that are resolved into the single-sampled frame; the
  // grids elsewhere and the overlays (anti-aliased by the canvas) are drawn
  // single-sampled. Multisample resolves cost llvmpipe about as much as
  // drawing the whole frame, so resolving only the robots' rectangles is
  // what makes 4x MSAA affordable (docs/video.md "Speed").
  void Render(const Camera& camera, const SceneState& state, Image* out, const HudLayout& layout) {
    const int w = out->width, h = out->height;
    if (w < 1 || h < 1 || w > 16384 || h > 16384 || out->rgb.size() != static_cast<size_t>(w) * h * 3)
      throw RenderError("Renderer::Render: bad image size " + std::to_string(w) + "x" + std::to_string(h));
    if (!camera.X_WE.matrix().allFinite()) throw RenderError("Renderer::Render: camera pose is not finite");
    ResolveState(state);
    ctx->MakeCurrent();
    EnsureFramebuffer(w, h);
    const Eigen::Matrix4d vp = ProjectionMatrix(camera, w, h) * ViewMatrix(camera);
    const Eigen::Matrix4f vpf = vp.cast<float>();
    const bool ms = samples > 1;
    const WinRect all{0, 0, w, h};
    const GLbitfield both = GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT;
    // The single-sampled depth serves the robots drawn there (no MSAA), the
    // grids and the depth-tested overlays; a multisampled map without grids
    // needs only the colour.
    const GLbitfield frame_bits = !ms || pr_depth_needed(camera, state) ? both : GL_COLOR_BUFFER_BIT;
    gl.Viewport(0, 0, w, h);
    gl.Disable(GL_SCISSOR_TEST);

    // The background: from the cache, or drawn (and cached if the camera stays).
    const float panel = PanelLeft(state, layout);
    Projector pr{vp, w, h};
    pr.depth_test = camera.projection == ProjectionKind::kPerspective;
    pr.eye = camera.X_WE.translation();
    int slot = -1;
    for (int i = 0; i < 2; ++i)
      if (bg[i].valid && bg[i].vp == vp && bg[i].destroyed == threat_destroyed && bg[i].panel_left == panel) slot = i;
    bool ms_holds_background = false;  // fbo_ms holds exactly the background
    if (slot >= 0) {
      Blit(bg[slot].ss_fbo, fbo, all, frame_bits);
      bg[slot].used = frame_no;
    } else {
      gl.BindFramebuffer(GL_FRAMEBUFFER, ms ? fbo_ms : fbo);
      gl.ClearColor(opt.background.r, opt.background.g, opt.background.b, 1);
      gl.ClearDepth(1.0);
      gl.DepthMask(GL_TRUE);
      gl.Clear(both);
      DrawBackground(vpf);
      DrawOverlays(camera, pr, state, layout, Pass::kStatic);
      if (ms) {
        Blit(fbo_ms, fbo, all, both);  // resolve: colour averaged, depth of one sample
        ms_holds_background = true;
      }
      if (seen[0] == vp || seen[1] == vp) {  // a camera that stays: keep its background
        const int k = bg[0].used <= bg[1].used ? 0 : 1;
        Background& b = bg[k];
        Blit(fbo, b.ss_fbo, all, both);
        if (ms) Blit(fbo_ms, b.ms_fbo, all, both);
        b.vp = vp;
        b.destroyed = threat_destroyed;
        b.panel_left = panel;
        b.valid = true;
        b.used = frame_no;
        slot = k;
      }
    }
    seen[frame_no % 2] = vp;
    ++frame_no;

    UploadGrids(state);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    DrawGrids(vpf, state);
    if (!ms) {
      if (panel >= 0) {  // robots stop at the side panel
        gl.Enable(GL_SCISSOR_TEST);
        gl.Scissor(0, 0, std::min(w, static_cast<int>(std::lround(panel))), h);
      }
      DrawRobots(vpf);
      gl.Disable(GL_SCISSOR_TEST);
    } else {
      // Robots multisampled inside their rectangles, over the background's
      // samples and the grids, then resolved into the frame. The resolves
      // come last: llvmpipe finishes the pending drawing once, at the first.
      // Robots stop at the side panel (its pixels are the background's).
      const std::vector<WinRect> rects = RobotRects(vp, w, h, panel >= 0 ? std::min(w, static_cast<int>(std::lround(panel))) : w);
      if (!ms_holds_background)
        for (const WinRect& r : rects) Blit(bg[slot].ms_fbo, fbo_ms, r, both);
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
      if (!state.grids.empty()) {
        gl.Enable(GL_SCISSOR_TEST);
        for (const WinRect& r : rects) {
          gl.Scissor(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
          DrawGrids(vpf, state);
        }
        gl.Disable(GL_SCISSOR_TEST);
      }
      DrawRobots(vpf);  // each robot lies inside its rectangle
      for (const WinRect& r : rects) Blit(fbo_ms, fbo, r, frame_bits);
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    }

    DrawOverlays(camera, pr, state, layout, Pass::kDynamic);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    readback.resize(static_cast<size_t>(w) * h * 4);
    gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    internal::CheckGlError(gl, "Renderer::Render");
    // GL rows are bottom-up (docs/dependencies.md): flip while dropping alpha.
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* src = readback.data() + static_cast<size_t>(h - 1 - y) * w * 4;
      std::uint8_t* dst = out->rgb.data() + static_cast<size_t>(y) * w * 3;
      for (int x = 0; x < w; ++x) {
        dst[3 * x + 0] = src[4 * x + 0];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
  }
};

Renderer::Renderer(const sim::WorldDef& world, const RendererOptions& options, std::unique_ptr<GlContext> context)
    : Renderer(*sim::Model::Compile(world), options, std::move(context)) {}

Renderer::Renderer(const sim::Model& world, const RendererOptions& options, std::unique_ptr<GlContext> context)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.ctx = context ? std::move(context) : CreateGlContext();
  m.ctx->MakeCurrent();
  m.gl = internal::LoadGlFunctions(*m.ctx);
  auto& gl = m.gl;
  while (gl.GetError() != GL_NO_ERROR) {
  }
  m.lit = m.Program(kLitVs, kLitFs, "lit");
  m.ground = m.Program(kGroundVs, kGroundFs, "ground");
  m.sheet = m.Program(kSheetVs, kSheetFs, "sheet");
  m.overlay = m.Program(kOverlayVs, kOverlayFs, "overlay");
  m.lit_u = {gl.GetUniformLocation(m.lit, "u_vp"),          gl.GetUniformLocation(m.lit, "u_model"),
             gl.GetUniformLocation(m.lit, "u_normal_matrix"), gl.GetUniformLocation(m.lit, "u_body_color"),
             gl.GetUniformLocation(m.lit, "u_override"),    gl.GetUniformLocation(m.lit, "u_light_dir"),
             gl.GetUniformLocation(m.lit, "u_lighting")};
  m.ground_u = {gl.GetUniformLocation(m.ground, "u_vp"),        gl.GetUniformLocation(m.ground, "u_inside"),
                gl.GetUniformLocation(m.ground, "u_outside"),   gl.GetUniformLocation(m.ground, "u_arena_min"),
                gl.GetUniformLocation(m.ground, "u_arena_max"), gl.GetUniformLocation(m.ground, "u_step"),
                gl.GetUniformLocation(m.ground, "u_major"),     gl.GetUniformLocation(m.ground, "u_grid")};
  m.sheet_u = {gl.GetUniformLocation(m.sheet, "u_vp"), gl.GetUniformLocation(m.sheet, "u_rect"),
               gl.GetUniformLocation(m.sheet, "u_z"), gl.GetUniformLocation(m.sheet, "u_tex")};
  m.overlay_size = gl.GetUniformLocation(m.overlay, "u_size");
  m.overlay_font = gl.GetUniformLocation(m.overlay, "u_font");
  m.Build(world);
}

Renderer::~Renderer() = default;

Image Renderer::Render(const Camera& camera, const SceneState& state, int width, int height) {
  Image image(width, height);
  impl_->Render(camera, state, &image, HudLayout{});
  return image;
}

void Renderer::RenderInto(const Camera& camera, const SceneState& state, Image* out) {
  RenderInto(camera, state, out, HudLayout{});
}

void Renderer::RenderInto(const Camera& camera, const SceneState& state, Image* out, const HudLayout& layout) {
  if (!out) throw RenderError("Renderer::RenderInto: null image");
  impl_->Render(camera, state, out, layout);
}

Camera Renderer::TopView(double margin) const {
  const Eigen::AlignedBox3d& b = impl_->bounds;
  const Eigen::AlignedBox2d rect(b.min().head<2>(), b.max().head<2>());
  return TopDownCamera(rect, margin, std::max(1.0, b.max().z() + 1));
}

Camera Renderer::TopView(int width, int height, float* panel_left_px) const {
  if (width < 1 || height < 1) throw RenderError("Renderer::TopView: image size must be positive");
  if (panel_left_px) *panel_left_px = -1;
  const Eigen::AlignedBox3d& b = impl_->bounds;
  constexpr double kMargin = 0.03;
  const Eigen::Vector2d size = b.sizes().head<2>() + Eigen::Vector2d::Constant(2 * kMargin * b.sizes().head<2>().maxCoeff());
  const int hud = std::max(1, static_cast<int>(std::lround(std::min(width, height) / 300.0)));
  const int map_w = std::min(width, static_cast<int>(std::ceil(size.x() / size.y() * height)));
  // Room for the side panel: 24 characters of HUD text.
  if (!panel_left_px || width - map_w < 24 * kGlyphAdvance * hud || width < 1.25 * map_w) return TopView(kMargin);
  const double mpp = std::max(size.x() / map_w, size.y() / height);
  const Eigen::Vector2d c = b.center().head<2>() + Eigen::Vector2d((width - map_w) / 2.0 * mpp, 0);
  const Eigen::Vector2d half(width * mpp / 2, height * mpp / 2);
  *panel_left_px = static_cast<float>(map_w);
  return TopDownCamera(Eigen::AlignedBox2d(c - half, c + half), 0, std::max(1.0, b.max().z() + 1));
}

Camera Renderer::PerspectiveView(double aspect) const { return OverviewCamera(impl_->bounds, aspect); }

int Renderer::FindRobot(const std::string& name) const {
  const auto it = impl_->robot_index.find(name);
  return it == impl_->robot_index.end() ? -1 : it->second;
}

std::string Renderer::RobotNames() const {
  std::string out;
  for (const auto& r : impl_->robots) out += (out.empty() ? "" : ", ") + r.name;
  return out.empty() ? "none" : out;
}

double Renderer::robot_radius_m(int i) const {
  if (i < 0 || i >= static_cast<int>(impl_->robots.size())) throw RenderError("Renderer::robot_radius_m: bad index");
  return impl_->robots[i].radius_m;
}

Eigen::Isometry3d Renderer::RobotPoseIn(const SceneState& state, int i) const {
  if (i < 0 || i >= static_cast<int>(impl_->robots.size())) throw RenderError("Renderer::RobotPoseIn: bad index");
  for (const RobotPose& p : state.robots)
    if (p.name == impl_->robots[i].name) return p.X_WB;
  return impl_->robots[i].X_WB0;
}

const Eigen::AlignedBox3d& Renderer::scene_bounds() const { return impl_->bounds; }

long long Renderer::static_triangle_count() const { return impl_->static_triangles; }

}  // namespace mrsim::render
