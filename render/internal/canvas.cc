#include "render/internal/canvas.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/font.h"

namespace mrsim::render::internal {

namespace {

Rgba Transparent(Rgba c) {
  c.a = 0;
  return c;
}

int Segments(float radius, int asked) {
  return asked > 0 ? asked : std::clamp(static_cast<int>(std::ceil(radius)), 10, 48);
}

}  // namespace

void Canvas::Strip(const Eigen::Vector2f& a0, const Eigen::Vector2f& a1, float za, const Eigen::Vector2f& b0,
                   const Eigen::Vector2f& b1, float zb, const Rgba& c0, const Rgba& c1) {
  Put(a0, za, c0);
  Put(b0, zb, c0);
  Put(b1, zb, c1);
  Put(a0, za, c0);
  Put(b1, zb, c1);
  Put(a1, za, c1);
}

void Canvas::Fringe(const std::vector<Eigen::Vector2f>& pts, const Rgba& color) {
  const size_t n = pts.size();
  if (n < 3) return;
  Eigen::Vector2f c = Eigen::Vector2f::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<float>(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2f& a = pts[i];
    const Eigen::Vector2f& b = pts[(i + 1) % n];
    const Eigen::Vector2f d = b - a;
    if (!(d.norm() > 1e-6f)) continue;
    Eigen::Vector2f out(-d.y(), d.x());
    out.normalize();
    if (out.dot(a - c) < 0) out = -out;
    // The fringe's corners lean outward from the centre as well, closing the
    // wedge between neighbouring edges' strips.
    const Eigen::Vector2f oa = out + 0.5f * (a - c).normalized(), ob = out + 0.5f * (b - c).normalized();
    Strip(a, a + oa, depth_, b, b + ob, depth_, color, Transparent(color));
  }
}

void Canvas::Triangle(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
                      const Rgba& color) {
  for (const Eigen::Vector2f* p : {&a, &b, &c}) Put(*p, depth_, color);
  Fringe({a, b, c}, color);
}

void Canvas::Rect(float x0, float y0, float x1, float y1, const Rgba& color) {
  GradientRect(x0, y0, x1, y1, color, color);
}

void Canvas::GradientRect(float x0, float y0, float x1, float y1, const Rgba& top, const Rgba& bottom) {
  Strip({x0, y0}, {x0, y1}, depth_, {x1, y0}, {x1, y1}, depth_, top, bottom);
}

void Canvas::Line(const Eigen::Vector2f& a, const Eigen::Vector2f& b, float width, const Rgba& color) {
  Line(a, depth_, b, depth_, width, color);
}

void Canvas::Line(const Eigen::Vector2f& a, float za, const Eigen::Vector2f& b, float zb, float width,
                  const Rgba& color) {
  Eigen::Vector2f d = b - a;
  const float len = d.norm();
  if (!(len > 1e-6f)) return;
  d /= len;
  // Full alpha out to half the width less half a pixel, then a one-pixel
  // ramp to zero; a line thinner than a pixel fades instead.
  Rgba c = color;
  if (width < 1) c.a *= std::max(width, 0.0f);
  const float core = std::max(0.0f, width / 2 - 0.5f), outer = std::max(width, 1.0f) / 2 + 0.5f;
  const Eigen::Vector2f n(-d.y(), d.x());
  if (core > 0) Strip(a - core * n, a + core * n, za, b - core * n, b + core * n, zb, c, c);
  Strip(a + core * n, a + outer * n, za, b + core * n, b + outer * n, zb, c, Transparent(c));
  Strip(a - core * n, a - outer * n, za, b - core * n, b - outer * n, zb, c, Transparent(c));
}

void Canvas::Polyline(const std::vector<Eigen::Vector2f>& points, float width, const Rgba& color, bool closed,
                      bool dashed, const std::vector<float>* depths) {
  const size_t n = points.size();
  if (n < 2) return;
  auto z = [&](size_t i) { return depths && depths->size() == n ? (*depths)[i] : depth_; };
  const size_t segments = closed ? n : n - 1;
  if (!dashed) {
    for (size_t i = 0; i < segments; ++i) Line(points[i], z(i), points[(i + 1) % n], z((i + 1) % n), width, color);
    if (width > 2.5f) {
      const float saved = depth_;
      for (size_t i = closed ? 0 : 1; i < (closed ? n : n - 1); ++i) {
        depth_ = z(i);
        Disc(points[i], width / 2, color, 10);
      }
      depth_ = saved;
    }
    return;
  }
  const double dash = 3 * std::max(width, 1.5f), gap = 2 * std::max(width, 1.5f), period = dash + gap;
  constexpr double kTiny = 1e-3;  // [px]; guarantees progress
  double phase = 0;               // position in the current dash + gap period, [0, period)
  for (size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = points[i].cast<double>(), b = points[(i + 1) % n].cast<double>();
    const float za = z(i), zb = z((i + 1) % n);
    const double len = (b - a).norm();
    if (!(len > kTiny)) continue;
    if (len > 1e5) {  // off-screen giant: not worth dashing
      Line(points[i], za, points[(i + 1) % n], zb, width, color);
      continue;
    }
    const Eigen::Vector2d d = (b - a) / len;
    auto z_at = [&](double s) { return static_cast<float>(za + (zb - za) * (s / len)); };
    double s = 0;
    while (len - s > kTiny) {
      const bool on = phase < dash;
      const double step = std::min(len - s, on ? dash - phase : period - phase);
      if (on) Line((a + s * d).cast<float>(), z_at(s), (a + (s + step) * d).cast<float>(), z_at(s + step), width, color);
      s += step;
      phase += step;
      if (period - phase < kTiny) phase = 0;
      else if (phase < dash && dash - phase < kTiny) phase = dash;
    }
  }
}

void Canvas::Disc(const Eigen::Vector2f& center, float radius, const Rgba& color, int segments) {
  const int k = Segments(radius, segments);
  const float inner = std::max(0.0f, radius - 0.5f), outer = radius + 0.5f;
  for (int i = 0; i < k; ++i) {
    const float a0 = 2 * std::numbers::pi_v<float> * i / k;
    const float a1 = 2 * std::numbers::pi_v<float> * (i + 1) / k;
    const Eigen::Vector2f d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    Put(center, depth_, color);
    Put(center + inner * d0, depth_, color);
    Put(center + inner * d1, depth_, color);
    Strip(center + inner * d0, center + outer * d0, depth_, center + inner * d1, center + outer * d1, depth_, color,
          Transparent(color));
  }
}

void Canvas::Ring(const Eigen::Vector2f& center, float radius, float width, const Rgba& color, int segments) {
  const int k = Segments(radius, segments);
  const float r0 = std::max(0.0f, radius - width / 2), r1 = radius + width / 2;
  const float c0 = std::min(r0 + 0.5f, radius), c1 = std::max(r1 - 0.5f, radius);
  for (int i = 0; i < k; ++i) {
    const float a0 = 2 * std::numbers::pi_v<float> * i / k;
    const float a1 = 2 * std::numbers::pi_v<float> * (i + 1) / k;
    const Eigen::Vector2f d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    Strip(center + c0 * d0, center + c1 * d0, depth_, center + c0 * d1, center + c1 * d1, depth_, color, color);
    Strip(center + c1 * d0, center + (r1 + 0.5f) * d0, depth_, center + c1 * d1, center + (r1 + 0.5f) * d1, depth_,
          color, Transparent(color));
    Strip(center + c0 * d0, center + std::max(0.0f, r0 - 0.5f) * d0, depth_, center + c0 * d1,
          center + std::max(0.0f, r0 - 0.5f) * d1, depth_, color, Transparent(color));
  }
}

void Canvas::ConvexPolygon(const std::vector<Eigen::Vector2f>& points, const Rgba& color) {
  for (size_t i = 1; i + 1 < points.size(); ++i)
    for (const Eigen::Vector2f* p : {&points[0], &points[i], &points[i + 1]}) Put(*p, depth_, color);
  Fringe(points, color);
}

void Canvas::Arrow(const Eigen::Vector2f& from, const Eigen::Vector2f& dir, float length, float width,
                   const Rgba& color) {
  const float head = std::max(4.0f, 3.0f * width);
  const Eigen::Vector2f tip = from + length * dir;
  const Eigen::Vector2f base = tip - head * dir;
  const Eigen::Vector2f n(-dir.y(), dir.x());
  if (length > head) Line(from, base, width, color);
  Triangle(tip, base + 0.6f * head * n, base - 0.6f * head * n, color);
}

std::vector<std::uint8_t> FontAtlas() {
  static_assert(kFontAtlasWidth == 95 * kGlyphWidth);
  std::vector<std::uint8_t> t(static_cast<size_t>(kFontAtlasWidth) * kGlyphHeight, 0);
  for (int c = 32; c < 127; ++c) {
    const auto rows = Glyph(static_cast<char>(c));
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int k = 0; k < kGlyphWidth; ++k)
        if (rows[r] & (1 << (kGlyphWidth - 1 - k))) t[static_cast<size_t>(r) * kFontAtlasWidth + (c - 32) * kGlyphWidth + k] = 255;
  }
  return t;
}

void Canvas::Text(float x, float y, std::string_view text, int scale, const Rgba& color) {
  const float s = static_cast<float>(scale);
  // Whole pixels: the glyphs stay sharp.
  x = std::round(x);
  y = std::round(y);
  float cx = x, cy = y;
  for (char ch : text) {
    if (ch == '\n') {
      cx = x;
      cy += kLineAdvance * s;
      continue;
    }
    if (ch != ' ') {
      const int g = (ch >= 32 && ch < 127 ? ch : '?') - 32;
      const float u0 = static_cast<float>(g * kGlyphWidth), u1 = u0 + kGlyphWidth, v1 = kGlyphHeight;
      const float x1 = cx + kGlyphWidth * s, y1 = cy + kGlyphHeight * s;
      auto put = [&](float px, float py, float u, float v) {
        v_.push_back({px, py, depth_, color.r, color.g, color.b, color.a, u, v});
      };
      put(cx, cy, u0, 0);
      put(x1, cy, u1, 0);
      put(x1, y1, u1, v1);
      put(cx, cy, u0, 0);
      put(x1, y1, u1, v1);
      put(cx, y1, u0, v1);
    }
    cx += kGlyphAdvance * s;
  }
}

}  // namespace mrsim::render::internal
