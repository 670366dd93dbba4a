"""EngagementEnv: the engagement mission of thesis Ch. 5 with the PettingZoo
``ParallelEnv`` API (docs/python.md).

Agents are the UGVs (canonical name order). The mission runs as ``mrsim run``
runs it (UAV patrol, C2, CBBA, Dec-VMCPSO, tracking, engagement); only the
behaviour policy is Python's: at each robot's decision point (its option
terminated, (5.45)-(5.50)) the environment returns and the robot's action
is its option, 0..4 for Engagement, Concealment, Move to the allocated
target, Move to the goal, Standby (Sect. 5.1). The team decides robot by
robot in index order within a planning step, and each decision may change
what the next robot's planning sees, so one step() answers one decision:
``infos[agent]["decision"]`` is True for the one agent whose action is
used; the others' actions are checked against the space and ignored.

Observation: the 13 features of Table 5.1 scaled as the learner of
planners/marl scales them (planners/marl/features.h; distances / arena
diagonal, time / T_m), as of the robot's last planning step (before its
first one: its type, attack range and distance to the goal from the start). Reward: the sum
of (5.40)-(5.44) over the robot's SMDP steps completed since the previous
step(). A robot is terminated when its destruction is reported; everyone is
terminated when one side is gone, and truncated at the mission time T_m.
"""
import numpy as np

from .. import _mrsim
from ._common import Box, Discrete, ParallelEnv, SeededEnv, load_model, repo_path

OPTIONS = ("engagement", "concealment", "move_to_target", "move_to_goal", "standby")
FEATURES = ("W", "T", "A", "k_j1", "k_j-", "k_i", "D_g", "D_j1", "D_j-", "S_j1", "S_i", "V", "N_e")


class EngagementEnv(SeededEnv, ParallelEnv):
    metadata = {"render_modes": ["rgb_array"], "name": "mrsim_engagement_v0", "is_parallelizable": True,
                "render_fps": 4}

    def __init__(self, world=None, physics="kinematic", mission_time_s=None, render_mode=None,
                 render_size=(320, 240), jobs=1):
        self.model = load_model(repo_path("worlds/engagement.world") if world is None else world)
        info = self.model.info
        if not info["mission"]["engagement_world"]:
            raise _mrsim.InputError(f"{info['source_file'] or info['name']}: not an engagement world "
                                    "(needs UGVs, threats, a goal and a duration)")
        if physics not in ("bullet", "kinematic"):
            raise _mrsim.InputError(f"physics: expected 'bullet' or 'kinematic', got {physics!r}")
        if render_mode not in (None, "rgb_array"):
            raise _mrsim.InputError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.physics = physics
        self.mission_time_s = mission_time_s
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.jobs = int(jobs)
        self.possible_agents = [u["name"] for u in info["ugvs"]]
        self.agents = []
        n_threats = len(info["threats"])
        inf = np.inf
        low = np.zeros(13)
        low[5] = 1.0  # k_i
        high = np.array([1, 1, 1, 3, 3, 3, inf, inf, inf, 1, 1, 1, n_threats], dtype=np.float64)
        # One space object per agent, returned by every call (PettingZoo's test checks identity).
        self.observation_spaces = {a: Box(low, high, dtype=np.float64) for a in self.possible_agents}
        self.action_spaces = {a: Discrete(len(OPTIONS)) for a in self.possible_agents}
        self._stepper = None
        self._renderer = None
        self._index = {a: i for i, a in enumerate(self.possible_agents)}

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    # -- PettingZoo API --------------------------------------------------
    def reset(self, seed=None, options=None):
        self._check_open("reset")
        if options is not None and not isinstance(options, dict):
            raise _mrsim.InputError("reset: options must be a dict or None")
        episode_seed = self._episode_seed(seed)
        if self._stepper is not None:
            self._stepper.close()
        self._stepper = _mrsim.EngagementStepper(self.model, seed=episode_seed, physics=self.physics,
                                                 mission_time_s=self.mission_time_s, jobs=self.jobs)
        self.episode_seed = episode_seed
        self.agents = list(self.possible_agents)
        self._stepper.take_rewards()
        obs = self._observations(self.agents)
        return obs, self._infos(self.agents)

    def step(self, actions):
        self._check_open("step")
        s = self._stepper
        if s is None:
            raise RuntimeError("EngagementEnv.step: call reset() first")
        if not self.agents:
            raise RuntimeError("EngagementEnv.step: the episode is over; call reset()")
        if not isinstance(actions, dict):
            raise _mrsim.InputError("actions: expected a dict {agent: option 0..4}")
        for agent, a in actions.items():
            if agent not in self._index:
                raise _mrsim.InputError(f"actions: unknown agent {agent!r}")
            if not self.action_spaces[agent].contains(a):
                raise _mrsim.InputError(f"actions[{agent!r}]: expected an integer option 0..4, got {a!r}")
        pending = self.possible_agents[s.pending] if s.pending >= 0 else None
        if pending is not None:
            if pending not in actions:
                raise _mrsim.InputError(f"actions: {pending!r} is at a decision point and needs an action")
            s.answer(int(actions[pending]) + 1)
        acting = list(self.agents)
        rewards_all = s.take_rewards()
        rewards = {a: float(rewards_all[self._index[a]]) for a in acting}
        terminations, truncations = {}, {}
        early_end = False
        if s.done:
            r = s.result()
            alive_robots = any(x["alive"] for x in r["robots"])
            alive_threats = r["destruction_rate"] < 1.0
            early_end = not (alive_robots and alive_threats)
        for a in acting:
            dead = s.reported_destroyed(self._index[a])
            terminations[a] = bool(dead or (s.done and early_end))
            truncations[a] = bool(s.done and not terminations[a])
        obs = self._observations(acting)
        infos = self._infos(acting)
        self.agents = [a for a in acting if not (terminations[a] or truncations[a])]
        return obs, rewards, terminations, truncations, infos

    def render(self):
        self._check_open("render")
        return self._frame(self._stepper.world() if self._stepper else None, threat_map=True)

    def close(self):
        if self._stepper is not None:
            self._stepper.close()
        self._stepper = None
        self._renderer = None
        self.agents = []
        self._closed = True

    def state(self):
        """The scaled features of every robot, (N, 13)."""
        self._check_open("state")
        if self._stepper is None:
            raise RuntimeError("EngagementEnv.state: call reset() first")
        return self._stepper.scaled_features()

    # -- what a caller may also want ---------------------------------------
    @property
    def stepper(self):
        """The mrsim.EngagementStepper of the episode (world, result, raw features)."""
        return self._stepper

    def _observations(self, agents):
        f = self._stepper.scaled_features()
        np.clip(f[:, 1], 0.0, 1.0, out=f[:, 1])  # T: t / T_m, which rounding may put a hair above 1 at the end
        return {a: f[self._index[a]].copy() for a in agents}

    def _infos(self, agents):
        s = self._stepper
        out = {}
        for a in agents:
            i = self._index[a]
            out[a] = {"decision": s.pending == i, "t_s": s.t_s, "option": OPTIONS[s.option(i) - 1],
                      "features": s.features(i)}
        return out
