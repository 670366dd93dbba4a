"""RendezvousEnv: e-pucks driven by (v, w) commands towards a rendezvous
target, with the Gymnasium ``Env`` API (docs/python.md).

One step is one control period (0.05 s, as ``mrsim run``): the commands are
held for control_dt_s / dt_s physics steps of the World (Bullet or
kinematic). Each controlled robot aims at its stand-off point, 0.15 m
before the target on its arrival heading (docs/rendezvous.md, "Arrival"), and has
arrived once its centre is within 0.153 m of the target; arrived robots are
stopped. Robots that are not controlled hold (0, 0).
"""
import math

import numpy as np

from .. import _mrsim
from ._common import Box, GymEnv, SeededEnv, load_model, repo_path

STANDOFF_M = 0.15
ARRIVAL_RADIUS_M = 0.153
# Observation columns of one robot.
OBS_COLUMNS = ("x", "y", "cos_theta", "sin_theta", "v", "w", "dx_standoff", "dy_standoff", "t_over_T")


class RendezvousEnv(SeededEnv, GymEnv):
    """Continuous control of one or more UGVs of a world.

    Observation: per controlled robot the 9 values of ``OBS_COLUMNS``
    (positions [m], heading as cos/sin, v [m/s], w [rad/s], the stand-off
    point minus the position [m], time / time limit); shape (9,) for one
    robot, (k, 9) for k. Action: (v, w) per robot within its limits, shape
    (2,) or (k, 2); values beyond the limits are clipped, a wrong shape or a
    non-finite value raises ``mrsim.InputError``. Reward: the decrease of the
    summed distance to the stand-off points [m] plus 1 for each robot that
    arrives. Terminated: every controlled robot has arrived; truncated: the
    time limit. Info: t_s, arrived, distance_m; ``env.state_hash`` is the World's hash.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, world=None, robots=None, physics="bullet", control_dt_s=0.05, time_limit_s=None,
                 target=None, render_mode=None, render_size=(320, 240)):
        self.model = load_model(repo_path("worlds/rendezvous.world") if world is None else world)
        info = self.model.info
        names = [u["name"] for u in info["ugvs"]]
        if not names:
            raise _mrsim.InputError(f"{info['source_file'] or info['name']}: the world has no UGVs")
        if robots is None:
            robots = names
        elif isinstance(robots, int):
            if not 1 <= robots <= len(names):
                raise _mrsim.InputError(f"robots: expected 1..{len(names)}, got {robots}")
            robots = names[:robots]
        for r in robots:
            if r not in names:
                raise _mrsim.InputError(f"robots: no UGV named {r!r} (the world has {', '.join(names)})")
        self.robots = list(robots)
        self._index = np.array([names.index(r) for r in self.robots])
        if render_mode not in (None, "rgb_array"):
            raise _mrsim.InputError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.physics = physics
        dt = info["dt_s"]
        self.substeps = int(round(control_dt_s / dt))
        if self.substeps < 1 or abs(self.substeps * dt - control_dt_s) > 1e-9:
            raise _mrsim.InputError(f"control_dt_s: must be a positive multiple of the physics step {dt} s")
        self.control_dt_s = self.substeps * dt

        mission = info["mission"]
        if target is None:
            if not mission["rendezvous"]:
                raise _mrsim.InputError(f"{info['source_file']}: no rendezvous target; pass target=(x, y)")
            target = mission["rendezvous"][0]["position"]
        target = np.asarray(target, dtype=np.float64)
        if target.shape != (2,) or not np.all(np.isfinite(target)):
            raise _mrsim.InputError("target: expected two finite numbers [m]")
        self.target = target
        arrivals = {a["robot"]: a for a in mission["arrivals"]}
        ugvs = {u["name"]: u for u in info["ugvs"]}
        standoff, vw, t_d = [], [], []
        for r in self.robots:
            a = arrivals.get(r, {})
            heading = a.get("heading_rad")
            if heading is None:  # from the start towards the target
                p = ugvs[r]["pose"]
                heading = math.atan2(target[1] - p[1], target[0] - p[0])
            standoff.append(target - STANDOFF_M * np.array([math.cos(heading), math.sin(heading)]))
            vw.append([ugvs[r]["v_max_mps"], ugvs[r]["w_max_radps"]])
            if a.get("time_s") is not None:
                t_d.append(a["time_s"])
        self.standoff = np.array(standoff)
        limits = np.array(vw)
        if time_limit_s is None:
            time_limit_s = max(t_d) + 10.0 if t_d else mission.get("duration_s", 30.0)
        if not time_limit_s > 0:
            raise _mrsim.InputError(f"time_limit_s: must be > 0, got {time_limit_s}")
        self.time_limit_s = float(time_limit_s)
        self.max_steps = int(math.ceil(self.time_limit_s / self.control_dt_s - 1e-9))

        k = len(self.robots)
        self._single = k == 1
        low, high = -limits, limits
        inf = np.inf
        obs_low = np.array([-inf, -inf, -1, -1, -inf, -inf, -inf, -inf, 0.0])
        obs_high = np.array([inf, inf, 1, 1, inf, inf, inf, inf, 1.0])
        if self._single:
            self.action_space = Box(low[0], high[0], dtype=np.float64)
            self.observation_space = Box(obs_low, obs_high, dtype=np.float64)
        else:
            self.action_space = Box(low, high, dtype=np.float64)
            self.observation_space = Box(np.tile(obs_low, (k, 1)), np.tile(obs_high, (k, 1)), dtype=np.float64)
        self._limits = limits
        self.world = None
        self._renderer = None
        self._core = None

    # -- Gymnasium API -------------------------------------------------
    def reset(self, *, seed=None, options=None):
        self._check_open("reset")
        if options is not None and not isinstance(options, dict):
            raise _mrsim.InputError("reset: options must be a dict or None")
        episode_seed = self._episode_seed(seed)
        if self.world is None:
            self.world = _mrsim.World(self.model, seed=episode_seed, physics=self.physics, uavs=False, c2=False)
            # The step's work (clip, hold, step, observe, reward) is one C++ call.
            self._core = _mrsim.RendezvousCore(self.world, self._index.tolist(), self.standoff, self.target,
                                               self._limits, ARRIVAL_RADIUS_M, self.time_limit_s, self.substeps,
                                               self._single)
        else:
            self.world.reset(episode_seed)
        self.episode_seed = episode_seed
        self._steps = 0
        info = {"t_s": self.world.time_s, "arrived": self._core.arrived(), "distance_m": self._core.distance()}
        return self._core.reset(), info

    def step(self, action):
        self._check_open("step")
        if self.world is None:
            raise RuntimeError("RendezvousEnv.step: call reset() first")
        obs, reward, terminated, t_s, arrived, distance = self._core.step(action)
        self._steps += 1
        truncated = not terminated and self._steps >= self.max_steps
        return obs, reward, terminated, truncated, {"t_s": t_s, "arrived": arrived, "distance_m": distance}

    def render(self):
        return self._frame(self.world)

    def close(self):
        self.world = None
        self._core = None
        self._renderer = None
        self._closed = True

    @property
    def state_hash(self):
        """The World's state hash now (sim/world.h)."""
        self._check_open("state_hash")
        return self.world.state_hash
