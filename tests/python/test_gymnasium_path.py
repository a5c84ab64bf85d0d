"""amm without gymnasium: the stand-in spaces (docs/PYTHON.md, "Spaces").

The project's venv has gymnasium (tests/python/test_rl.py runs its checker); this
checks, in a child interpreter where `import gymnasium` fails, that amm still imports,
registers nothing, and steps with the stand-in spaces.
"""

import os
import subprocess
import sys
import textwrap

CHECK = textwrap.dedent('''
    import sys
    sys.modules["gymnasium"] = None  # import gymnasium raises ImportError
    import numpy as np
    import amm
    assert not amm.HAVE_GYMNASIUM and amm.register_envs() is False
    env = amm.Env(landmarks="sequence")
    assert type(env).__mro__[1] is object
    obs, info = env.reset(seed=7)
    assert env.observation_space.contains(obs), env.observation_space
    a = env.action_space.sample(mask=info["action_mask"])
    assert info["action_mask"][a] == 1
    obs, reward, terminated, truncated, info = env.step(a)
    assert env.observation_space.contains(obs) and info["executable"]
    flat = amm.Env(obs_mode="flat")
    o, _ = flat.reset(seed=7)
    assert flat.observation_space.contains(o) and o.dtype == np.float32
    print("ok")
''')


def test_without_gymnasium_the_stand_ins_work():
    p = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, env=dict(os.environ), timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "ok"
