"""Observation and action spaces of amm.Env (docs/PYTHON.md, "Spaces").

With gymnasium importable these are gymnasium.spaces objects; without it, the small
stand-ins below, which have the parts of the same interface an agent uses: ``n`` /
``shape`` / ``dtype``, ``sample()``, ``contains()`` (also ``x in space``) and ``seed()``.
"""

import numpy as np

try:  # pragma: no cover - gymnasium is optional
    import gymnasium as _gym
except ImportError:  # pragma: no cover
    _gym = None

HAVE_GYMNASIUM = _gym is not None


class Space:
    """Base of the stand-ins: a NumPy Generator per space, reseedable."""

    def __init__(self, shape=None, dtype=None, seed=None):
        self.shape = shape
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._rng

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """Integers 0..n-1. ``sample(mask)`` draws among the entries where mask is true."""

    def __init__(self, n, seed=None):
        super().__init__((), np.int64, seed)
        self.n = int(n)

    def sample(self, mask=None):
        if mask is None:
            return int(self._rng.integers(self.n))
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n,):
            raise ValueError(f"mask: expected shape ({self.n},), got {mask.shape}")
        allowed = np.flatnonzero(mask)
        if allowed.size == 0:
            return 0
        return int(allowed[self._rng.integers(allowed.size)])

    def contains(self, x):
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, (int, np.integer)):
            return 0 <= int(x) < self.n
        if isinstance(x, np.ndarray) and x.shape == () and np.issubdtype(x.dtype, np.integer):
            return 0 <= int(x) < self.n
        return False

    def __repr__(self):
        return f"Discrete({self.n})"


class Box(Space):
    """Arrays of a fixed shape and dtype with entries in [low, high]."""

    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        super().__init__(tuple(shape), dtype, seed)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1e3).astype(np.float64)
        high = np.where(np.isfinite(self.high), self.high, 1e3).astype(np.float64)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class MultiBinary(Space):
    """0/1 arrays of length n (uint8)."""

    def __init__(self, n, seed=None):
        super().__init__((int(n),), np.int8, seed)
        self.n = int(n)

    def sample(self):
        return self._rng.integers(0, 2, size=self.n, dtype=np.int8)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and np.issubdtype(x.dtype, np.integer) and bool(np.all((x == 0) | (x == 1)))

    def __repr__(self):
        return f"MultiBinary({self.n})"


class Points(Space):
    """A variable number of 2-D points: float64 arrays of shape [n, 2], any n >= 0."""

    def __init__(self, max_points=64, seed=None):
        super().__init__((None, 2), np.float64, seed)
        self.max_points = max_points

    def sample(self):
        n = int(self._rng.integers(self.max_points + 1))
        return self._rng.uniform(-100, 100, size=(n, 2))

    def contains(self, x):
        x = np.asarray(x)
        return x.ndim == 2 and x.shape[1] == 2 and np.can_cast(x.dtype, np.float64) and bool(np.all(np.isfinite(x)))

    def __repr__(self):
        return "Points(n x 2, float64)"


class Dict(Space):
    """A dict of named spaces; ``sample()`` samples each, ``contains()`` checks each key."""

    def __init__(self, spaces, seed=None):
        super().__init__(None, None, seed)
        self.spaces = dict(spaces)

    def seed(self, seed=None):
        seeds = np.random.SeedSequence(seed).spawn(len(self.spaces))
        for space, s in zip(self.spaces.values(), seeds):
            space.seed(int(s.generate_state(1)[0]))
        return [seed]

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return (isinstance(x, dict) and set(x) == set(self.spaces)
                and all(self.spaces[k].contains(v) for k, v in x.items()))

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {v!r}" for k, v in self.spaces.items()) + ")"


# The `ground` observation's bound: a distance not found within it reads as it
# (learning/ground_feature.h, kGroundSearch).
GROUND_SEARCH = 200.0


def flat_bounds(rays, max_range, num_classes, landmarks, max_landmarks, ground=False):
    """low, high (float32) of the flat observation: ranges, lmd_bits, rrf, ground (4, with
    ground=True), then with landmarks="padded" the landmarks row by row (x, y) and their
    count."""
    g = 4 if ground else 0
    low = [np.zeros(rays), np.zeros(64), np.zeros(num_classes), np.zeros(g)]
    high = [np.full(rays, max_range), np.ones(64), np.ones(num_classes), np.full(g, GROUND_SEARCH)]
    if landmarks == "padded":
        low += [np.full(2 * max_landmarks, -np.inf), np.zeros(1)]
        high += [np.full(2 * max_landmarks, np.inf), np.full(1, max_landmarks)]
    return np.concatenate(low).astype(np.float32), np.concatenate(high).astype(np.float32)


def make_spaces(n_actions, rays, max_range, num_classes, *, landmarks="none", max_landmarks=256, flat=False,
                flat_size=None, ground=False):
    """The (action_space, observation_space) of an Env: gymnasium's when available."""
    g = _gym.spaces if HAVE_GYMNASIUM else None
    if flat:
        low, high = flat_bounds(rays, max_range, num_classes, landmarks, max_landmarks, ground)
        assert flat_size is None or low.shape == (flat_size,), (low.shape, flat_size)
        if g is not None:  # pragma: no cover - not installed on every machine
            return g.Discrete(n_actions), g.Box(low, high, dtype=np.float32)
        return Discrete(n_actions), Box(low, high, low.shape, np.float32)
    if g is not None:  # pragma: no cover - not installed on every machine
        obs = {
            "ranges": g.Box(0.0, max_range, shape=(rays,), dtype=np.float32),
            "lmd_bits": g.MultiBinary(64),
        }
        if num_classes:
            obs["rrf"] = g.Box(0.0, 1.0, shape=(num_classes,), dtype=np.float32)
        if ground:
            obs["ground"] = g.Box(0.0, GROUND_SEARCH, shape=(4,), dtype=np.float32)
        if landmarks == "padded":
            obs["landmarks"] = g.Box(-np.inf, np.inf, shape=(max_landmarks, 2), dtype=np.float64)
            obs["landmark_count"] = g.Box(0, max_landmarks, shape=(1,), dtype=np.int64)
        elif landmarks == "sequence":
            point = g.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
            obs["landmarks"] = g.Sequence(point, stack=True)
        return g.Discrete(n_actions), g.Dict(obs)
    obs = {"ranges": Box(0.0, max_range, (rays,), np.float32), "lmd_bits": MultiBinary(64)}
    if num_classes:
        obs["rrf"] = Box(0.0, 1.0, (num_classes,), np.float32)
    if ground:
        obs["ground"] = Box(0.0, GROUND_SEARCH, (4,), np.float32)
    if landmarks == "padded":
        obs["landmarks"] = Box(-np.inf, np.inf, (max_landmarks, 2), np.float64)
        obs["landmark_count"] = Box(0, max_landmarks, (1,), np.int64)
    elif landmarks == "sequence":
        obs["landmarks"] = Points()
    return Discrete(n_actions), Dict(obs)
