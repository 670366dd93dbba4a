#pragma once
/// @file
/// The one scene-from-world adapter (as MuJoCo's mjv_updateScene before
/// mjr_render): reads a sim::World through a const reference and fills the
/// per-frame SceneState every command draws — robot and UAV poses, destroyed
/// units, and on request the C2 vehicle's threat map, its known threats and
/// the UAVs' camera footprints. Commands add their own overlays (plans,
/// trails, targets) to the result.

#include "render/scene.h"
#include "sim/world.h"

namespace mrsim::render {

/// The renderer's pose of a UGV from its simulated state, without joints.
RobotPose ScenePose(const std::string& name, const sim::UgvState& state);
/// As above with the wheel joints at the state's wheel angles.
RobotPose ScenePose(const sim::UgvModel& model, const sim::UgvState& state);
/// The renderer's pose of a UAV: base and gimbal joints (gimbal_roll,
/// gimbal_tilt, the joint names sim/uav.h reads).
RobotPose ScenePose(const std::string& name, const sim::UavState& state);

struct WorldSceneOptions {
  bool ugvs = true;            ///< UGV poses (from the World's state).
  bool uavs = true;            ///< UAV poses.
  bool threat_map = false;     ///< The C2's threat map, log10 p over three decades below its maximum.
  bool known_threats = false;  ///< A cross per known threat (black: true, magenta: false alarm).
  bool footprints = false;     ///< Each UAV camera's ground footprint now.
};

/// The scene of `world` at its current time.
SceneState SceneFromWorld(const sim::World& world, const WorldSceneOptions& options = {});

}  // namespace mrsim::render
