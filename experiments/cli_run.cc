// `mrsim run WORLD`: the rendezvous mission of a world file (thesis Sect. 4.4),
// planned with Dec-VMCPSO, driven in Bullet (or kinematic) physics through the
// tracking controller, measured, and optionally filmed.
#include <memory>

#include "experiments/cli.h"
#include "experiments/cli_args.h"
#include "experiments/engagement_mission.h"
#include "experiments/film.h"
#include "experiments/missions.h"
#include "experiments/planner_support.h"
#include "experiments/plan_problem.h"
#include "experiments/run_support.h"
#include "sim/model.h"

namespace mrsim::experiments {
namespace {

struct RunArgs {
  StationaryRendezvousRun run;
  std::string policy = "rule";
  std::string scoring_file;
};

RunArgs ParseArgs(const Args& args) {
  static const std::string kUsage = std::string(
      "usage: mrsim run WORLD [--seed N] [--out DIR] [--video FILE.mp4] [--physics bullet|kinematic]\n"
      "                 [--snapshots T1,T2,...] [--no-refine-pairs] [--jobs N]\n"
      "                 [--view top|perspective|chase:ROBOT|split[:ROBOT]] [--size WxH] [--fps F]\n"
      "                 [--speed S] [--hold S]\n"
      "                 [--policy rule|fixed:N|random|WEIGHTS.json] [--scoring-matrix FILE.json]\n"
      "                 [--planner vmcpso|straight-line|ompl-rrtstar|ompl-bitstar] [--duration S]\n"
      "Runs the mission of the world file; what it runs depends on the world:\n"
      "- a rendezvous with a stationary target: plans with Dec-VMCPSO, drives the UGVs through the\n"
      "  tracking controller, writes DIR/summary.json and DIR/trajectory.csv (docs/rendezvous.md).\n"
      "  The first planning round tries every planning order for teams of up to 4 robots; larger\n"
      "  teams plan in the UGVs' name order, with no search.\n"
      "- a rendezvous with a moving target: the GPP/LPP loop of `mrsim exp moving-target` (no plots).\n"
      "- an engagement world (threats, a goal and a duration, no rendezvous): the integrated mission\n"
      "  of thesis Ch. 5; writes summary.json, events.csv, options.csv, trajectory.csv\n"
      "  (docs/engagement.md).\n"
      "  --seed N             random seed (default 1)\n"
      "  --out DIR            output folder (default out/run)\n"
      "  --video FILE.mp4     also film the run (default: no video)\n"
      "  --physics P          bullet (default) or kinematic\n"
      "  --snapshots T1,...   top-view PNGs at these times [s] (default: none; a moving target:\n"
      "                       0,5,10,15,20)\n"
      "  --no-refine-pairs    stationary rendezvous: skip the pair refinement (default: on)\n"
      "  --jobs N             threads for the planning swarms and the visibility maps (default: the\n"
      "                       cores; the results do not depend on it)\n"
      "  --planner NAME       stationary rendezvous: each robot plans alone with NAME instead of\n"
      "                       Dec-VMCPSO, same tracking and summary (default: Dec-VMCPSO;\n"
      "                       docs/planners.md)\n"
      "  --policy P           engagement: the behaviour policy, rule (default), fixed:1 .. fixed:5,\n"
      "                       random, or a weights.json of `mrsim exp marl` (the learned policy)\n"
      "  --scoring-matrix F   engagement: the CBBA matrix M, JSON with M_star or scoring_matrix\n"
      "                       (default: the world's, else the M* of `mrsim exp epo`)\n"
      "  --duration S         rendezvous: the mission time [s], at most 3600 (default: the latest\n"
      "                       t_d + 15 s, at least the world's <mrsim:duration>)\n"
      "Exit codes: 0 the mission succeeded (rendezvous: every robot arrived without a collision;\n"
      "engagement runs always: they are scored); 1 it failed (outputs written, summary.json\n"
      "success false with each robot's failure) or a planner failed; 2 bad input, before planning.\n") +
      kFilmUsage;
  RunArgs ra;
  StationaryRendezvousRun& o = ra.run;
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
    } else if (a == "--duration") {
      o.duration_s = cur.PositiveNumber(3600.0);
    } else if (a == "--snapshots") {
      o.snapshots = cur.Times();
    } else if (a == "--policy") {
      ra.policy = cur.Value();
    } else if (a == "--planner") {
      o.planner = cur.Value();
    } else if (a == "--scoring-matrix") {
      ra.scoring_file = cur.Value();
    } else if (ParseFilmFlag(cur, &o.film)) {
    } else {
      cur.Positional(&o.world, "run", "world file");
    }
  }
  cur.Require(o.world, "WORLD");
  return ra;
}

}  // namespace

int RunRunCommand(const Args& args) {
  const RunArgs ra = ParseArgs(args);
  const StationaryRendezvousRun& run = ra.run;
  if (!run.planner.empty()) MakePlanner(DefaultPlannerRegistry(), run.planner, "--planner");  // exit 2 before any work
  const std::shared_ptr<const sim::Model> model = LoadWorldModel(run.world);
  if (model->ugvs().empty()) throw InputError(run.world + ": the world has no UGVs");
  CheckFilmOutputs(run.video, run.out, run.film, *model);  // exit 2 before any planning
  const bool stationary_only = !run.planner.empty();
  if (IsEngagementWorld(model->def())) {
    if (stationary_only) throw InputError(run.world + ": --planner is for stationary rendezvous worlds");
    if (run.duration_s) throw InputError(run.world + ": --duration is for rendezvous worlds (an engagement has its own)");
    EngagementRun er;
    er.world = run.world;
    er.out = run.out;
    er.video = run.video;
    er.film = run.film;
    er.snapshots = run.snapshots;
    er.settings.seed = run.seed;
    er.settings.physics = run.physics;
    er.settings.policy = ra.policy;
    er.settings.jobs = run.jobs;
    if (!ra.scoring_file.empty()) er.settings.scoring = ReadScoringMatrix(ra.scoring_file);
    return RunEngagementMission(model, er);
  }
  if (ra.policy != "rule" || !ra.scoring_file.empty())
    throw InputError(run.world + ": --policy and --scoring-matrix are for engagement worlds");
  bool moving = false;
  for (const sim::RendezvousDef& r : model->def().mission.rendezvous) moving = moving || r.velocity_mps.norm() > 0;
  if (!moving) return RunStationaryRendezvous(model, run);
  if (stationary_only) throw InputError(run.world + ": --planner is for stationary rendezvous worlds (this target moves)");
  // A moving target: the GPP/LPP loop of Sect. 4.3.2 (as `mrsim exp
  // moving-target`), with this command's options.
  MovingTargetRun mt;
  mt.world = run.world;
  mt.out = run.out;
  mt.seed = run.seed;
  mt.physics = run.physics;
  mt.video = run.video;
  mt.film = run.film;
  mt.plots = false;
  mt.duration_s = run.duration_s;
  if (!run.snapshots.empty()) {
    mt.snapshots = run.snapshots;
    mt.snapshots_given = true;
  }
  return RunMovingTargetMission(model, mt);
}

}  // namespace mrsim::experiments
