#pragma once
/// @file
/// Overlay geometry in pixel coordinates (u right, v down): triangles with
/// per-vertex colours and depths, built on the CPU each frame and drawn in
/// one call. Shapes are anti-aliased analytically (the overlays are drawn
/// without multisampling): lines, discs, rings, triangles and polygons get a
/// one-pixel fringe whose alpha falls from the shape's to zero; rectangles
/// and text stay sharp. The depth is the GL normalized-device z of the world point a
/// shape belongs to (depth-tested views) or -1, the near plane, for text and
/// panels, which nothing hides.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "render/scene.h"

namespace mrsim::render::internal {

/// A vertex: pixel position and depth, colour, and font-atlas texel
/// coordinates (u < 0: a solid shape).
struct CanvasVertex {
  float x, y, z;
  float r, g, b, a;
  float u, v;
};

/// Width of the font atlas [texels]: the glyphs of characters 32..126 side
/// by side, kGlyphWidth apart, kGlyphHeight high.
inline constexpr int kFontAtlasWidth = 95 * 5;
/// The atlas texels, row 0 at the top of the glyphs (255 ink, 0 none).
std::vector<std::uint8_t> FontAtlas();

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

  /// A filled triangle with an anti-aliased edge.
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
  /// A filled disc; segments 0: as many as its size needs.
  void Disc(const Eigen::Vector2f& center, float radius, const Rgba& color, int segments = 0);
  void Ring(const Eigen::Vector2f& center, float radius, float width, const Rgba& color, int segments = 0);
  /// Convex polygon (either winding) filled from its first vertex.
  void ConvexPolygon(const std::vector<Eigen::Vector2f>& points, const Rgba& color);
  /// An arrow from `from` along unit direction `dir`, `length` pixels long.
  void Arrow(const Eigen::Vector2f& from, const Eigen::Vector2f& dir, float length, float width, const Rgba& color);
  /// Text with its top-left corner at (x, y) (rounded to whole pixels),
  /// glyph pixels `scale` wide: one quad per glyph from the font atlas.
  void Text(float x, float y, std::string_view text, int scale, const Rgba& color);

 private:
  void Put(const Eigen::Vector2f& p, float z, const Rgba& c) {
    v_.push_back({p.x(), p.y(), z, c.r, c.g, c.b, c.a, -1, -1});
  }
  // A quad a0 a1 b1 b0 (a0, b0 in colour ca, a1, b1 in colour cb).
  void Strip(const Eigen::Vector2f& a0, const Eigen::Vector2f& a1, float za, const Eigen::Vector2f& b0,
             const Eigen::Vector2f& b1, float zb, const Rgba& c0, const Rgba& c1);
  // The outward fringe of a convex polygon's edges.
  void Fringe(const std::vector<Eigen::Vector2f>& points, const Rgba& color);

  std::vector<CanvasVertex> v_;
  float depth_ = -1;
};

}  // namespace mrsim::render::internal
