"""The planners from Python: ``mrsim plan`` and ``mrsim cbba`` in their JSON
formats (docs/plan.md, docs/cbba.md), and the threat visibility maps as numpy arrays."""
import json
import os

from . import _mrsim


def _text(problem, what):
    """JSON text and a name for messages: a dict, or the path of a file."""
    if isinstance(problem, dict):
        try:
            return json.dumps(problem, allow_nan=False), what
        except ValueError as e:  # NaN or infinity: not JSON
            raise _mrsim.InputError(f"{what}: a number is not finite ({e})") from None
    if isinstance(problem, (str, os.PathLike)):
        path = os.fspath(problem)
        try:
            with open(path, encoding="utf-8") as f:
                return f.read(), path
        except OSError as e:
            raise _mrsim.InputError(f"{path}: cannot read ({e.strerror})") from None
    raise TypeError(f"{what}: expected a dict or a file path, got {type(problem).__name__}")


def plan(problem, seed=1):
    """One trajectory: ``mrsim plan PROBLEM --seed SEED``'s result as a dict.

    ``problem`` is a dict in the ``mrsim plan`` format or the path of such a
    file. Bad input raises ``mrsim.InputError`` naming the field (and the
    file); a plan whose cost or nodes come out non-finite raises RuntimeError.
    """
    if int(seed) != seed or seed < 0:
        raise _mrsim.InputError(f"plan: seed must be a non-negative integer, got {seed!r}")
    text, source = _text(problem, "problem")
    return json.loads(_mrsim.plan_json(text, source, int(seed)))


def cbba(instance):
    """One CBBA auction: ``mrsim cbba INSTANCE``'s output as a dict."""
    text, source = _text(instance, "instance")
    return json.loads(_mrsim.cbba_json(text, source))


def visibility_maps(model, cell_m=0.01, method="outline"):
    """The visibility maps (2.12)-(2.15) of a model's threats, all alive:
    ``{"common": (ny, nx) uint8, "maps": (T, ny, nx) uint8, "origin": [x, y],
    "cell_m": h}`` with 1 = seen, rows along y. ``method``: "outline" (exact
    shadows of the obstacles cut by the plane) or "sweep" (Algorithm 1 on
    the sampled distance grid), as ``mrsim exp visibility --method``."""
    return _mrsim.visibility_maps(model, cell_m, method)
