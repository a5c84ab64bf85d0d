"""Fuzzes the Python module's argument conversion (docs/RELIABILITY.md, "Fuzzing").

Run with scripts/fuzz.sh python [SECONDS]: it builds the module with clang's
-fsanitize=fuzzer-no-link (build-pyfuzz/), so libFuzzer (through atheris) is guided by the
C++ conversion code's branches as well as by this file's Python.

Each input picks one public entry point (amm.poles, scan, localize, layouts, t_interval,
paired_bootstrap, replicate_bootstrap, amm.Env and its reset/step/action_masks/render,
the policies) and builds its arguments from the input: None, bools, integers (small,
negative, past 2**64), floats (nan, inf, -0.0, 1e308, non-integral), strings (with NUL
bytes, valid names and overrides), bytes, os.PathLike objects, lists, tuples, dicts,
NumPy scalars and arrays of every common dtype and of 0-3 dimensions.

The contract checked (docs/PYTHON.md): bad input raises ValueError, nothing else; good
input returns what the documentation says (finite arrays of the stated shape and dtype,
observations inside the observation space, finite rewards). Any other exception, or a
crash of the C++ code, is a finding.
"""

import math
import os
import sys

import atheris

with atheris.instrument_imports():
    import numpy as np

    import amm
    from amm import policies

# Names and texts that reach the deeper checks (the fuzzer mutates around them).
NAMES = ["circular", "road", "rectangular", "test:3", "train:0", "test:-1", "test:99999", "lmd_rrt_axis_origin",
         "lmd_rrt_none", "forward", "random", "nnql", "greedy_oracle", "dict", "flat", "padded", "sequence", "none",
         "noop", "raise", "rgb_array", "test", "train", "", "\0", "x\0y"]
OVERRIDES = ["seed=3", "episode.steps=5", "episode.steps=0", "episode.steps=-1", "domain_shift.test_environments=2",
             "layouts=[{type: circular, name: c, radius: 30, poles: 20}]", "sensor.rays=8", "sensor.range=1e9",
             "seed=18446744073709551616", "episode.steps=1e300", "bogus=1", "=", "seed", "episode.steps=[1]"]
DTYPES = [np.float64, np.float32, np.int64, np.int32, np.int8, np.uint64, np.uint8, np.bool_, np.complex128, object]
SPECIAL_FLOATS = [0.0, -0.0, 1.0, 7.7, -7.7, 0.5, 1e308, -1e308, 5e-324, 1e5, 1e5 + 1, 9.9e6, math.nan, math.inf,
                  -math.inf]
SPECIAL_INTS = [0, 1, -1, 2, 3, 23, 24, 255, 256, 1000, 1001, 2**31, 2**32, 2**63 - 1, 2**63, 2**64 - 1, 2**64,
                -(2**63), 10**20]


class Path:
    """An os.PathLike whose fspath is a fuzzed value (which may itself be wrong)."""

    def __init__(self, value):
        self.value = value

    def __fspath__(self):
        return self.value


def a_float(fdp):
    if fdp.ConsumeBool():
        return SPECIAL_FLOATS[fdp.ConsumeIntInRange(0, len(SPECIAL_FLOATS) - 1)]
    return fdp.ConsumeRegularFloat()


def an_int(fdp):
    if fdp.ConsumeBool():
        return SPECIAL_INTS[fdp.ConsumeIntInRange(0, len(SPECIAL_INTS) - 1)] * (-1 if fdp.ConsumeBool() else 1)
    return fdp.ConsumeIntInRange(-50, 50)


def a_str(fdp):
    kind = fdp.ConsumeIntInRange(0, 3)
    if kind == 0:
        return NAMES[fdp.ConsumeIntInRange(0, len(NAMES) - 1)]
    if kind == 1:
        return OVERRIDES[fdp.ConsumeIntInRange(0, len(OVERRIDES) - 1)]
    return fdp.ConsumeUnicodeNoSurrogates(fdp.ConsumeIntInRange(0, 40))


def an_array(fdp):
    dtype = DTYPES[fdp.ConsumeIntInRange(0, len(DTYPES) - 1)]
    ndim = fdp.ConsumeIntInRange(0, 3)
    shape = tuple(fdp.ConsumeIntInRange(0, 6) for _ in range(ndim))
    n = int(np.prod(shape)) if shape else 1
    values = [a_float(fdp) if fdp.ConsumeBool() else an_int(fdp) for _ in range(n)]
    try:
        flat = np.array(values, dtype=object).astype(dtype) if dtype is not object else np.array(values, dtype=object)
    except (OverflowError, ValueError, TypeError):
        flat = np.zeros(n, dtype=dtype if dtype is not object else np.float64)
    a = flat.reshape(shape)
    if fdp.ConsumeBool() and a.ndim >= 2:
        a = a.T  # not C-contiguous
    return a


def a_value(fdp, depth=0):
    kind = fdp.ConsumeIntInRange(0, 13 if depth < 2 else 9)
    if kind == 0:
        return None
    if kind == 1:
        return fdp.ConsumeBool()
    if kind == 2:
        return an_int(fdp)
    if kind == 3:
        return a_float(fdp)
    if kind == 4:
        return a_str(fdp)
    if kind == 5:
        return fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 12))
    if kind == 6:
        return np.int64(fdp.ConsumeIntInRange(-30, 30)) if fdp.ConsumeBool() else np.float32(a_float(fdp))
    if kind == 7:
        return np.bool_(fdp.ConsumeBool())
    if kind == 8:
        return an_array(fdp)
    if kind == 9:
        return Path(a_str(fdp) if fdp.ConsumeBool() else an_int(fdp))
    items = [a_value(fdp, depth + 1) for _ in range(fdp.ConsumeIntInRange(0, 4))]
    if kind == 10:
        return items
    if kind == 11:
        return tuple(items)
    if kind == 12:
        return {a_str(fdp): v for v in items}
    return [[a_float(fdp), a_float(fdp)] for _ in range(fdp.ConsumeIntInRange(0, 8))]  # an xy list


def a_points(fdp):
    """An [n, 2] array most of the time (to get past the shape checks), else anything."""
    if fdp.ConsumeIntInRange(0, 3) == 0:
        return a_value(fdp)
    n = fdp.ConsumeIntInRange(0, 40)
    scale = [1.0, 50.0, 1e5, 1e6][fdp.ConsumeIntInRange(0, 3)]
    a = np.array([[fdp.ConsumeFloatInRange(-scale, scale) for _ in range(2)] for _ in range(n)], dtype=np.float64)
    if n and fdp.ConsumeIntInRange(0, 7) == 0:
        a[fdp.ConsumeIntInRange(0, n - 1), fdp.ConsumeIntInRange(0, 1)] = a_float(fdp)
    return a.reshape(n, 2)


def maybe(fdp, good):
    """`good` most of the time, else a fuzzed value."""
    return good if fdp.ConsumeIntInRange(0, 2) else a_value(fdp)


def overrides(fdp):
    if fdp.ConsumeIntInRange(0, 3) == 0:
        return a_value(fdp)
    return [a_str(fdp) for _ in range(fdp.ConsumeIntInRange(0, 3))]


def check_points(a, what):
    assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 2 and a.shape[1] == 2, (what, a)
    assert np.isfinite(a).all(), (what, a)


ENV = None  # one environment made once, for the reset/step inputs (constructing one per input is slow)


def base_env():
    global ENV
    if ENV is None:
        ENV = amm.Env(overrides=["episode.steps=20", "domain_shift.test_environments=3",
                                 "domain_shift.train_environments=3"], render_mode="rgb_array")
        ENV.reset(seed=0)
    return ENV


def check_step(env, result):
    obs, reward, terminated, truncated, info = result
    assert env.observation_space.contains(obs), ("observation outside the space", obs)
    assert isinstance(reward, float) and math.isfinite(reward), reward
    assert isinstance(terminated, bool) and isinstance(truncated, bool), (terminated, truncated)
    assert isinstance(info, dict), info


def run_env(fdp):
    env = base_env()
    for _ in range(fdp.ConsumeIntInRange(1, 6)):
        op = fdp.ConsumeIntInRange(0, 5)
        if op == 0:
            options = maybe(fdp, {"env": maybe(fdp, an_int(fdp))} if fdp.ConsumeBool() else
                            {"episode": maybe(fdp, an_int(fdp))})
            obs, info = env.reset(seed=maybe(fdp, an_int(fdp)), options=options)
            assert env.observation_space.contains(obs), obs
        elif op in (1, 2):
            result = env.step(maybe(fdp, fdp.ConsumeIntInRange(-2, 25)))
            check_step(env, result)
            if result[2] or result[3]:
                env.reset(seed=0)
        elif op == 3:
            m = env.action_masks()
            assert m.dtype == np.bool_ and m.shape == (24,), m  # bool (sb3-contrib); info["action_mask"] is int8
        elif op == 4:
            frame = env.render()
            assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8, frame.shape
        else:
            kind = fdp.ConsumeIntInRange(0, 2)
            policy = [policies.forward, policies.greedy_oracle, policies.random][kind]
            p = policy(env) if kind == 0 else policy(env, seed=maybe(fdp, an_int(fdp)))
            a = p(None, maybe(fdp, None))
            assert isinstance(a, (int, np.integer)) and 0 <= int(a) < 24, a


def make_env(fdp):
    kwargs = {}
    for key, good in [("layout", 0), ("split", "test"), ("method", "lmd_rrt_axis_origin"), ("obs_mode", "dict"),
                      ("landmarks", "none"), ("max_landmarks", 16), ("invalid_action", "noop"),
                      ("render_size", 64), ("render_rays", True)]:
        if fdp.ConsumeIntInRange(0, 3) == 0:
            kwargs[key] = a_value(fdp) if fdp.ConsumeBool() else a_str(fdp)
        else:
            kwargs[key] = good
    ov = overrides(fdp)
    base = ["episode.steps=5", "domain_shift.test_environments=2", "domain_shift.train_environments=2"]
    if isinstance(ov, list):
        ov = base + ov
    scenario = None if fdp.ConsumeIntInRange(0, 3) else a_value(fdp)
    env = amm.Env(scenario, overrides=ov, **kwargs)
    obs, _ = env.reset(seed=maybe(fdp, 0))
    assert env.observation_space.contains(obs), obs
    check_step(env, env.step(maybe(fdp, fdp.ConsumeIntInRange(0, 23))))


def one_input(data):
    fdp = atheris.FuzzedDataProvider(data)
    target = fdp.ConsumeIntInRange(0, 8)
    try:
        if target == 0:
            check_points(amm.poles(maybe(fdp, None), env=maybe(fdp, "test:1"), layout=maybe(fdp, 0),
                                   overrides=overrides(fdp)), "poles")
        elif target == 1:
            pose = maybe(fdp, [a_float(fdp), a_float(fdp), a_float(fdp)])
            r = amm.scan(maybe(fdp, None), maybe(fdp, "test:1"), pose, layout=maybe(fdp, 0), overrides=overrides(fdp))
            assert isinstance(r, dict), r
        elif target == 2:
            r = amm.localize(a_points(fdp), a_points(fdp), maybe(fdp, fdp.ConsumeIntInRange(0, 6)),
                             maybe(fdp, amm.LOCALIZE_CLI_SEED))
            assert isinstance(r, np.ndarray) and np.isfinite(r).all(), r
        elif target == 3:
            r = amm.layouts(maybe(fdp, None), overrides=overrides(fdp))
            assert all(isinstance(x, str) for x in r), r
        elif target == 4:
            values = maybe(fdp, [a_float(fdp) for _ in range(fdp.ConsumeIntInRange(0, 6))])
            r = amm.t_interval(values)
            assert isinstance(r, tuple), r
        elif target in (5, 6):
            rows = fdp.ConsumeIntInRange(0, 4)
            cols = fdp.ConsumeIntInRange(0, 5)
            values = maybe(fdp, [[fdp.ConsumeFloatInRange(-100, 100) for _ in range(cols)] for _ in range(rows)])
            f = amm.paired_bootstrap if target == 5 else amm.replicate_bootstrap
            r = f(values, maybe(fdp, fdp.ConsumeIntInRange(0, 50)), maybe(fdp, 1), maybe(fdp, 2))
            assert r is not None
        elif target == 7:
            run_env(fdp)
        else:
            make_env(fdp)
    except ValueError:
        pass  # the documented error of bad input


def main():
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
