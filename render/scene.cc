#include "render/scene.h"

namespace mrsim::render {

namespace {

// Chosen for this project: hue and lightness both vary, so that neighbours
// in the list differ in more than hue; minimum CIELAB distance 29 (blue and
// purple), tests/render/scene_test.cc checks the first ten.
constexpr Rgba kPalette[kRobotPaletteSize] = {
    {0.85f, 0.12f, 0.10f, 1}, {0.12f, 0.62f, 0.15f, 1}, {0.12f, 0.30f, 0.88f, 1}, {0.98f, 0.58f, 0.05f, 1},
    {0.58f, 0.22f, 0.78f, 1}, {0.05f, 0.70f, 0.75f, 1}, {0.95f, 0.40f, 0.72f, 1}, {0.52f, 0.32f, 0.12f, 1},
    {0.62f, 0.80f, 0.10f, 1}, {0.10f, 0.12f, 0.42f, 1}, {0.40f, 0.40f, 0.40f, 1}, {0.60f, 0.05f, 0.30f, 1},
};

int Wrap(int i) { return ((i % kRobotPaletteSize) + kRobotPaletteSize) % kRobotPaletteSize; }

}  // namespace

Rgba RobotTypeColor(int type) {
  switch (type) {
    case 1: return Rgba{0.86f, 0.16f, 0.13f, 1};
    case 2: return Rgba{0.16f, 0.66f, 0.22f, 1};
    case 3: return Rgba{0.16f, 0.32f, 0.86f, 1};
    default: return Rgba{0.55f, 0.55f, 0.55f, 1};
  }
}

Rgba RobotColor(int i) { return kPalette[Wrap(i)]; }

Rgba UavColor(int i) { return kPalette[Wrap(i + 5)]; }

MarkerShape RobotTypeShape(int type) {
  switch (type) {
    case 1: return MarkerShape::kDisc;
    case 2: return MarkerShape::kSquare;
    case 3: return MarkerShape::kDiamond;
    default: return MarkerShape::kTriangle;
  }
}

}  // namespace mrsim::render
