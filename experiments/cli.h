#pragma once
/// @file
/// Subcommands of the `mrsim` CLI. Each takes the arguments after its name and
/// returns the process exit code (0 ok, 1 runtime failure, 2 bad input/usage).

#include <string>
#include <vector>

namespace mrsim::experiments {

using Args = std::vector<std::string>;

/// `mrsim plan PROBLEM.json [--seed N]`: one VMCPSO plan as JSON on stdout.
int RunPlanCommand(const Args& args);

/// `mrsim world check|info|generate ...` (docs/worlds.md).
int RunWorldCommand(const Args& args);

/// `mrsim cbba INSTANCE.json`: one CBBA auction as JSON on stdout.
int RunCbbaCommand(const Args& args);

/// `mrsim world render FILE -o IMAGE.png [--view top|perspective] [--size WxH]`:
/// an offscreen picture of a world.
int RunWorldRenderCommand(const Args& args);

/// `mrsim run WORLD [--seed N] [--out DIR] [--video FILE.mp4] [--physics bullet|kinematic]`.
int RunRunCommand(const Args& args);

/// `mrsim exp NAME ...`: dispatches to the experiment subcommands below.
int RunExpCommand(const Args& args);

/// `mrsim exp visibility WORLD --out DIR [--cell M] [--threats FILE]`: threat
/// visibility maps as PNGs (Fig. 2.7) and DIR/agreement.json.
int RunExpVisibilityCommand(const Args& args);
/// `mrsim exp epo --out DIR ...` (docs/epo.md).
int RunExpEpoCommand(const Args& args);
/// `mrsim exp surveillance WORLD [--out DIR] [--video FILE] [--seed N] [--duration S] [--grid RxC]`
///: UAV patrols, camera detections and the C2 threat map.
int RunExpSurveillanceCommand(const Args& args);
/// `mrsim exp vmcpso-table --out DIR ...` (Table 4.2 planned and executed).
int RunExpVmcpsoTable(const Args& args);
/// `mrsim exp moving-target --out DIR ...` (Sect. 4.3.2, GPP/LPP).
int RunExpMovingTarget(const Args& args);
/// `mrsim exp engagement-baselines` (cli_exp_engagement.cc).
int RunExpEngagementBaselines(const Args& args);
/// `mrsim exp marl` (cli_exp_marl.cc).
int RunExpMarl(const Args& args);
/// `mrsim exp planner-arena` (cli_exp_planner_arena.cc).
int RunExpPlannerArena(const Args& args);
int RunExpPlannerReliability(const Args& args);
/// Parses a non-negative integer seed; throws InputError naming the flag.
unsigned long long ParseSeed(const std::string& flag, const std::string& value);

}  // namespace mrsim::experiments
