"""The gymnasium branch of amm.Env, against a stand-in `gymnasium` package.

gymnasium is optional (this machine's Debian has no package for it), so this checks the
wiring with a minimal fake of its interface in a child interpreter: Env subclasses
gymnasium.Env, reset() calls gymnasium's reset(seed=...) first, and the spaces are built
from gymnasium.spaces with the documented arguments. With the real gymnasium installed,
test_real_gymnasium checks the real spaces too.
"""

import importlib.util
import os
import subprocess
import sys
import textwrap

import pytest

FAKE = textwrap.dedent('''
    class Env:
        def reset(self, *, seed=None, options=None):
            self.gym_reset_seed = seed

    class _Space:
        def __init__(self, *args, **kwargs):
            self.args, self.kwargs = args, kwargs

    class spaces:
        class Discrete(_Space): pass
        class Box(_Space): pass
        class MultiBinary(_Space): pass
        class Sequence(_Space): pass
        class Dict(_Space): pass
''')

CHECK = textwrap.dedent('''
    import gymnasium, amm
    assert amm.HAVE_GYMNASIUM
    env = amm.Env()
    assert isinstance(env, gymnasium.Env)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.args == (24,)
    obs_space = env.observation_space
    assert isinstance(obs_space, gymnasium.spaces.Dict)
    parts = obs_space.args[0]
    assert sorted(parts) == ["landmarks", "lmd_bits", "ranges"], parts
    assert parts["ranges"].kwargs["shape"] == (360,)
    assert parts["landmarks"].kwargs == {"stack": True}
    obs, info = env.reset(seed=7)
    assert env.gym_reset_seed == 7
    print("ok")
''')


def test_gymnasium_branch_with_a_stand_in(tmp_path):
    pkg = tmp_path / "gymnasium"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(FAKE)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])
    p = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "ok"


@pytest.mark.skipif(importlib.util.find_spec("gymnasium") is None, reason="gymnasium is not installed")
def test_real_gymnasium():  # pragma: no cover - not installed here
    # (gymnasium's check_env steps unmasked random actions, which amm.Env refuses when
    # they are not executable, so the checks are spelled out.)
    import gymnasium
    import numpy as np

    import amm

    env = amm.Env()
    assert isinstance(env, gymnasium.Env)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    a = env.action_space.sample(mask=info["action_mask"].astype(np.int8))
    obs, reward, terminated, truncated, info = env.step(a)
    assert env.observation_space.contains(obs)
    assert env.np_random is not None
