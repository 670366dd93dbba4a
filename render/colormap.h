#pragma once
/// @file
/// Colour maps for scalar grids (threat and visibility maps).

#include "render/scene.h"

namespace mrsim::render {

/// The colour of t in [0, 1] (clamped; NaN gives transparent black) under
/// `map`: piecewise-linear between the map's anchor colours.
Rgba MapColor(ColorMapKind map, double t);

}  // namespace mrsim::render
