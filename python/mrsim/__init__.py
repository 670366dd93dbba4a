"""mrsim from Python: worlds, physics, planners, rendering and environments.

Import with ``PYTHONPATH=build/python`` after building (docs/python.md).
"""
from . import _mrsim
from ._mrsim import (EngagementStepper, Error, InputError, Model, Renderer, World,
                     check_world, generate_engagement_world, load_world, run_engagement)
from ._planning import cbba, plan, visibility_maps
from . import spaces

__all__ = ["Error", "InputError", "Model", "World", "Renderer", "EngagementStepper",
           "load_world", "check_world", "generate_engagement_world", "run_engagement",
           "plan", "cbba", "visibility_maps", "spaces", "envs"]


def __getattr__(name):
    # mrsim.envs is imported on first use.
    if name == "envs":
        import importlib
        return importlib.import_module(".envs", __name__)
    raise AttributeError(f"module 'mrsim' has no attribute {name!r}")
