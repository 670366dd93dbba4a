// `mrsim run WORLD`: the rendezvous mission of a world file (thesis Sect. 4.4),
// planned with Dec-VMCPSO, driven in Bullet (or kinematic) physics through the
// tracking controller, measured, and optionally filmed.
#include <memory>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/missions.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "sim/model.h"

namespace mrsim::experiments {
namespace {

StationaryRendezvousRun ParseArgs(const Args& args) {
  static const char* kUsage =
      "usage: mrsim run WORLD [--seed N] [--out DIR] [--video FILE.mp4] [--physics bullet|kinematic]\n"
      "                 [--snapshots T1,T2,...] [--no-refine-pairs] [--jobs N]\n"
      "Plans the world's rendezvous mission with Dec-VMCPSO, drives the UGVs through the tracking\n"
      "controller and writes DIR/summary.json and DIR/trajectory.csv (README). --jobs: planning threads\n"
      "(default: the cores; the results do not depend on it).\n";
  StationaryRendezvousRun o;
  ArgCursor cur(args, kUsage);
  while (cur.Next()) {
    const std::string& a = cur.arg();
    if (a == "--seed") {
      o.seed = ParseSeed("--seed", cur.Value());
    } else if (a == "--out") {
      o.out = cur.Value();
    } else if (a == "--video") {
      o.video = cur.Value();
    } else if (a == "--physics") {
      o.physics = ParsePhysicsFlag("--physics", cur.Value());
    } else if (a == "--no-refine-pairs") {
      o.refine_pairs = false;
    } else if (a == "--jobs") {
      o.jobs = cur.PositiveInt();
    } else if (a == "--snapshots") {
      o.snapshots = cur.Times();
    } else {
      cur.Positional(&o.world, "run", "world file");
    }
  }
  cur.Require(o.world, "WORLD");
  return o;
}

}  // namespace

int RunRunCommand(const Args& args) {
  const StationaryRendezvousRun run = ParseArgs(args);
  const std::shared_ptr<const sim::Model> model = sim::Model::Load(run.world);
  if (model->ugvs().empty()) throw InputError(run.world + ": the world has no UGVs");
  bool moving = false;
  for (const sim::RendezvousDef& r : model->def().mission.rendezvous) moving = moving || r.velocity_mps.norm() > 0;
  if (!moving) return RunStationaryRendezvous(model, run);
  // A moving target: the GPP/LPP loop of Sect. 4.3.2 (as `mrsim exp
  // moving-target`), with this command's options.
  MovingTargetRun mt;
  mt.world = run.world;
  mt.out = run.out;
  mt.seed = run.seed;
  mt.physics = run.physics;
  mt.video = run.video;
  mt.plots = false;
  if (!run.snapshots.empty()) mt.snapshots = run.snapshots;
  return RunMovingTargetMission(model, mt);
}

}  // namespace mrsim::experiments
