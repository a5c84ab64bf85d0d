"""amm.Env as RL libraries take it (issue #24): gymnasium's own checker, its IDs, vector
envs, wrappers, copies, masks, the built-in policies and a MaskablePPO run (CPU).

These need the project's venv (scripts/setup.sh): gymnasium, stable-baselines3,
sb3-contrib and torch. Where they are missing the tests skip, unless AMM_REQUIRE_RL=1
(scripts/test.sh and CI set it), where a missing package fails them.
"""

import copy
import os
import pickle
import warnings

import numpy as np
import pytest

import amm
from conftest import QUICK, SOURCE_DIR, run_cli


def need(module):
    if os.environ.get("AMM_REQUIRE_RL") == "1":
        return __import__(module)
    return pytest.importorskip(module)


gym = need("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

WRAPPER_WARNING = "is different from the unwrapped version"


def checked(env):
    """check_env(env); returns the messages of the warnings it gave."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    return [str(w.message) for w in caught]


@pytest.mark.parametrize("env_id", sorted(amm.IDS))
def test_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id)
    # The one warning check_env gives a gym.make environment is about the wrappers
    # gym.make adds (OrderEnforcing, PassiveEnvChecker); on the environment itself: none.
    messages = checked(env)
    assert len(messages) == 1 and WRAPPER_WARNING in messages[0], messages
    assert checked(env.unwrapped) == []


@pytest.mark.parametrize("kwargs", [{"obs_mode": "flat"}, {"render_mode": "rgb_array"}, {"landmarks": "sequence"}])
def test_check_env_passes_in_every_mode(kwargs):
    assert checked(gym.make("amm/Road-v0", **kwargs).unwrapped) == []


def test_check_env_with_padded_landmarks_warns_only_about_their_unbounded_box():
    # Landmarks are odometry-frame coordinates: the Box has no finite bound (docs/PYTHON.md).
    messages = checked(gym.make("amm/Road-v0", landmarks="padded").unwrapped)
    assert messages and all("infinity" in m for m in messages), messages


def test_ids_spec_unwrapped_and_np_random():
    env = gym.make("amm/Rectangular-v0", overrides=["episode.steps=7"])
    assert env.spec.id == "amm/Rectangular-v0" and env.unwrapped.spec.id == "amm/Rectangular-v0"
    assert isinstance(env.unwrapped, amm.Env) and env.unwrapped.layout == "rectangular"
    assert env.unwrapped.max_steps == 7
    env.reset(seed=5)
    first = env.unwrapped.np_random.integers(1 << 30)
    env.reset(seed=5)
    assert env.unwrapped.np_random.integers(1 << 30) == first, "np_random is seeded by reset(seed)"
    # scenario= takes any file; the ID picks the layout.
    road = gym.make("amm/Road-v0", scenario=SOURCE_DIR / "scenarios" / "fig5_road.yaml")
    assert road.unwrapped.layout == "road" and road.unwrapped.split_size == 100
    with pytest.raises(ValueError, match="no layout 'road'"):
        gym.make("amm/Road-v0", scenario=SOURCE_DIR / "scenarios" / "fig5_circular.yaml")


def test_action_space_sample_with_the_info_mask():
    env = gym.make("amm/Circular-v0")
    _, info = env.reset(seed=4)
    env.action_space.seed(1)
    for _ in range(30):
        a = env.action_space.sample(mask=info["action_mask"])  # int8, as gymnasium wants it
        assert info["action_mask"][a] == 1
        _, _, _, _, info = env.step(a)
        assert info["executable"]


def test_flatten_observation_and_flat_mode_agree():
    dict_env = gym.wrappers.FlattenObservation(gym.make("amm/Road-v0"))
    flat_env = gym.make("amm/Road-v0", obs_mode="flat")
    a, _ = dict_env.reset(seed=9)
    b, _ = flat_env.reset(seed=9)
    assert isinstance(a, np.ndarray) and a.shape == (424,) and b.shape == (424,) and b.dtype == np.float32
    assert flat_env.observation_space.shape == (424,) and flat_env.observation_space.contains(b)
    # gymnasium flattens the Dict in key order (lmd_bits, ranges); the flat mode is
    # ranges, lmd_bits (docs/PYTHON.md): the same numbers.
    np.testing.assert_array_equal(np.concatenate([a[64:], a[:64]]), b)
    padded = gym.make("amm/Road-v0", obs_mode="flat", landmarks="padded", max_landmarks=30)
    c, info = padded.reset(seed=9)
    assert c.shape == (360 + 64 + 60 + 1,) and c[-1] == min(30, info["landmarks"])


def test_ground_observation():
    """ground=True: the distances to unexplored ground of learning/ground_feature.h."""
    env_id = "amm/Road-v0"
    env = gym.make(env_id, ground=True)
    assert not checked(env.unwrapped), "check_env passes with the ground observation"
    assert env.unwrapped.ground and not gym.make(env_id).unwrapped.ground
    obs, info = env.reset(seed=5)
    g = obs["ground"]
    assert g.dtype == np.float32 and g.shape == (4,) and env.observation_space.contains(obs)
    # At the start the map is one scan (range 10 m): unknown ground is near every way.
    assert (g > 0).all() and (g <= 12).all(), g
    seen_far, apart = False, False
    for _ in range(40):
        a = int(np.flatnonzero(info["action_mask"])[0])
        obs, _, _, truncated, info = env.step(a)
        g = obs["ground"]
        assert ((g >= 0) & (g <= amm.spaces.GROUND_SEARCH)).all(), g
        # Samples every quarter cell (kGroundCell / 4 = 0.25 m), or the bound when none.
        assert ((np.round(g * 4) == g * 4) | (g == amm.spaces.GROUND_SEARCH)).all(), g
        seen_far = seen_far or g.max() > 12
        apart = apart or not np.array_equal(g[:2], g[2:])
        if truncated:
            break
    assert seen_far, "walking along the road leaves known ground behind"
    assert apart, "the axis+origin frame's axis is not always the heading"
    # Without an ICS the action frame is the robot's own frame: its axis is the heading.
    none = amm.Env(layout="road", method="lmd_rrt_none", ground=True)
    obs, info = none.reset(seed=5)
    for _ in range(20):
        np.testing.assert_array_equal(obs["ground"][:2], obs["ground"][2:])
        obs, _, _, _, info = none.step(int(np.flatnonzero(info["action_mask"])[-1]))
    # The flat vector holds it after the RRF, before the landmarks.
    d = amm.Env(layout="road", ground=True, landmarks="padded", max_landmarks=30)
    f = amm.Env(layout="road", ground=True, landmarks="padded", max_landmarks=30, obs_mode="flat")
    a, _ = d.reset(seed=9)
    b, _ = f.reset(seed=9)
    assert b.shape == (360 + 64 + 4 + 60 + 1,) and f.observation_space.contains(b)
    np.testing.assert_array_equal(b, np.concatenate([a["ranges"], a["lmd_bits"], a["ground"],
                                                     a["landmarks"].ravel(), a["landmark_count"]]).astype(np.float32))
    assert pickle.loads(pickle.dumps(f)).ground
    with pytest.raises(ValueError, match="ground: expected True or False"):
        amm.Env(ground=1)


def test_flat_mode_with_a_model_holds_the_rrf(tmp_path):
    model = tmp_path / "m.ammmodel"
    overrides = ["domain_shift.train_environments=20", "vpr.classes=50"]
    run_cli("train", QUICK, "--method", "lmd_rrt_axis_origin", "--layout", "road", "--out", model, "--quiet",
            *sum((["--set", o] for o in overrides), []))
    d = amm.Env(QUICK, layout="road", overrides=overrides)
    f = amm.Env(QUICK, layout="road", overrides=overrides, obs_mode="flat")
    d.attach_model(model)
    f.attach_model(model)
    obs, _ = d.reset(seed=2)
    flat, _ = f.reset(seed=2)
    assert f.observation_space.shape == (360 + 64 + 50,)
    np.testing.assert_array_equal(flat, np.concatenate([obs["ranges"], obs["lmd_bits"], obs["rrf"]]).astype(np.float32))
    # A copy keeps the model.
    g = pickle.loads(pickle.dumps(f))
    assert g.num_classes == 50 and g.observation_space.shape == f.observation_space.shape


def run_vector(envs, steps, seed=1):
    obs, info = envs.reset(seed=seed)
    envs.single_action_space.seed(seed)
    trace = []
    for _ in range(steps):
        a = np.array([envs.single_action_space.sample(mask=m) for m in info["action_mask"]])
        obs, reward, terminated, truncated, info = envs.step(a)
        trace.append((a, reward, truncated, info["step"].copy(), info["detected"].copy()))
    return obs, info, trace


@pytest.mark.parametrize("kwargs", [{}, {"obs_mode": "flat"}, {"landmarks": "padded", "max_landmarks": 64}])
def test_sync_and_async_vector_envs_step_200_steps_alike(kwargs):
    results = []
    for mode in ("sync", "async"):  # async with gymnasium's default shared memory
        envs = gym.make_vec("amm/Road-v0", num_envs=3, vectorization_mode=mode, **kwargs)
        try:
            obs, info, trace = run_vector(envs, 200)
        finally:
            envs.close()
        assert envs.num_envs == 3
        # Every info value stacks into a fixed dtype (gymnasium makes object arrays of the rest).
        dtypes = {k: v.dtype for k, v in info.items() if not k.startswith("_")}
        assert dtypes == {"action_mask": np.int8, "pose": np.float64, "odometry": np.float64, "actions": np.float64,
                          "detected": np.int64, "poles": np.int64, "step": np.int64, "env": np.int64,
                          "code": np.uint64, "landmarks": np.int64, "executable": np.bool_}, dtypes
        # 200 steps of 50-step episodes: every env was truncated and reset (autoreset).
        assert sum(t[2].sum() for t in trace) >= 9
        results.append((obs, trace))
    (o1, t1), (o2, t2) = results
    if isinstance(o1, dict):
        for k in o1:
            np.testing.assert_array_equal(o1[k], o2[k])
    else:
        np.testing.assert_array_equal(o1, o2)
    for a, b in zip(t1, t2):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)


def test_pickle_and_deepcopy_make_the_same_environment_again():
    env = gym.make("amm/Road-v0", obs_mode="flat", overrides=["episode.steps=12"]).unwrapped
    for other in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert other is not env and other.spec.id == "amm/Road-v0"
        assert other.max_steps == 12 and other.obs_mode == "flat" and other.layout == "road"
        a, b = env.reset(seed=3), other.reset(seed=3)
        np.testing.assert_array_equal(a[0], b[0])
        for _ in range(12):
            act = int(np.flatnonzero(env.action_masks())[0])
            x, y = env.step(act), other.step(act)
            np.testing.assert_array_equal(x[0], y[0])
            assert x[1] == y[1] and x[3] == y[3]
    # A relative scenario path is made absolute, so a copy elsewhere finds the file.
    cwd = os.getcwd()
    try:
        os.chdir(SOURCE_DIR)
        rel = amm.Env("scenarios/quick.yaml")
    finally:
        os.chdir(cwd)
    os.chdir("/")
    try:
        assert pickle.loads(pickle.dumps(rel)).layout == "circular"
    finally:
        os.chdir(cwd)


def play(env, policy, seed):
    obs, info = env.reset(seed=seed)
    actions, done = [], False
    while not done:
        a = policy(obs, info)
        assert info["action_mask"][a] == 1 or not info["action_mask"].any()
        obs, reward, terminated, truncated, info = env.step(a)
        actions.append(a)
        done = terminated or truncated
    return actions, 100.0 * info["detected"] / info["poles"]


def test_builtin_policies():
    env = amm.Env(layout="road")
    forward = amm.policies.forward(env)
    # forward: +20 m along the action frame's x-axis when executable, else the closest translation.
    obs, info = env.reset(seed=6)
    for _ in range(10):
        a = forward(obs, info)
        ok = np.flatnonzero(info["action_mask"])
        t = env.action_translations
        best = ok[np.argmin(np.linalg.norm(t[ok] - [20.0, 0.0], axis=1))]
        assert a == best
        obs, _, _, _, info = env.step(a)
    # Reproducible: the same env seed and policy seed give the same actions.
    for make in (lambda: amm.policies.random(env, seed=3), lambda: amm.policies.greedy_oracle(env, seed=3)):
        assert play(env, make(), 11) == play(env, make(), 11)
    # The planners do what they are for (measured on the quick scenario's road: random
    # ~10 %, forward and greedy_oracle ~40 % over 20 test episodes).
    det = {name: np.mean([play(env, p, 100 + k)[1] for k in range(8)])
           for name, p in [("random", amm.policies.random(env, seed=0)), ("forward", forward),
                           ("greedy_oracle", amm.policies.greedy_oracle(env, seed=0))]}
    assert det["forward"] > det["random"] + 10 and det["greedy_oracle"] > det["random"] + 10, det
    # A policy plans on its own environment's current step.
    obs, info = env.reset(seed=1)
    env.step(forward(obs, info))
    with pytest.raises(ValueError, match="info is of step 0"):
        forward(obs, info)
    other = amm.Env(layout="road")
    other.reset(seed=1)
    with pytest.raises(ValueError, match="another environment"):
        forward._core.choose(other._core)
    with pytest.raises(ValueError, match="amm.Env"):
        amm.policies.forward("road")


def test_nnql_policy_from_a_model_file(tmp_path):
    model = tmp_path / "m.ammmodel"
    overrides = ["domain_shift.train_environments=20", "vpr.classes=50"]
    run_cli("train", QUICK, "--method", "lmd_rrt_axis", "--layout", "road", "--out", model, "--quiet",
            *sum((["--set", o] for o in overrides), []))
    env = amm.Env(QUICK, layout="road", method="lmd_rrt_axis", overrides=overrides)
    policy = amm.policies.nnql(env, model)
    first = play(env, policy, 5)
    assert first == play(env, amm.policies.nnql(env, model), 5), "greedy: the same episode twice"
    assert len(first[0]) == env.max_steps
    with pytest.raises(ValueError, match="another scenario"):  # made with other overrides
        amm.policies.nnql(amm.Env(QUICK, layout="road", method="lmd_rrt_axis"), model)
    with pytest.raises(ValueError, match="not learned"):
        amm.policies.nnql(amm.Env(QUICK, layout="road", method="forward", overrides=overrides), model)
    with pytest.raises(ValueError):
        amm.policies.nnql(env, tmp_path / "missing.ammmodel")


@pytest.mark.parametrize("ground", ["none", "axis"])
def test_nnql_policy_plays_amm_runs_test_episodes(tmp_path, ground):
    # A trained model through amm.policies.nnql on amm run's own test episodes gives the
    # run's detections step for step, with a state that shows new ground (nnql.ground:
    # the planner reads it from the episode's local map) as without one.
    overrides = ["domain_shift.train_environments=20", "domain_shift.test_environments=3", "episode.steps=15",
                 "vpr.classes=50", f"nnql.ground={ground}", "layouts=[road]", "methods=[lmd_rrt_axis_origin]"]
    out = tmp_path / "run"
    run_cli("run", QUICK, "--out", out, "--no-figures", "--quiet", "--threads", "1",
            *sum((["--set", o] for o in overrides), []))
    stage = out / "stages" / "road__seed1__lmd_rrt_axis_origin.test.csv"
    want = [line.split(",")[3].split() for line in stage.read_text().splitlines()[1:] if not line.startswith("model,")]
    assert len(want) == 3
    env = amm.Env(QUICK, layout="road", split="test", method="lmd_rrt_axis_origin", overrides=overrides[:-2])
    policy = amm.policies.nnql(env, out / "models" / "road__lmd_rrt_axis_origin__seed1.ammmodel")
    for k, detected in enumerate(want):
        obs, info = env.reset(options={"episode": k})
        got = [int(info["detected"])]
        truncated = False
        while not truncated:
            obs, _, _, truncated, info = env.step(policy(obs, info))
            got.append(int(info["detected"]))
        assert got == [int(d) for d in detected], (ground, k)


def test_maskable_ppo_runs_2000_steps_on_cpu():
    need("torch")
    need("stable_baselines3")
    sb3_contrib = need("sb3_contrib")
    env = gym.make("amm/Road-v0", split="train", obs_mode="flat")
    model = sb3_contrib.MaskablePPO("MlpPolicy", env, n_steps=500, batch_size=100, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=2000)
    assert model.num_timesteps == 2000
    obs, info = env.reset(seed=1)
    a, _ = model.predict(obs, action_masks=env.unwrapped.action_masks(), deterministic=True)
    assert info["action_mask"][int(a)] == 1, "the masked policy picks an executable action"
    # The whole SB3 checker too (it runs gymnasium's and its own checks).
    from stable_baselines3.common.env_checker import check_env as sb3_check_env
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(gym.make("amm/Road-v0", obs_mode="flat").unwrapped)
    assert [str(w.message) for w in caught] == []
