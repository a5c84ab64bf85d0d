"""amm.Env: one robot among poles as a Gymnasium-style environment (docs/PYTHON.md).

All the work happens in C++ (amm._amm.EnvCore drives the library's stepping episode,
episode/episode_runner.h); this class adds the Gymnasium interface around it.
"""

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


def _core_property(name, doc=None):
    """A read-only attribute that forwards to the core's attribute ``name``."""
    return property(lambda self: getattr(self._core, name), doc=doc)


class Env(_Base):
    """A robot with a 360-ray range finder among pole landmarks; 24 translation actions.

    ``Env(scenario=None, layout=0, split="test", method="lmd_rrt_axis_origin",
    render_mode=None)``: ``scenario`` is a YAML scenario file (None: the built-in quick
    scenario), ``layout`` a layout name or index, ``split`` "train" or "test" (which
    environments episodes run in), ``method`` one of ``amm.methods()``: it sets the ICS
    mode (hence the action frame and the descriptor) and the observation's state kind.
    ``overrides``: scenario values as ``amm --set`` takes them, e.g.
    ``["domain_shift.train_environments=20"]``.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(self, scenario=None, layout=0, split="test", method="lmd_rrt_axis_origin",
                 render_mode=None, *, overrides=(), render_size=400, render_rays=True):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode: expected None or one of {RENDER_MODES}, got {render_mode!r}")
        if isinstance(overrides, str):
            overrides = [overrides]
        self._core = _amm.EnvCore(scenario, layout, split, method, render_mode is not None, list(overrides))
        self.render_mode = render_mode
        if not 64 <= int(render_size) <= 8192:
            raise ValueError(f"render_size: expected 64..8192 pixels, got {render_size!r}")
        self.render_size = int(render_size)
        self.render_rays = bool(render_rays)
        self.split = split
        self._seeded = False
        self._make_spaces()

    # -- the Gymnasium interface ---------------------------------------------------

    def reset(self, *, seed=None, options=None):
        """Starts an episode: ``(obs, info)``. ``options={"env": K}`` picks environment K
        of the split, else it is drawn from the seed's stream. The same seed (and the same
        actions) give the same observations, rewards and infos."""
        if _gym is not None:  # pragma: no cover
            super().reset(seed=seed)
        env = None
        if options:
            unknown = set(options) - {"env"}
            if unknown:
                raise ValueError(f"reset: unknown option(s) {sorted(unknown)} (known: 'env')")
            env = options.get("env")
            if env is not None:
                if isinstance(env, (bool, np.bool_)) or not isinstance(env, (int, np.integer)):
                    raise ValueError(f"reset: options['env'] must be an integer, got {env!r}")
                env = int(env)
        if seed is None and not self._seeded:
            # First reset without a seed: a fresh one from the OS, as Gymnasium does.
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
        if seed is not None:
            if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"reset: seed must be a non-negative integer, got {seed!r}")
            seed = int(seed) & 0xFFFFFFFFFFFFFFFF
            self._seeded = True
        return self._core.reset(seed, env)

    def step(self, action):
        """One step: ``(obs, reward, terminated, truncated, info)``. ``reward`` is the
        number of poles detected for the first time; ``truncated`` is True after
        ``episode.steps`` steps; ``terminated`` is always False. A non-executable or
        out-of-range action raises ValueError (see ``info["action_mask"]``); when no
        action is executable any in-range action keeps the robot where it is."""
        return self._core.step(action)

    def render(self):
        """The current step as an RGB image, uint8 [H, W, 3] (the renderer of `amm render`)."""
        if self.render_mode is None:
            raise ValueError('render: make the environment with render_mode="rgb_array"')
        return self._core.render(self.render_size, self.render_rays)

    def close(self):
        pass

    # -- amm specifics --------------------------------------------------------------

    def attach_model(self, path):
        """Adds ``obs["rrf"]`` (float32 [K classes]: 1/rank for the top classes, else 0)
        from the place classes of a model file written by ``amm train`` or ``amm run``
        for this scenario, layout and method."""
        self._core.attach_model(str(path))
        self._make_spaces()

    num_actions = _core_property("n_actions")
    action_translations = _core_property("translations", "float64 [24, 2]: each action's translation (m) in the action frame.")
    max_steps = _core_property("steps", '``episode.steps``: the step after which an episode is truncated.')
    num_envs = _core_property("env_count", 'Environments in the split (options={"env": K} takes K in 0..num_envs-1).')
    env_index = _core_property("env_index", 'The environment of the current episode (-1 before the first reset).')
    method = _core_property("method")
    layout = _core_property("layout")
    ics = _core_property("ics", 'The ICS mode of the method: "none", "axis" or "axis+origin".')
    state_kind = _core_property("state", 'The method\'s NNQL state: "rrf" (RRF of the LMD) or "code" (the raw LMD).')
    num_classes = _core_property("num_classes", 'Place classes of the attached model (0: no model, no ``obs["rrf"]``).')

    def poles(self):
        """float64 [n, 2]: the poles of the current episode's environment (world frame)."""
        return self._core.poles()

    def _make_spaces(self):
        self.action_space, self.observation_space = _spaces.make_spaces(
            self._core.n_actions, self._core.rays, self._core.max_range, self._core.num_classes)

    def __repr__(self):
        return (f"amm.Env(layout={self.layout!r}, split={self.split!r}, method={self.method!r}, "
                f"render_mode={self.render_mode!r})")
