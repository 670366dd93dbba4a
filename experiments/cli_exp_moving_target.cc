// `mrsim exp moving-target`: the thesis's moving-target rendezvous (Sect.
// 4.3.2, Algorithm 8 with GPP/LPP and Algorithm 7, Figs. 4.7–4.8). Every
// planning period the robots that have not arrived plan a global path
// (4.31) to the target's predicted position and a local path (4.30) to the
// boundary point of Algorithm 7 (or (4.31) once the target is in reach); each
// tracks its local plan's exact reference with the Kanayama controller in
// Bullet (or kinematic) physics. Robots stop at a stand-off point short of
// the target on their arrival heading (three robots cannot share a point).
#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/film.h"
#include "experiments/missions.h"
#include "experiments/run_support.h"

namespace mrsim::experiments {
namespace {

MovingTargetRun ParseMovingArgs(const Args& args) {
  static const std::string kUsage = std::string(
      "usage: mrsim exp moving-target --out DIR [--world FILE] [--video FILE.mp4] [--seed N]\n"
      "                               [--physics bullet|kinematic] [--planning-period S] [--no-plots]\n"
      "                               [--thesis-loop] [--view V] [--size WxH] [--fps F] [--speed S] [--hold S]\n"
      "Sect. 4.3.2: three robots meet a moving target with GPP/LPP re-planned every planning period\n"
      "and Kanayama tracking; writes DIR/summary.json, DIR/velocities.csv, DIR/trajectory.csv,\n"
      "snapshots and plots (docs/moving_target.md).\n"
      "  --out DIR              output folder (required)\n"
      "  --world FILE           the world (default worlds/rendezvous_moving.world)\n"
      "  --video FILE.mp4       also film the run (default: no video)\n"
      "  --seed N               random seed (default 1)\n"
      "  --physics P            bullet (default) or kinematic\n"
      "  --planning-period S    seconds between planning steps (default 0.5)\n"
      "  --no-plots             no fig4_7_velocities.png and trajectories.png\n"
      "  --thesis-loop          Algorithms 7-8 exactly as printed, without mrsim's agreed arrival\n"
      "                         time, plan commitment, teammate risk and terminal-tangent term\n") +
      kFilmUsage;
  MovingTargetRun o;
  o.world = MRSIM_SOURCE_DIR "/worlds/rendezvous_moving.world";
  ArgCursor w(args, kUsage);
  while (w.Next()) {
    const std::string& a = w.arg();
    if (a == "--out") o.out = w.Value();
    else if (a == "--world") o.world = w.Value();
    else if (a == "--video") o.video = w.Value();
    else if (a == "--seed") o.seed = ParseSeed(a, w.Value());
    else if (a == "--physics") o.physics = ParsePhysicsFlag(a, w.Value());
    else if (a == "--no-plots") o.plots = false;
    else if (a == "--thesis-loop") o.thesis_loop = true;
    else if (a == "--planning-period") o.planning_period_s = w.PositiveNumber();
    else if (ParseFilmFlag(w, &o.film)) continue;
    else w.Unknown();
  }
  if (o.out.empty()) throw InputError(std::string("missing --out DIR\n") + kUsage);
  return o;
}

}  // namespace

int RunExpMovingTarget(const Args& args) {
  MovingTargetRun run = ParseMovingArgs(args);
  const std::shared_ptr<const sim::Model> model = LoadWorldModel(run.world);
  CheckFilmOutputs(run.video, run.out, run.film, *model);  // exit 2 before any planning
  return RunMovingTargetMission(model, run);
}

}  // namespace mrsim::experiments
