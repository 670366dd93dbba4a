"""Speed of the Python bindings (docs/python.md): each environment's loop
from Python against the same loop in C++, and offscreen frames into numpy.

- RendezvousEnv: the same uniform random (v, w) commands, drawn beforehand,
  stepped through env.step() (the Python side builds observations and
  rewards) and through World.run_commands (one C++ call for the whole loop,
  reading the same states). Both end in the same state hash (checked).
- EngagementEnv: the rule policy written in Python (as tests/python) through
  env.step() against EngagementEpisode::Run() with the C++ rule policy
  (mrsim.run_engagement); the same decisions, the same hash (checked).
- Frames: Renderer.render(world, 320, 240) into an (240, 320, 3) uint8 array.

Prints medians over --repeats repetitions, each running the Python and
the C++ loop in turn. Not a test: timings decide nothing.

    PYTHONPATH=build/python python3 python/bench/bench_envs.py [--repeats 5]
"""
import argparse
import os
import statistics
import time

import numpy as np

import mrsim
from mrsim.envs import EngagementEnv, RendezvousEnv

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--repeats", type=int, default=5)
parser.add_argument("--steps", type=int, default=400, help="RendezvousEnv control periods per repetition")
parser.add_argument("--frames", type=int, default=200)
parser.add_argument("--physics", choices=("bullet", "kinematic"), default="bullet",
                    help="RendezvousEnv physics (EngagementEnv: kinematic and bullet)")
args = parser.parse_args()


def paired(python_loop, cpp_loop):
    """Runs the two loops in turn --repeats times (the machine is shared:
    pairing keeps both under the same load); returns the median times and
    the median of the per-repetition cost (Python - C++) / C++, in wall time
    and in the process's CPU time (all threads; less sensitive to other
    processes on the machine)."""
    py, cpp, cost, cpu_cost = [], [], [], []
    for _ in range(args.repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        python_loop()
        t1, c1 = time.perf_counter(), time.process_time()
        cpp_loop()
        t2, c2 = time.perf_counter(), time.process_time()
        py.append(t1 - t0)
        cpp.append(t2 - t1)
        cost.append((t1 - t0) / (t2 - t1) - 1)
        cpu_cost.append((c1 - c0) / (c2 - c1) - 1)
    return statistics.median(py), statistics.median(cpp), statistics.median(cost), statistics.median(cpu_cost)


def median_time(fn):
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def rendezvous(world, robots, target=None):
    env = RendezvousEnv(world=world, physics=args.physics, target=target, time_limit_s=1e6)
    rng = np.random.Generator(np.random.PCG64(1))
    actions = rng.uniform(env.action_space.low, env.action_space.high, size=(args.steps,) + env.action_space.shape)
    hashes = {}

    def python_loop():
        env.reset(seed=1)
        for a in actions:
            env.step(a)
        hashes["py"] = env.state_hash

    def cpp_loop():
        w = mrsim.World(env.model, seed=1, physics=args.physics, uavs=False, c2=False)
        hashes["cpp"] = w.run_commands(actions, env.substeps)

    py, cpp, cost, cpu_cost = paired(python_loop, cpp_loop)
    assert hashes["py"] == hashes["cpp"], "the Python and C++ loops disagree"
    print(f"RendezvousEnv {robots} robots ({args.physics}): Python {args.steps / py:8.1f} steps/s, "
          f"C++ {args.steps / cpp:8.1f} steps/s, binding cost {100 * cost:+.1f} % wall, {100 * cpu_cost:+.1f} % CPU")
    env.close()


def rule(f):
    if f["threatened_by_unbeatable"]:
        return 1
    if f["first_target_type"] == 0:
        return 3
    return 0 if f["first_target_distance_m"] <= f["own_range_m"] else 2


def engagement(physics):
    env = EngagementEnv(physics=physics)
    out = {}

    def python_loop():
        obs, infos = env.reset(seed=1)
        steps = 0
        while env.agents:
            obs, _, _, _, infos = env.step({a: rule(infos[a]["features"]) for a in env.agents})
            steps += 1
        out["steps"] = steps
        out["py"] = env.stepper.world().state_hash

    def cpp_loop():
        out["cpp"] = mrsim.run_engagement(env.model, seed=1, physics=physics, policy="rule")["state_hash"]

    cpp_loop()  # warm-up: the Model samples the planners' obstacle field on first use
    py, cpp, cost, cpu_cost = paired(python_loop, cpp_loop)
    assert out["py"] == out["cpp"], "the Python and C++ episodes disagree"
    sim_s = env.stepper.result()["end_time_s"]
    print(f"EngagementEnv 6 robots ({physics}): {out['steps']} steps in {sim_s:.1f} s simulated; "
          f"Python {py:.3f} s/episode ({out['steps'] / py:.1f} steps/s), C++ Run() {cpp:.3f} s/episode, "
          f"binding cost {100 * cost:+.1f} % wall, {100 * cpu_cost:+.1f} % CPU")
    env.close()


def frames(name):
    model = mrsim.load_world(os.path.join(REPO, "worlds", name))
    world = mrsim.World(model, physics="kinematic")
    for view in ("top", "perspective"):
        r = mrsim.Renderer(model, view)
        r.render(world, 320, 240)  # warm-up
        t = median_time(lambda: [r.render(world, 320, 240) for _ in range(args.frames)])
        print(f"Frames 320x240 ({view}, {name}) into numpy: {args.frames / t:7.1f} frames/s")


print(f"medians of {args.repeats} repetitions")
rendezvous(os.path.join(REPO, "worlds", "rendezvous.world"), 3)
eng = mrsim.load_world(os.path.join(REPO, "worlds", "engagement.world"))
rendezvous(eng, 6, target=eng.info["mission"]["goal"])
engagement("kinematic")
engagement("bullet")
for name in ("rendezvous.world", "urban_mesh.world", "engagement.world"):
    frames(name)
