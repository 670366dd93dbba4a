#pragma once
/// @file
/// Overlay geometry in pixel coordinates (u right, v down): triangles with
/// per-vertex colours and depths, built on the CPU each frame and drawn in
/// one call. The depth is the GL normalized-device z of the world point a
/// shape belongs to (depth-tested views) or -1, the near plane, for text and
/// panels, which nothing hides.

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "render/scene.h"

namespace mrsim::render::internal {

struct CanvasVertex {
  float x, y, z;
  float r, g, b, a;
};

class Canvas {
 public:
  void Clear() {
    v_.clear();
    depth_ = -1;
  }
  /// The depth of the vertices added next (except a Polyline's with its own depths).
  void SetDepth(float z) { depth_ = z; }
  float depth() const { return depth_; }
  const std::vector<CanvasVertex>& vertices() const { return v_; }

  void Triangle(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c, const Rgba& color);
  /// Axis-aligned rectangle [x0, x1] x [y0, y1].
  void Rect(float x0, float y0, float x1, float y1, const Rgba& color);
  /// Vertical gradient: colours at the top (y0) and bottom (y1).
  void GradientRect(float x0, float y0, float x1, float y1, const Rgba& top, const Rgba& bottom);
  /// A segment `width` pixels wide with square ends.
  void Line(const Eigen::Vector2f& a, const Eigen::Vector2f& b, float width, const Rgba& color);
  /// A segment whose ends have depths za and zb.
  void Line(const Eigen::Vector2f& a, float za, const Eigen::Vector2f& b, float zb, float width, const Rgba& color);
  /// Connected segments with filled joints; optionally dashed (dash = 3
  /// widths). `depths` (one per point) replace the current depth if given.
  void Polyline(const std::vector<Eigen::Vector2f>& points, float width, const Rgba& color, bool closed, bool dashed,
                const std::vector<float>* depths = nullptr);
  void Disc(const Eigen::Vector2f& center, float radius, const Rgba& color, int segments = 20);
  void Ring(const Eigen::Vector2f& center, float radius, float width, const Rgba& color, int segments = 32);
  /// Convex polygon filled from its first vertex.
  void ConvexPolygon(const std::vector<Eigen::Vector2f>& points, const Rgba& color);
  /// An arrow from `from` along unit direction `dir`, `length` pixels long.
  void Arrow(const Eigen::Vector2f& from, const Eigen::Vector2f& dir, float length, float width, const Rgba& color);
  /// Text with its top-left corner at (x, y), glyph pixels `scale` wide.
  void Text(float x, float y, std::string_view text, int scale, const Rgba& color);

 private:
  void Put(const Eigen::Vector2f& p, float z, const Rgba& c) { v_.push_back({p.x(), p.y(), z, c.r, c.g, c.b, c.a}); }

  std::vector<CanvasVertex> v_;
  float depth_ = -1;
};

}  // namespace mrsim::render::internal
