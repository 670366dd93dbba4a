#include "render/scene.h"

namespace mrsim::render {

Rgba RobotTypeColor(int type) {
  switch (type) {
    case 1: return Rgba{0.86f, 0.16f, 0.13f, 1};
    case 2: return Rgba{0.16f, 0.66f, 0.22f, 1};
    case 3: return Rgba{0.16f, 0.32f, 0.86f, 1};
    default: return Rgba{0.55f, 0.55f, 0.55f, 1};
  }
}

}  // namespace mrsim::render
