"""amm: Active Map-Matching from Python (docs/PYTHON.md).

- ``amm.Env``: a Gymnasium-style environment (a gymnasium.Env when gymnasium is installed).
- ``amm.poles``, ``amm.scan``, ``amm.localize``: the `amm poles`, `amm scan` and
  `amm localize` subcommands as functions returning NumPy arrays.
- ``amm.methods()``, ``amm.layouts(scenario)``: the names the Env accepts.

Errors of bad input raise ValueError with the library's message.
"""

from ._amm import LOCALIZE_CLI_SEED, layouts, localize, methods, poles, scan
from .env import Env
from .spaces import HAVE_GYMNASIUM

__all__ = ["Env", "poles", "scan", "localize", "methods", "layouts", "LOCALIZE_CLI_SEED", "HAVE_GYMNASIUM"]
