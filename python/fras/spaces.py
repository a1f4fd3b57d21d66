"""Observation and action spaces in the style of Gymnasium's ``gymnasium.spaces`` (Box, Discrete,
Dict), without depending on Gymnasium: the same attributes (``shape``, ``dtype``, ``low``,
``high``, ``n``, ``spaces``) and methods (``contains``, ``sample``), so that code written against
Gymnasium's spaces reads them, and ``gymnasium.spaces.Box(space.low, space.high, dtype=space.dtype)``
converts one where Gymnasium is installed."""

import numpy as np


class Box:
    """An array of ``shape`` and ``dtype`` with every element in [low, high] (inf: unbounded).
    A shape of () is a scalar (a Python float in the observation)."""

    def __init__(self, low, high, shape, dtype=np.float64):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype) if np.isscalar(low) else np.asarray(low, self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype) if np.isscalar(high) else np.asarray(high, self.dtype)

    def contains(self, x):
        a = np.asarray(x)
        if a.shape != self.shape or not np.can_cast(a.dtype, self.dtype, casting="same_kind"):
            return False
        return bool(np.all(a >= self.low) and np.all(a <= self.high))

    def sample(self, rng=None):
        rng = np.random.default_rng() if rng is None else rng
        low = np.where(np.isfinite(self.low), self.low, -1e3) if self.dtype.kind == "f" else self.low
        high = np.where(np.isfinite(self.high), self.high, 1e3) if self.dtype.kind == "f" else self.high
        if self.dtype.kind == "f":
            return rng.uniform(low, high, self.shape).astype(self.dtype)
        return rng.integers(low, high, self.shape, endpoint=True).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low.min() if self.low.size else ''}, {self.high.max() if self.high.size else ''}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


class Discrete:
    """The integers 0 .. n-1."""

    def __init__(self, n):
        self.n = int(n)
        self.shape = ()
        self.dtype = np.dtype(np.int64)

    def contains(self, x):
        return isinstance(x, (int, np.integer)) and not isinstance(x, bool) and 0 <= int(x) < self.n

    def sample(self, rng=None, mask=None):
        """A uniform draw, among the True entries of ``mask`` when given (as Gymnasium's)."""
        rng = np.random.default_rng() if rng is None else rng
        if mask is None:
            return int(rng.integers(self.n))
        choices = np.flatnonzero(mask)
        if choices.size == 0:
            raise ValueError("mask: no action is allowed")
        return int(rng.choice(choices))

    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n


class Dict:
    """A dict of named spaces."""

    def __init__(self, spaces):
        self.spaces = dict(spaces)

    def __getitem__(self, key):
        return self.spaces[key]

    def __iter__(self):
        return iter(self.spaces)

    def keys(self):
        return self.spaces.keys()

    def items(self):
        return self.spaces.items()

    def contains(self, x):
        return isinstance(x, dict) and set(x) == set(self.spaces) and all(
            space.contains(x[key]) for key, space in self.spaces.items())

    def sample(self, rng=None):
        rng = np.random.default_rng() if rng is None else rng
        return {key: space.sample(rng) for key, space in self.spaces.items()}

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {v!r}" for k, v in self.spaces.items()) + ")"


def observation_space(grid, points, attachments):
    """RetractionEnv's observation space for an N x N grid, P top-surface points and K AP discs."""
    inf = np.inf
    n = grid
    binary = np.int8
    return Dict({
        "tissue_points_mm": Box(-inf, inf, (points, 3)),
        "tool_tips_mm": Box(-inf, inf, (2, 3)),
        "jaw_deg": Box(0.0, 180.0, (2,)),
        "tool_force_N": Box(0.0, inf, (2,)),
        "visibility": Box(0.0, 1.0, ()),
        "roi_mm": Box(-inf, inf, (3,)),
        "roi_block": Box(0, n, (2,), np.int64),
        "ap_centers_mm": Box(-inf, inf, (attachments, 3)),
        "ap_radius_mm": Box(0.0, inf, (attachments,)),
        "grasp_block": Box(0, n, (2, 2), np.int64),
        "at_block": Box(0, n, (2, 2), np.int64),
        "closed_gripper": Box(0, 1, (2,), binary),
        "max_height": Box(0, 1, (2,), binary),
        "moved": Box(0, 1, (2,), binary),
        "fixed": Box(0, 1, (n, n), binary),
        "reachable": Box(0, 1, (2, n, n), binary),
        "failed": Box(0, 1, (n, n), binary),
        "above_roi": Box(0, 1, (n, n), binary),
    })
