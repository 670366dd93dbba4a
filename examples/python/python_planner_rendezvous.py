"""A planner written in Python drives the three e-pucks of
worlds/rendezvous.world to the rendezvous in Bullet (RendezvousEnv).

Each robot follows a potential field: attraction to a way point 0.2 m
before its stand-off point on the arrival heading gamma_d (then to the
stand-off point itself), repulsion from the buildings (circles around their
footprints) and from the other robots. Its speed is the remaining distance
over the time left to t_d, so that it arrives about on time. The robots' v
and w limits are the env's action space.

    PYTHONPATH=build/python python3 examples/python/python_planner_rendezvous.py [--seed N]
"""
import argparse
import math

import numpy as np

from mrsim.envs import RendezvousEnv

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--physics", choices=("bullet", "kinematic"), default="bullet")
args = parser.parse_args()

env = RendezvousEnv(physics=args.physics)
info = env.model.info
arrivals = {a["robot"]: a for a in info["mission"]["arrivals"]}
t_d = np.array([arrivals[r]["time_s"] for r in env.robots])
gamma = np.array([arrivals[r]["heading_rad"] for r in env.robots])
approach = np.stack([np.cos(gamma), np.sin(gamma)], axis=1)
pre = env.standoff - 0.2 * approach  # way point before the stand-off point
# Buildings as circles: half the footprint diagonal plus the e-puck radius and a margin.
obstacles = [(np.array(o["center"][:2]), 0.5 * math.hypot(o["size"][0], o["size"][1]) + 0.035 + 0.02)
             for o in info["obstacles"]]
v_max, w_max = env.action_space.high[:, 0], env.action_space.high[:, 1]


def plan(obs, t, stage):
    """(v, w) of every robot from the observation (positions, headings)."""
    p = obs[:, 0:2]
    heading = np.arctan2(obs[:, 3], obs[:, 2])
    commands = np.zeros((len(p), 2))
    for i in range(len(p)):
        if np.hypot(*(pre[i] - p[i])) < 0.04:
            stage[i] = 1
        aim = env.standoff[i] if stage[i] else pre[i]
        to_aim = aim - p[i]
        force = to_aim / max(np.linalg.norm(to_aim), 1e-9)
        for c, r in obstacles:
            d = p[i] - c
            dist = np.linalg.norm(d)
            if dist < r + 0.1:
                force += 0.6 * (r + 0.1 - dist) / 0.1 * d / dist
        for j in range(len(p)):
            d = p[i] - p[j]
            dist = np.linalg.norm(d)
            if j != i and dist < 0.12:
                force += 0.5 * (0.12 - dist) / 0.12 * d / max(dist, 1e-9)
        remaining = np.linalg.norm(to_aim) + (0 if stage[i] else 0.2)
        v = min(v_max[i], remaining / max(t_d[i] - t, 0.5))
        error = math.atan2(force[1], force[0]) - heading[i]
        error = math.atan2(math.sin(error), math.cos(error))
        commands[i] = (v * max(0.0, math.cos(error)), np.clip(4.0 * error, -w_max[i], w_max[i]))
    return commands


obs, info = env.reset(seed=args.seed)
stage = np.zeros(len(env.robots), dtype=int)
arrived_at = np.full(len(env.robots), np.nan)
heading_at = np.full(len(env.robots), np.nan)
while True:
    obs, reward, terminated, truncated, info = env.step(plan(obs, info["t_s"], stage))
    for i in np.flatnonzero(info["arrived"] & np.isnan(arrived_at)):
        arrived_at[i] = info["t_s"]
        heading_at[i] = math.atan2(obs[i, 3], obs[i, 2])
    if terminated or truncated:
        break
for i, r in enumerate(env.robots):
    if np.isnan(arrived_at[i]):
        print(f"{r}: not arrived by {info['t_s']:.2f} s (t_d = {t_d[i]:.1f} s)")
        continue
    err = math.degrees(math.atan2(math.sin(heading_at[i] - gamma[i]), math.cos(heading_at[i] - gamma[i])))
    print(f"{r}: arrived at {arrived_at[i]:.2f} s (t_d = {t_d[i]:.1f} s), heading error {err:+.1f} deg")
print(f"{'all arrived' if terminated else 'time limit'} at t = {info['t_s']:.2f} s")
env.close()
