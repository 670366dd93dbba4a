#include "render/internal/label_layout.h"

#include <algorithm>

namespace mrsim::render::internal {

float Overlap(const LabelBox& a, const LabelBox& b) {
  const float w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0), h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return w > 0 && h > 0 ? w * h : 0.0f;
}

float Overlap(const LabelBox& a, const KeepClear& d) {
  const float cx = std::clamp(d.c.x(), a.x0, a.x1), cy = std::clamp(d.c.y(), a.y0, a.y1);
  if ((Eigen::Vector2f(cx, cy) - d.c).squaredNorm() >= d.r * d.r) return 0.0f;
  const float h = 0.89f * d.r;
  return std::max(1.0f, Overlap(a, LabelBox{d.c.x() - h, d.c.y() - h, d.c.x() + h, d.c.y() + h}));
}

LabelBox PlaceLabel(const Eigen::Vector2f& anchor, float anchor_r, float w, float h, float gap,
                    const std::optional<Eigen::Vector2f>& asked, const std::vector<KeepClear>& discs,
                    const std::vector<LabelBox>& placed, const LabelBox& view) {
  auto score = [&](const LabelBox& b) {
    float s = 0;
    for (const LabelBox& p : placed) s += 4 * Overlap(b, p);
    for (const KeepClear& d : discs) s += 8 * Overlap(b, d);
    const float out = std::max(0.0f, view.x0 - b.x0) + std::max(0.0f, b.x1 - view.x1) + std::max(0.0f, view.y0 - b.y0) +
                      std::max(0.0f, b.y1 - view.y1);
    return s + out * h * 20;
  };
  std::vector<LabelBox> candidates;
  if (asked) candidates.push_back({asked->x(), asked->y(), asked->x() + w, asked->y() + h});
  static const float kDirs[8][2] = {{0.7071f, -0.7071f}, {1, 0},  {0.7071f, 0.7071f}, {-0.7071f, -0.7071f},
                                    {-1, 0},            {-0.7071f, 0.7071f}, {0, -1}, {0, 1}};
  for (int ring = 0; ring < 3; ++ring) {
    const float d = anchor_r + gap + ring * (h + gap);
    for (const auto& dir : kDirs) {
      const float ex = dir[0] > 0.1f ? 0.0f : dir[0] < -0.1f ? -w : -w / 2;
      const float ey = dir[1] > 0.1f ? 0.0f : dir[1] < -0.1f ? -h : -h / 2;
      const float x = anchor.x() + d * dir[0] + ex, y = anchor.y() + d * dir[1] + ey;
      candidates.push_back({x, y, x + w, y + h});
    }
  }
  LabelBox best = candidates.front();
  float best_score = score(best);
  for (size_t i = 1; i < candidates.size() && best_score > 0; ++i) {
    const float sc = score(candidates[i]);
    if (sc < best_score) {
      best_score = sc;
      best = candidates[i];
    }
  }
  const float dx = std::max(0.0f, view.x0 - best.x0) - std::max(0.0f, best.x1 - view.x1);
  const float dy = std::max(0.0f, view.y0 - best.y0) - std::max(0.0f, best.y1 - view.y1);
  return {best.x0 + dx, best.y0 + dy, best.x1 + dx, best.y1 + dy};
}

}  // namespace mrsim::render::internal
