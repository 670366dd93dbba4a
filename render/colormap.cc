#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace mrsim::render {

namespace {

struct Anchor {
  float r, g, b;
};

// Anchors evenly spaced over [0, 1].
constexpr Anchor kHeat[] = {{0.05f, 0.0f, 0.0f}, {0.6f, 0.05f, 0.02f}, {0.95f, 0.35f, 0.05f},
                            {1.0f, 0.8f, 0.2f},  {1.0f, 1.0f, 0.9f}};
constexpr Anchor kBlueRed[] = {{0.1f, 0.2f, 0.7f}, {0.55f, 0.7f, 0.95f}, {0.97f, 0.97f, 0.97f},
                               {0.95f, 0.6f, 0.5f}, {0.7f, 0.08f, 0.1f}};
constexpr Anchor kGray[] = {{0, 0, 0}, {1, 1, 1}};
constexpr Anchor kTerrain[] = {{0.1f, 0.1f, 0.45f}, {0.1f, 0.6f, 0.85f}, {0.3f, 0.75f, 0.3f},
                               {0.95f, 0.85f, 0.25f}, {0.85f, 0.2f, 0.1f}};

std::span<const Anchor> Anchors(ColorMapKind map) {
  switch (map) {
    case ColorMapKind::kHeat: return kHeat;
    case ColorMapKind::kBlueRed: return kBlueRed;
    case ColorMapKind::kGray: return kGray;
    case ColorMapKind::kTerrain: return kTerrain;
  }
  return kGray;
}

}  // namespace

Rgba MapColor(ColorMapKind map, double t) {
  if (std::isnan(t)) return Rgba{0, 0, 0, 0};
  const auto a = Anchors(map);
  const double x = std::clamp(t, 0.0, 1.0) * static_cast<double>(a.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), a.size() - 2);
  const float f = static_cast<float>(x - static_cast<double>(i));
  const Anchor& p = a[i];
  const Anchor& q = a[i + 1];
  return Rgba{p.r + f * (q.r - p.r), p.g + f * (q.g - p.g), p.b + f * (q.b - p.b), 1};
}

}  // namespace mrsim::render
