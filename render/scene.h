#pragma once
/// @file
/// What changes from frame to frame: robot poses, destroyed objects and the
/// overlays drawn over the world (planned paths, trails, targets, attack
/// ranges, scalar maps, labels). Plain values, filled by experiments and,
/// later, by the episode runner from sim state; the renderer only reads them.
/// Positions are in the world frame [m]; sizes on screen are in pixels.

#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace mrsim::render {

/// An sRGB colour with alpha, each channel in [0, 1].
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

/// The colour of robot type 1, 2, 3 (red, green, blue as in the thesis's
/// Fig. 3.3); grey for any other type.
Rgba RobotTypeColor(int type);

enum class MarkerShape { kDisc, kSquare, kDiamond, kCross, kTriangle };

/// Number of colours of RobotColor before it repeats.
inline constexpr int kRobotPaletteSize = 12;

/// Robot i's own colour (UGVs in canonical order): twelve hues and
/// lightnesses at least 29 CIELAB units apart (the first three red, green,
/// blue as in the thesis's figures), repeating after twelve. The renderer
/// paints each robot's body in it and shows the robot's type by the outline
/// drawn around it (RobotTypeShape).
Rgba RobotColor(int i);

/// UAV i's colour: RobotColor(i + 5) (cyan, pink, brown, ...), so that
/// UAVs differ from the first five UGVs.
Rgba UavColor(int i);

/// The outline drawn around a robot of `type` in overlays: a circle for
/// type 1, a square for 2, a diamond for 3, a triangle for any other.
MarkerShape RobotTypeShape(int type);

/// Pose of a robot (UGV or UAV) named as in the WorldDef.
struct RobotPose {
  std::string name;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< Base frame in the world.
  bool alive = true;  ///< Destroyed robots are drawn dark grey.
  /// Joint positions by URDF joint name [rad] (wheel angles, gimbal roll and
  /// tilt); joints not listed are drawn at zero.
  std::vector<std::pair<std::string, double>> joints_rad;
};

/// A line through points, `width_px` wide, optionally dashed.
struct Polyline {
  std::vector<Eigen::Vector3d> points_m;
  Rgba color{0.1f, 0.1f, 0.1f, 1};
  float width_px = 2;
  bool dashed = false;
  bool closed = false;  ///< Joins the last point to the first.
};

/// A point marker of `size_px` diameter; with a heading, an arrow points
/// along heading_rad (world frame, from +x towards +y).
struct Marker {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Rgba color{0.1f, 0.1f, 0.1f, 1};
  MarkerShape shape = MarkerShape::kDisc;
  float size_px = 10;
  std::optional<double> heading_rad;
  bool filled = true;  ///< false: outline only (disc, square, diamond, triangle).
  std::string label;   ///< Drawn next to the marker if not empty.
};

/// A circle of radius_m in the horizontal plane through center_m.
struct Circle {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double radius_m = 0.1;
  Rgba color{0.1f, 0.1f, 0.1f, 1};
  float width_px = 1.5f;
  std::optional<Rgba> fill;  ///< Filled with this colour if set.
};

/// A text label anchored at a world point (offset in pixels, +y down).
struct Label {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  std::string text;
  Rgba color{0.05f, 0.05f, 0.05f, 1};
  int scale = 2;  ///< Glyph pixel size (the font is 5 x 8 pixels).
  Eigen::Vector2f offset_px = Eigen::Vector2f(6, -6);
  bool background = true;  ///< A translucent white box behind the text.
};

enum class ColorMapKind {
  kHeat,      ///< black, red, yellow, white
  kBlueRed,   ///< blue, white, red (diverging)
  kGray,      ///< black to white
  kTerrain,   ///< dark blue, cyan, green, yellow, red
};

/// A scalar field on a regular grid over [min_m, max_m] (cell-centred
/// samples), drawn flat on the ground with a colour map and, optionally, a
/// colour bar. values[iy * nx + ix] belongs to the cell whose centre is
/// min_m + ((ix + 0.5) dx, (iy + 0.5) dy). NaN cells are transparent.
struct ScalarGrid {
  Eigen::Vector2d min_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_m = Eigen::Vector2d::Ones();
  int nx = 0, ny = 0;
  std::vector<double> values;
  /// Colour-map range; NaN takes the finite min / max of the values.
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  ColorMapKind colormap = ColorMapKind::kHeat;
  float alpha = 0.7f;
  double z_m = 0.001;  ///< Height of the drawn sheet.
  bool color_bar = true;
  std::string title;  ///< Colour-bar title, e.g. "threat".
};

/// What a legend entry draws before its text.
enum class LegendSymbol { kLine, kDashedLine, kMarker };

/// One legend entry: a symbol in `color` and a text.
struct LegendEntry {
  std::string text;
  Rgba color{0.1f, 0.1f, 0.1f, 1};
  LegendSymbol symbol = LegendSymbol::kLine;
  MarkerShape shape = MarkerShape::kDisc;  ///< For kMarker.
  bool filled = true;                      ///< For kMarker.
};

/// One line of the status list, after a swatch of `color` (none if alpha is 0).
struct StatusLine {
  std::string text;
  Rgba color{0, 0, 0, 0};
};

/// Text and panels drawn over the view in pixel space.
struct Hud {
  /// A line under the time stamp, e.g. "speed 5x" when a video is not real time.
  std::string note;
  /// Lines drawn large in a box centred at the top of the view (the
  /// outcome on a video's held final frame).
  std::vector<std::string> banner;
  std::vector<LegendEntry> legend;
  std::vector<StatusLine> status;
  /// >= 0: an opaque side panel from this x [px] to the right edge holds the
  /// time stamp, note, legend, status and colour bars (Renderer::TopView(w,
  /// h) leaves room for it); < 0: they float in translucent boxes over the
  /// view (time top left, status top right, legend bottom left).
  float panel_left_px = -1;
  bool clock = true;  ///< Draw the time stamp (time_s) when it is finite.
};

/// Everything that varies per frame.
struct SceneState {
  /// Time stamp shown in the top-left corner when finite [s].
  double time_s = std::numeric_limits<double>::quiet_NaN();
  /// Robot poses by name; robots not listed are drawn at their WorldDef pose.
  std::vector<RobotPose> robots;
  /// Names of threats (or robots) that have been destroyed (drawn grey).
  std::vector<std::string> destroyed;
  std::vector<ScalarGrid> grids;
  std::vector<Polyline> polylines;
  std::vector<Circle> circles;
  std::vector<Marker> markers;
  std::vector<Label> labels;
  Hud hud;
};

}  // namespace mrsim::render
