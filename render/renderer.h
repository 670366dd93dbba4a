#pragma once
/// @file
/// The offscreen renderer: a world (obstacles as primitives and meshes,
/// robots from their URDF visuals coloured by type, UAVs, threats, ground
/// with grid) plus per-frame SceneState overlays, drawn with GL 4.5 core into
/// a framebuffer object and read back as an Image. The renderer copies what
/// it needs from the compiled sim::Model at construction and never changes
/// sim state.
///
/// Colours: each UGV in its own colour (RobotColor of its canonical index),
/// each UAV in UavColor of its index, with an outline of its type's shape
/// (RobotTypeShape) around it in the overlays; threats orange / purple /
/// dark red for types 1 / 2 / 3; destroyed objects dark grey. Robots are
/// drawn link by link at their joint positions (RobotPose::joints_rad).
///
/// Overlays (lines, markers, circles, labels, colour bars, the scale bar)
/// are drawn after the 3-D scene: in orthographic views over everything (a
/// map), in perspective views depth-tested against the scene (a building
/// hides the path behind it), pulled a little towards the camera so that
/// lines on the ground are not lost in it. Text, panels and the HUD are never
/// hidden. Labels are placed by a greedy search among candidate offsets
/// around their anchor, avoiding robots and labels placed before them.

#include <Eigen/Geometry>
#include <limits>
#include <memory>

#include "render/camera.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"
#include "sim/model.h"
#include "sim/world_def.h"

namespace mrsim::render {

struct RendererOptions {
  /// Multisample anti-aliasing samples of the 3-D scene (0 or 1: none;
  /// clamped to GL_MAX_SAMPLES). The overlays are anti-aliased by themselves.
  /// Videos and stills of the filming commands use 4 (docs/video.md "Speed").
  int msaa_samples = 0;
  Rgba background{0.93f, 0.94f, 0.96f, 1};
  bool lighting = true;        ///< Directional light + ambient; false: flat colours.
  bool ground = true;          ///< Ground plane around the arena.
  bool grid = true;            ///< Grid lines on the ground.
  double grid_step_m = 0;      ///< Minor grid step; 0 picks 1, 2 or 5 x 10^k for ~20 cells.
  bool arena_outline = true;   ///< The arena rectangle.
  bool scale_bar = true;       ///< A scale bar in orthographic views.
  bool robot_labels = true;    ///< Robot names next to robots.
  bool robot_headings = true;  ///< Heading arrows on robots.
  bool robot_types = true;     ///< An outline of the robot type's shape around each robot.
  bool threat_ranges = true;   ///< Threat attack-range circles (EngagementDef).
  bool mission = true;         ///< Start, goal and rendezvous markers (MissionDef).
  bool uav_routes = true;      ///< Dashed UAV waypoint routes.
};

/// What of a state's HUD a frame shows and where, for views that split it
/// (render/recorder.h): the state stays as it is.
struct HudLayout {
  /// The side panel's left edge [px]; NaN: the state's hud.panel_left_px.
  float panel_left_px = std::numeric_limits<float>::quiet_NaN();
  bool clock = true, note = true, legend = true, status = true, banner = true;
  bool color_bars = true;  ///< The grids' colour bars (ScalarGrid::color_bar).
};

class Renderer {
 public:
  /// Builds GPU buffers in `context` (a new CreateGlContext() if null) for
  /// the model's obstacles and robots, with the meshes and URDF visuals the
  /// model has loaded (no file is read); the renderer owns the context.
  /// Throws RenderError (GL, bad poses).
  explicit Renderer(const sim::Model& world, const RendererOptions& options = {},
                    std::unique_ptr<GlContext> context = nullptr);
  /// As above for a WorldDef, compiled on the spot (its files are read).
  explicit Renderer(const sim::WorldDef& world, const RendererOptions& options = {},
                    std::unique_ptr<GlContext> context = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the world and `state` seen by `camera` into a width x height image.
  /// Throws RenderError on bad sizes, unknown robot names or malformed overlays.
  Image Render(const Camera& camera, const SceneState& state, int width, int height);
  /// As Render, reusing `out`'s buffer; out->width and out->height give the size.
  void RenderInto(const Camera& camera, const SceneState& state, Image* out);
  /// As above with the HUD laid out by `layout`.
  void RenderInto(const Camera& camera, const SceneState& state, Image* out, const HudLayout& layout);

  /// The orthographic top-down camera over the arena and all obstacles.
  Camera TopView(double margin = 0.03) const;
  /// The top view of a width x height image: when the image is at least
  /// 1.25 times as wide as the scene's aspect needs, the scene is fitted into
  /// the left part and *panel_left_px (if not null) is set to where the side
  /// panel begins (Hud::panel_left_px); otherwise -1 and the whole image.
  Camera TopView(int width, int height, float* panel_left_px) const;
  /// A perspective overview of the whole scene from the south-west, fitted
  /// to an image of aspect ratio width / height.
  Camera PerspectiveView(double aspect = 4.0 / 3.0) const;
  /// Bounds of the arena (at z = 0), obstacles, robots and UAV routes [m].
  const Eigen::AlignedBox3d& scene_bounds() const;
  /// Triangles drawn for the static world (obstacles), for benchmarks.
  long long static_triangle_count() const;

  /// Index of the robot (UGV or UAV) called `name`, or -1.
  int FindRobot(const std::string& name) const;
  /// The robots' names, comma-separated (for error messages).
  std::string RobotNames() const;
  /// Footprint radius of robot i [m] (half the larger horizontal size of its visuals).
  double robot_radius_m(int i) const;
  /// Robot i's pose in `state` (its WorldDef pose if the state does not list it).
  Eigen::Isometry3d RobotPoseIn(const SceneState& state, int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrsim::render
