"""The library's planners as Python policies (docs/PYTHON.md, "Policies").

Each function returns a callable ``policy(obs, info) -> action`` bound to one
environment: it plans with the C++ planner on that environment's current step (the same
planner `amm run` tests), so ``obs`` and ``info`` must be the ones the environment just
returned (their step is checked). Each policy draws from its own generator (``seed``);
the environment's stream is not touched, so an episode is reproducible from the
environment's seed and the policy's seed.

- ``forward(env)``: the reference policy `forward` (+20 m along the action frame's x-axis,
  else the closest executable translation).
- ``greedy_oracle(env, seed=None)``: the reference policy with the true map: the action
  whose noise-free scan sees the most poles not yet detected.
- ``random(env, seed=None)``: uniform over the executable actions.
- ``nnql(env, model)``: the greedy NNQL planner of a model file written by `amm train` /
  `amm run` for the environment's scenario, layout and method.
"""

import numpy as np

from . import _amm


def _unwrapped(env):
    # A Gymnasium wrapper (or the Env under Gymnasium) has .unwrapped; the Env without
    # Gymnasium installed is itself the environment.
    inner = getattr(env, "unwrapped", env)
    if getattr(inner, "_core", None) is None:
        raise ValueError(f"policy: expected an amm.Env (or a wrapper of one), got {env!r}")
    return inner


def _seed(seed):
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
    return _amm._seed(seed, "seed")


class Policy:
    """``policy(obs, info) -> int``: the planner's action at the environment's current step."""

    def __init__(self, env, kind, seed=0, model=None):
        self.env = _unwrapped(env)
        self._core = _amm.PolicyCore(self.env._core, kind, _seed(seed), model)
        self.name = kind

    def __call__(self, obs=None, info=None):
        core = self.env._core
        if info is not None:
            step = info.get("step") if isinstance(info, dict) else None
            if step is not None and int(step) != core.t:
                raise ValueError(f"policy {self.name}: info is of step {int(step)}, the environment is at step "
                                 f"{core.t} (a policy plans on its own environment's current step)")
        return self._core.choose(core)

    def __repr__(self):
        return f"amm.policies.{self.name}({self.env!r})"


def forward(env):
    return Policy(env, "forward")


def greedy_oracle(env, seed=None):
    return Policy(env, "greedy_oracle", _seed(seed))


def random(env, seed=None):
    return Policy(env, "random", _seed(seed))


def nnql(env, model):
    return Policy(env, "nnql", 0, model)


__all__ = ["Policy", "forward", "greedy_oracle", "random", "nnql"]
