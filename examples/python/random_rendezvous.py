"""A random policy on RendezvousEnv (Gymnasium API): uniform (v, w) commands
for the three e-pucks of worlds/rendezvous.world, one episode, in Bullet.

    PYTHONPATH=build/python python3 examples/python/random_rendezvous.py [--seed N] [--steps N]
"""
import argparse

import numpy as np

from mrsim.envs import RendezvousEnv

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--steps", type=int, default=200, help="control periods of 0.05 s")
args = parser.parse_args()

env = RendezvousEnv(physics="bullet")
obs, info = env.reset(seed=args.seed)
env.action_space.seed(args.seed)
total = 0.0
for step in range(args.steps):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    total += reward
    if terminated or truncated:
        break
distance = np.hypot(obs[:, 6], obs[:, 7])
print(f"t = {info['t_s']:.2f} s, return {total:+.3f}, distances to the stand-off points "
      + ", ".join(f"{r} {d:.3f} m" for r, d in zip(env.robots, distance))
      + f", state hash {env.state_hash:016x}")
env.close()
