"""A random policy on EngagementEnv (PettingZoo ParallelEnv API): the six
e-pucks of worlds/engagement.world pick a uniformly random behaviour at each
decision point; one episode in kinematic physics.

    PYTHONPATH=build/python python3 examples/python/random_engagement.py [--seed N] [--mission-time S]
"""
import argparse

from mrsim.envs import EngagementEnv
from mrsim.envs.engagement import OPTIONS

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--mission-time", type=float, default=None, help="T_m [s] (default: the world's)")
parser.add_argument("--physics", choices=("kinematic", "bullet"), default="kinematic")
args = parser.parse_args()

env = EngagementEnv(physics=args.physics, mission_time_s=args.mission_time)
obs, infos = env.reset(seed=args.seed)
for agent in env.possible_agents:
    env.action_space(agent).seed(args.seed + env.possible_agents.index(agent))
returns = {a: 0.0 for a in env.possible_agents}
decisions = 0
while env.agents:
    actions = {a: env.action_space(a).sample() for a in env.agents}
    decisions += sum(infos[a]["decision"] for a in env.agents)
    obs, rewards, terminations, truncations, infos = env.step(actions)
    for a, r in rewards.items():
        returns[a] += r
result = env.stepper.result()
print(f"{decisions} decisions, end at {result['end_time_s']:.1f} s: survival {result['survival_rate']:.2f}, "
      f"destruction {result['destruction_rate']:.2f}")
for robot in result["robots"]:
    share = max(range(5), key=lambda k: robot["option_seconds"][k])
    print(f"  {robot['name']} (type {robot['type']}): return {returns[robot['name']]:+8.2f}, "
          f"{'alive' if robot['alive'] else 'destroyed'}, kills {robot['kills']}, mostly {OPTIONS[share]}")
env.close()
