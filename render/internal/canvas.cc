#include "render/internal/canvas.h"

#include <cmath>
#include <numbers>

#include "render/font.h"

namespace mrsim::render::internal {

void Canvas::Triangle(const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& c,
                      const Rgba& color) {
  for (const Eigen::Vector2f* p : {&a, &b, &c}) Put(*p, depth_, color);
}

void Canvas::Rect(float x0, float y0, float x1, float y1, const Rgba& color) {
  GradientRect(x0, y0, x1, y1, color, color);
}

void Canvas::GradientRect(float x0, float y0, float x1, float y1, const Rgba& top, const Rgba& bottom) {
  auto put = [&](float x, float y, const Rgba& c) { Put(Eigen::Vector2f(x, y), depth_, c); };
  put(x0, y0, top);
  put(x1, y0, top);
  put(x1, y1, bottom);
  put(x0, y0, top);
  put(x1, y1, bottom);
  put(x0, y1, bottom);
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
  const Eigen::Vector2f n(-d.y() * width / 2, d.x() * width / 2);
  Put(a - n, za, color);
  Put(b - n, zb, color);
  Put(b + n, zb, color);
  Put(a - n, za, color);
  Put(b + n, zb, color);
  Put(a + n, za, color);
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
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2 * std::numbers::pi_v<float> * i / segments;
    const float a1 = 2 * std::numbers::pi_v<float> * (i + 1) / segments;
    Triangle(center, center + radius * Eigen::Vector2f(std::cos(a0), std::sin(a0)),
             center + radius * Eigen::Vector2f(std::cos(a1), std::sin(a1)), color);
  }
}

void Canvas::Ring(const Eigen::Vector2f& center, float radius, float width, const Rgba& color, int segments) {
  const float r0 = std::max(0.0f, radius - width / 2), r1 = radius + width / 2;
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2 * std::numbers::pi_v<float> * i / segments;
    const float a1 = 2 * std::numbers::pi_v<float> * (i + 1) / segments;
    const Eigen::Vector2f d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    Triangle(center + r0 * d0, center + r1 * d0, center + r1 * d1, color);
    Triangle(center + r0 * d0, center + r1 * d1, center + r0 * d1, color);
  }
}

void Canvas::ConvexPolygon(const std::vector<Eigen::Vector2f>& points, const Rgba& color) {
  for (size_t i = 1; i + 1 < points.size(); ++i) Triangle(points[0], points[i], points[i + 1], color);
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

void Canvas::Text(float x, float y, std::string_view text, int scale, const Rgba& color) {
  const float s = static_cast<float>(scale);
  float cx = x, cy = y;
  for (char ch : text) {
    if (ch == '\n') {
      cx = x;
      cy += kLineAdvance * s;
      continue;
    }
    const auto rows = Glyph(ch);
    for (int r = 0; r < kGlyphHeight; ++r) {
      // One rectangle per horizontal run of ink.
      int c = 0;
      while (c < kGlyphWidth) {
        if (!(rows[r] & (1 << (kGlyphWidth - 1 - c)))) {
          ++c;
          continue;
        }
        int e = c;
        while (e < kGlyphWidth && (rows[r] & (1 << (kGlyphWidth - 1 - e)))) ++e;
        Rect(cx + c * s, cy + r * s, cx + e * s, cy + (r + 1) * s, color);
        c = e;
      }
    }
    cx += kGlyphAdvance * s;
  }
}

}  // namespace mrsim::render::internal
