"""amm.Env: one robot among poles as a Gymnasium environment (docs/PYTHON.md).

All the work happens in C++ (amm._amm.EnvCore drives the library's stepping episode,
episode/episode_runner.h); this class adds the Gymnasium interface around it.
"""

import os

import numpy as np

from . import _amm
from . import spaces as _spaces

try:  # pragma: no cover - gymnasium is optional
    import gymnasium as _gym

    _Base = _gym.Env
except ImportError:  # pragma: no cover
    _gym = None
    _Base = object

RENDER_MODES = ("rgb_array",)
OBS_MODES = ("dict", "flat")
LANDMARKS = ("none", "padded", "sequence")
INVALID_ACTIONS = ("noop", "raise")


def _core_property(name, doc=None):
    """A read-only attribute that forwards to the core's attribute ``name``."""
    return property(lambda self: getattr(self._core, name), doc=doc)


def _whole(value, what, lo, hi):
    """An integer argument in [lo, hi] (never a bool or a float): ValueError otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{what}: expected an integer in [{lo}, {hi}], got {value!r}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{what}: expected an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


def _option_index(options, key):
    """options[key] as an int (None when absent): ValueError for a non-integer."""
    value = options.get(key)
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"reset: options['{key}'] must be an integer, got {value!r}")
    if not -(2**63) <= int(value) < 2**63:  # past what the core takes; it names the range otherwise
        raise ValueError(f'reset: options["{key}"] = {int(value)} is out of range')
    return int(value)


def _choice(value, what, allowed):
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{what}: expected one of {allowed}, got {value!r}")
    return value


class Env(_Base):
    """A robot with a 360-ray range finder among pole landmarks; 24 translation actions.

    ``Env(scenario=None, layout=0, split="test", method="lmd_rrt_axis_origin",
    render_mode=None, *, overrides=(), obs_mode="dict", landmarks="none",
    max_landmarks=256, ground=False, invalid_action="noop", render_size=400,
    render_rays=True)``:
    ``scenario`` is a YAML scenario file (None: the built-in quick scenario), ``layout`` a
    layout name or index, ``split`` "train" or "test" (which environments episodes run
    in), ``method`` one of ``amm.methods()``: it sets the ICS mode (hence the action frame
    and the descriptor). ``overrides``: scenario values as ``amm --set`` takes them.
    ``obs_mode="flat"`` gives one float32 vector; ``landmarks`` adds the local map
    ("padded": fixed size, "sequence": variable length, dict mode only); ``ground=True``
    adds the distances to unexplored ground (what NNQL's ``nnql.ground`` reads);
    ``invalid_action="raise"`` makes a non-executable action a ValueError instead of a
    no-op step. docs/PYTHON.md has every convention.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(self, scenario=None, layout=0, split="test", method="lmd_rrt_axis_origin",
                 render_mode=None, *, overrides=(), obs_mode="dict", landmarks="none", max_landmarks=256,
                 ground=False, invalid_action="noop", render_size=400, render_rays=True):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode: expected None or one of {RENDER_MODES}, got {render_mode!r}")
        _choice(obs_mode, "obs_mode", OBS_MODES)
        _choice(landmarks, "landmarks", LANDMARKS)
        _choice(invalid_action, "invalid_action", INVALID_ACTIONS)
        render_size = _whole(render_size, "render_size", 64, 8192)
        max_landmarks = _whole(max_landmarks, "max_landmarks", 1, 100000)
        if not isinstance(ground, (bool, np.bool_)):
            raise ValueError(f"ground: expected True or False, got {ground!r}")
        ground = bool(ground)
        if isinstance(overrides, str):
            overrides = [overrides]
        overrides = list(overrides) if isinstance(overrides, (list, tuple)) else overrides
        if scenario is not None:
            # A path made absolute, so that a copy made elsewhere (pickle) finds the file.
            try:
                path = os.fspath(scenario)
            except TypeError:
                path = None  # the core names the bad argument
            if isinstance(path, (str, bytes)) and "\0" not in os.fsdecode(path):
                scenario = os.path.abspath(os.fsdecode(path))
        self._core = _amm.EnvCore(scenario, layout, split, method, render_mode is not None, overrides,
                                  invalid_action == "raise", landmarks, max_landmarks, obs_mode == "flat", ground)
        # Everything needed to make this environment again (pickle, deepcopy).
        self._kwargs = dict(scenario=scenario, layout=layout, split=split, method=method, render_mode=render_mode,
                            overrides=overrides, obs_mode=obs_mode, landmarks=landmarks,
                            max_landmarks=max_landmarks, ground=ground, invalid_action=invalid_action,
                            render_size=render_size, render_rays=bool(render_rays))
        self._model_path = None
        self.render_mode = render_mode
        self.render_size = render_size
        self.render_rays = bool(render_rays)
        self.split = split
        self.obs_mode = obs_mode
        self.invalid_action = invalid_action
        self._seeded = False
        self._make_spaces()

    # -- the Gymnasium interface ---------------------------------------------------

    def reset(self, *, seed=None, options=None):
        """Starts an episode: ``(obs, info)``. ``seed``: an integer in [0, 2**64).
        ``options={"env": K}`` picks environment K of the split, else it is drawn from
        the seed's stream. The same seed (and the same actions) give the same
        observations, rewards and infos. ``options={"episode": K}`` plays `amm run`'s
        episode K instead (its environment, start pose and noise streams; the seed's
        stream is not touched): in the test split test episode K as `amm run` tests
        this method, in the train split the K-th Q-learning episode of its training."""
        if seed is not None:
            seed = _amm._seed(seed, "reset: seed")
        env = episode = None
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"reset: options must be a dict or None, got {options!r}")
        if options:
            unknown = set(options) - {"env", "episode"}
            if unknown:
                raise ValueError(f"reset: unknown option(s) {sorted(unknown, key=repr)} (known: 'env', 'episode')")
            env = _option_index(options, "env")
            episode = _option_index(options, "episode")
        if _gym is not None:  # pragma: no cover
            super().reset(seed=seed)  # seeds self.np_random from the same seed
        if seed is None and not self._seeded and episode is None:
            # First reset without a seed: a fresh one from the OS, as Gymnasium does.
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
        if seed is not None:
            self._seeded = True
        return self._core.reset(seed, env, episode)

    def step(self, action):
        """One step: ``(obs, reward, terminated, truncated, info)``. ``reward`` is the
        number of poles detected for the first time; ``truncated`` is True after
        ``episode.steps`` steps; ``terminated`` is always False. Every action in
        ``action_space`` is accepted: one that ``info["action_mask"]`` marks 0 is a no-op
        step (the robot stays and observes again, ``info["executable"]`` is False), or a
        ValueError with ``invalid_action="raise"``. A non-integer action is a ValueError."""
        return self._core.step(action)

    def action_masks(self):
        """bool [24]: the actions executable at the next step (sb3-contrib's MaskablePPO
        calls this; the same flags as ``info["action_mask"]``)."""
        return self._core.action_masks()

    def render(self):
        """The current step as an RGB image, uint8 [H, W, 3] (the renderer of `amm render`)."""
        if self.render_mode is None:
            raise ValueError('render: make the environment with render_mode="rgb_array"')
        return self._core.render(self.render_size, self.render_rays)

    def close(self):
        pass

    # -- copies: made again from the scenario ------------------------------------------

    def __getstate__(self):
        return {"kwargs": self._kwargs, "model": self._model_path, "spec": getattr(self, "spec", None)}

    def __setstate__(self, state):
        self.__init__(**state["kwargs"])
        if state["model"] is not None:
            self.attach_model(state["model"])
        if state.get("spec") is not None:
            self.spec = state["spec"]

    # -- amm specifics --------------------------------------------------------------

    def attach_model(self, path):
        """Adds ``obs["rrf"]`` (float32 [K classes]: 1/rank for the top classes, else 0)
        from the place classes of a model file written by ``amm train`` or ``amm run``
        for this scenario, layout and method."""
        self._core.attach_model(path)
        self._model_path = os.path.abspath(os.fspath(path))
        self._make_spaces()

    num_actions = _core_property("n_actions")
    action_translations = _core_property("translations", "float64 [24, 2]: each action's translation (m) in the action frame.")
    max_steps = _core_property("steps", '``episode.steps``: the step after which an episode is truncated.')
    split_size = _core_property("env_count", 'Environments in the split (options={"env": K} takes K in 0..split_size-1).')
    env_index = _core_property("env_index", 'The environment of the current episode (-1 before the first reset).')
    method = _core_property("method")
    layout = _core_property("layout")
    ics = _core_property("ics", 'The ICS mode of the method: "none", "axis" or "axis+origin".')
    state_kind = _core_property("state", 'The method\'s NNQL state: "rrf" (RRF of the LMD) or "code" (the raw LMD).')
    num_classes = _core_property("num_classes", 'Place classes of the attached model (0: no model, no ``obs["rrf"]``).')
    landmarks = _core_property("landmarks", 'How the observation holds the local map: "none", "padded" or "sequence".')
    max_landmarks = _core_property("max_landmarks", 'Rows of the padded landmarks (landmarks="padded").')
    ground = _core_property("ground", 'True when the observation holds ``ground`` (the distances to unexplored ground).')

    @property
    def num_envs(self):
        # Not a batch size: gymnasium and SB3 read num_envs as a vector env's width.
        raise AttributeError("amm.Env has no num_envs (it is one environment); the number of environments "
                             "in the split is split_size")

    def poles(self):
        """float64 [n, 2]: the poles of the current episode's environment (world frame)."""
        return self._core.poles()

    def _make_spaces(self):
        self.action_space, self.observation_space = _spaces.make_spaces(
            self._core.n_actions, self._core.rays, self._core.max_range, self._core.num_classes,
            landmarks=self._core.landmarks, max_landmarks=self._core.max_landmarks, flat=self._core.flat,
            flat_size=self._core.flat_size, ground=self._core.ground)

    def __repr__(self):
        return (f"amm.Env(layout={self.layout!r}, split={self.split!r}, method={self.method!r}, "
                f"obs_mode={self.obs_mode!r}, landmarks={self.landmarks!r}, render_mode={self.render_mode!r})")
