"""The two spaces the environments need, shaped like Gymnasium's.

``Box`` and ``Discrete`` have the attributes and methods that Gymnasium's
env checker and PettingZoo's API test use (``shape``, ``dtype``, ``low``,
``high``, ``n``, ``start``, ``sample``, ``contains``, ``seed``,
``np_random``); where Gymnasium is installed, ``mrsim.envs`` uses its spaces
instead (``gymnasium.spaces.Box`` / ``Discrete``), so the environments work
unchanged with the real libraries. Every draw comes from the space's own
``numpy.random.Generator``, seeded by ``seed``; an unseeded space seeds
itself with 0 on first use (never from the clock).
"""
import numpy as np


class Space:
    """Base: a shape, a dtype and a seeded generator."""

    def __init__(self, shape, dtype, seed=None):
        self._shape = None if shape is None else tuple(int(s) for s in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed(0)
        return self._np_random

    def seed(self, seed=None):
        """Seeds the space's generator (None: 0). Returns [seed]."""
        seed = 0 if seed is None else int(seed)
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        self._np_random = np.random.Generator(np.random.PCG64(seed))
        return [seed]

    def __contains__(self, x):
        return self.contains(x)

    @property
    def is_np_flattenable(self):
        return True


class Box(Space):
    """A box in R^n: ``low <= x <= high`` elementwise, of one shape and dtype."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        shape = tuple(int(s) for s in shape)
        low = np.broadcast_to(np.asarray(low, dtype=np.float64), shape)
        high = np.broadcast_to(np.asarray(high, dtype=np.float64), shape)
        if np.any(np.isnan(low)) or np.any(np.isnan(high)):
            raise ValueError("Box: low and high must not be NaN")
        if np.any(low > high):
            raise ValueError("Box: low must be <= high everywhere")
        super().__init__(shape, dtype, seed)
        self.low = low.astype(dtype)
        self.high = high.astype(dtype)
        self.bounded_below = np.isfinite(low)
        self.bounded_above = np.isfinite(high)

    def is_bounded(self, manner="both"):
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError("manner must be 'both', 'below' or 'above'")

    def sample(self, mask=None):
        """Uniform inside bounded dimensions; exponential or normal beyond
        unbounded ones (as Gymnasium's Box)."""
        if mask is not None:
            raise ValueError("Box.sample: masks are not supported")
        rng = self.np_random
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        out = np.empty(self.shape, dtype=np.float64)
        both = self.bounded_below & self.bounded_above
        lower = self.bounded_below & ~self.bounded_above
        upper = ~self.bounded_below & self.bounded_above
        free = ~self.bounded_below & ~self.bounded_above
        out[both] = rng.uniform(low[both], high[both])
        out[lower] = low[lower] + rng.exponential(size=int(lower.sum()))
        out[upper] = high[upper] - rng.exponential(size=int(upper.sum()))
        out[free] = rng.normal(size=int(free.sum()))
        if np.issubdtype(self.dtype, np.integer):
            out = np.floor(out)
        return out.astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.allclose(self.low, other.low) and np.allclose(self.high, other.high))


class Discrete(Space):
    """The integers start, start + 1, ..., start + n - 1."""

    def __init__(self, n, seed=None, start=0):
        if int(n) != n or n <= 0:
            raise ValueError(f"Discrete: n must be a positive integer, got {n!r}")
        super().__init__((), np.int64, seed)
        self.n = np.int64(n)
        self.start = np.int64(start)

    def sample(self, mask=None):
        rng = self.np_random
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (int(self.n),) or mask.dtype != np.int8:
                raise ValueError(f"Discrete.sample: mask must be an int8 array of shape ({int(self.n)},)")
            allowed = np.flatnonzero(mask)
            if allowed.size == 0:
                return self.start
            return np.int64(self.start + rng.choice(allowed))
        return np.int64(self.start + rng.integers(self.n))

    def contains(self, x):
        if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
            v = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and np.issubdtype(x.dtype, np.integer):
            v = int(x)
        else:
            return False
        return bool(self.start <= v < self.start + self.n)

    def __repr__(self):
        return f"Discrete({int(self.n)})" if self.start == 0 else f"Discrete({int(self.n)}, start={int(self.start)})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start
