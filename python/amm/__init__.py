"""amm: Active Map-Matching from Python (docs/PYTHON.md).

- ``amm.Env``: a Gymnasium environment (a gymnasium.Env when gymnasium is installed),
  registered as ``amm/Circular-v0``, ``amm/Road-v0`` and ``amm/Rectangular-v0``.
- ``amm.policies``: the library's planners (forward, greedy_oracle, random, a trained
  NNQL model) as callables ``policy(obs, info) -> action``.
- ``amm.poles``, ``amm.scan``, ``amm.localize``: the `amm poles`, `amm scan` and
  `amm localize` subcommands as functions returning NumPy arrays.
- ``amm.methods()``, ``amm.layouts(scenario)``: the names the Env accepts.
- ``amm.replicate_bootstrap``, ``amm.paired_bootstrap``: the statistics of `amm run`'s
  curves and comparisons (core/statistics.h), for results computed outside it;
  ``amm.t_interval``: a Student t interval (what the curves used before).

Errors of bad input raise ValueError with the library's message.
"""

from ._amm import (LOCALIZE_CLI_SEED, layouts, localize, methods, paired_bootstrap, poles, replicate_bootstrap, scan,
                   t_interval)
from . import policies
from .env import Env
from .registration import IDS, register_envs
from .spaces import HAVE_GYMNASIUM

register_envs()

__all__ = ["Env", "policies", "poles", "scan", "localize", "methods", "layouts", "LOCALIZE_CLI_SEED",
           "HAVE_GYMNASIUM", "IDS", "t_interval", "paired_bootstrap", "replicate_bootstrap"]
