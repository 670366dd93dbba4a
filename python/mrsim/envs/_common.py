"""What both environments share: the spaces and base classes of the real
libraries when installed, seeding, model loading and the closed state."""
import os

import numpy as np

from .. import _mrsim
from .. import spaces as _own_spaces

try:  # Gymnasium's spaces where installed, so that its tools accept ours.
    from gymnasium import spaces as _spaces
    from gymnasium import Env as GymEnv
except ImportError:  # pragma: no cover - Gymnasium is not on this machine
    _spaces = _own_spaces
    GymEnv = object

try:
    from pettingzoo import ParallelEnv
except ImportError:  # pragma: no cover
    ParallelEnv = object

Box = _spaces.Box
Discrete = _spaces.Discrete

# The repository root (python/mrsim/envs -> ../../..; build/python/mrsim/envs
# is a copy, so fall back to the source tree the build came from).
_HERE = os.path.dirname(os.path.abspath(__file__))


def repo_path(relative):
    """A path inside the repository (worlds/...), found from the package."""
    for root in (os.path.join(_HERE, "..", "..", ".."), os.path.join(_HERE, "..", "..", "..", ".."), os.getcwd()):
        p = os.path.normpath(os.path.join(root, relative))
        if os.path.exists(p):
            return p
    return relative


def load_model(world):
    """A Model from a Model or a world file path."""
    if isinstance(world, _mrsim.Model):
        return world
    if isinstance(world, (str, os.PathLike)):
        return _mrsim.load_world(os.fspath(world))
    raise TypeError(f"world: expected a world file path or an mrsim.Model, got {type(world).__name__}")


def check_seed(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _mrsim.InputError(f"reset: seed must be a non-negative integer or None, got {seed!r}")
    return int(seed)


class SeededEnv:
    """Gymnasium's seeding contract: reset(seed=s) seeds ``np_random`` with
    s and runs episode s; reset() draws the next episode's seed from
    ``np_random`` (seeded with 0 if never seeded: no clock, no OS entropy)."""

    _np_random = None
    _closed = False

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.Generator(np.random.PCG64(0))
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    def _episode_seed(self, seed):
        seed = check_seed(seed)
        if seed is not None:
            self._np_random = np.random.Generator(np.random.PCG64(seed))
            return seed
        return int(self.np_random.integers(0, 2**31 - 1))

    def _check_open(self, what):
        if self._closed:
            raise RuntimeError(f"{type(self).__name__}.{what}: the environment is closed")

    def _frame(self, world, **options):
        """render(): an (H, W, 3) uint8 top view of `world` with render_mode
        "rgb_array", else None; one Renderer per env, made on first use."""
        self._check_open("render")
        if self.render_mode != "rgb_array" or world is None:
            return None
        if getattr(self, "_renderer", None) is None:
            self._renderer = _mrsim.Renderer(self.model, "top")
        w, h = self.render_size
        return self._renderer.render(world, w, h, **options)
