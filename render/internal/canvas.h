#pragma once
/// @file
/// Overlay geometry in pixel coordinates (u right, v down): triangles with
/// per-vertex colours, built on the CPU each frame and drawn in one call.

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "render/scene.h"

namespace mrsim::render::internal {

struct CanvasVertex {
  float x, y;
  float r, g, b, a;
};

class Canvas {
 public:
  void Clear() { v_.clear(); }
  const std::vector<CanvasVertex>& vertices() const { return v_; }

  void Triangle(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c, const Rgba& color);
  /// Axis-aligned rectangle [x0, x1] x [y0, y1].
  void Rect(float x0, float y0, float x1, float y1, const Rgba& color);
  /// Vertical gradient: colours at the top (y0) and bottom (y1).
  void GradientRect(float x0, float y0, float x1, float y1, const Rgba& top, const Rgba& bottom);
  /// A segment `width` pixels wide with square ends.
  void Line(const Eigen::Vector2f& a, const Eigen::Vector2f& b, float width, const Rgba& color);
  /// Connected segments with filled joints; optionally dashed (dash = 3 widths).
  void Polyline(const std::vector<Eigen::Vector2f>& points, float width, const Rgba& color, bool closed, bool dashed);
  void Disc(const Eigen::Vector2f& center, float radius, const Rgba& color, int segments = 20);
  void Ring(const Eigen::Vector2f& center, float radius, float width, const Rgba& color, int segments = 32);
  /// Convex polygon filled from its first vertex.
  void ConvexPolygon(const std::vector<Eigen::Vector2f>& points, const Rgba& color);
  /// An arrow from `from` along unit direction `dir`, `length` pixels long.
  void Arrow(const Eigen::Vector2f& from, const Eigen::Vector2f& dir, float length, float width, const Rgba& color);
  /// Text with its top-left corner at (x, y), glyph pixels `scale` wide.
  void Text(float x, float y, std::string_view text, int scale, const Rgba& color);

 private:
  std::vector<CanvasVertex> v_;
};

}  // namespace mrsim::render::internal
