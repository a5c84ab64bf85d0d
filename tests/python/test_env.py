"""amm.Env: the Gymnasium-style interface, determinism, errors, spaces and rendering."""

import numpy as np
import pytest

import amm
from conftest import QUICK, run_cli


def play(env, seed, steps=None, options=None, policy_seed=0):
    """One episode with a random policy over the executable actions; the whole history."""
    rng = np.random.default_rng(policy_seed)
    obs, info = env.reset(seed=seed, options=options)
    history = [(obs, None, False, False, info)]
    n = env.max_steps if steps is None else steps
    for _ in range(n):
        allowed = np.flatnonzero(info["action_mask"])
        action = int(rng.choice(allowed)) if allowed.size else 0
        obs, reward, terminated, truncated, info = env.step(action)
        history.append((obs, reward, terminated, truncated, info))
        if truncated:
            break
    return history


def as_bytes(x):
    if isinstance(x, dict):
        return tuple((k, as_bytes(v)) for k, v in sorted(x.items()))
    if isinstance(x, np.ndarray):
        return (x.dtype.str, x.shape, x.tobytes())
    return repr(x)


def test_observation_and_info_layout():
    env = amm.Env(layout="road")
    obs, info = env.reset(seed=3)
    assert set(obs) == {"ranges", "lmd_bits"}, "no rrf without a model, no landmarks unless asked"
    assert obs["ranges"].dtype == np.float32 and obs["ranges"].shape == (360,)
    assert obs["lmd_bits"].dtype == np.int8 and obs["lmd_bits"].shape == (64,)
    assert set(np.unique(obs["lmd_bits"])) <= {0, 1}
    assert info["action_mask"].dtype == np.int8 and info["action_mask"].shape == (24,)
    assert set(np.unique(info["action_mask"])) <= {0, 1}
    np.testing.assert_array_equal(env.action_masks(), info["action_mask"].astype(bool))
    assert env.action_masks().dtype == np.bool_
    for key in ("pose", "odometry"):
        assert info[key].dtype == np.float64 and info[key].shape == (3,)
    assert info["actions"].dtype == np.float64 and info["actions"].shape == (24, 2)
    for key in ("detected", "poles", "step", "env", "landmarks"):
        assert type(info[key]) is np.int64, key
    assert type(info["code"]) is np.uint64 and info["executable"] is True
    assert 0 < info["detected"] <= info["poles"] == len(env.poles())
    assert info["step"] == 0 and info["landmarks"] >= 1, "the start pose sees a pole"
    np.testing.assert_array_equal(info["odometry"], [0, 0, 0])  # the odometry frame starts at the robot
    code = sum(int(b) << k for k, b in enumerate(obs["lmd_bits"]))
    assert code == int(info["code"])
    assert obs["ranges"].max() <= 10.0 and obs["ranges"].min() >= 0.0
    # The local map, on request: variable length, or padded to a fixed size with a count.
    seq = amm.Env(layout="road", landmarks="sequence").reset(seed=3)[0]["landmarks"]
    assert seq.dtype == np.float64 and seq.shape == (info["landmarks"], 2)
    padded = amm.Env(layout="road", landmarks="padded", max_landmarks=40).reset(seed=3)[0]
    assert padded["landmarks"].shape == (40, 2) and padded["landmark_count"].tolist() == [len(seq)]
    np.testing.assert_array_equal(padded["landmarks"][:len(seq)], seq)
    assert not padded["landmarks"][len(seq):].any(), "padding rows are 0"


def test_same_seed_same_episode_byte_for_byte():
    a = play(amm.Env(method="lmd_rrt_axis_origin"), seed=42)
    b = play(amm.Env(method="lmd_rrt_axis_origin"), seed=42)
    assert len(a) == len(b) == 51
    assert as_bytes(a) == as_bytes(b)
    c = play(amm.Env(method="lmd_rrt_axis_origin"), seed=43)
    assert as_bytes(a) != as_bytes(c)
    # Reusing one Env: resetting with the seed again starts the same sequence.
    env = amm.Env()
    first = play(env, seed=42)
    play(env, seed=None)  # the next episode of the stream
    assert as_bytes(play(env, seed=42)) == as_bytes(first)


def test_rewards_truncation_and_detection():
    env = amm.Env(layout=2, split="train")
    history = play(env, seed=5)
    assert len(history) == env.max_steps + 1 == 51
    rewards = [h[1] for h in history[1:]]
    assert all(isinstance(r, float) and r >= 0 for r in rewards)
    first, last = history[0][4], history[-1][4]
    assert first["detected"] + sum(rewards) == last["detected"]
    assert [h[3] for h in history[1:]] == [False] * 49 + [True]
    assert not any(h[2] for h in history[1:])
    assert [h[4]["step"] for h in history] == list(range(51))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_options_pick_the_environment():
    env = amm.Env(split="test")
    assert env.split_size == 10
    assert not hasattr(env, "num_envs"), "num_envs is a vector env's width: amm.Env has none"
    for k in (0, 4, 9):
        _, info = env.reset(seed=1, options={"env": k})
        assert info["env"] == env.env_index == k
        np.testing.assert_array_equal(env.poles(), amm.poles(QUICK, f"test:{k}", layout=0).astype(np.float32))
    drawn = {env.reset(seed=s)[1]["env"] for s in range(40)}
    assert len(drawn) > 3, "without options the environment is drawn from the seed"
    train = amm.Env(split="train")
    _, info = train.reset(seed=1, options={"env": 77})
    np.testing.assert_array_equal(train.poles(), amm.poles(QUICK, "train:77").astype(np.float32))
    with pytest.raises(ValueError, match="out of range"):
        env.reset(seed=1, options={"env": 10})
    with pytest.raises(ValueError, match="unknown option"):
        env.reset(seed=1, options={"envs": 1})
    # A refused reset does not advance the stream: the next reset is the one it would have been.
    other = amm.Env(split="test")
    other.reset(seed=1)
    env.reset(seed=1)
    with pytest.raises(ValueError):
        env.reset(options={"env": -1})
    assert as_bytes(env.reset()) == as_bytes(other.reset())
    short = amm.Env(overrides=["episode.steps=5"])
    assert short.max_steps == 5 and len(play(short, seed=1)) == 6


def test_bad_actions_raise_value_error_naming_them():
    env = amm.Env()
    obs, info = env.reset(seed=8)
    mask = info["action_mask"].astype(bool)
    assert mask.any() and not mask.all()
    for bad in (24, -1, 1000, 10**30, -10**30):
        with pytest.raises(ValueError, match=f"action {bad} is out of range"):
            env.step(bad)
    # Never truncated to an integer (issue #26: np.array([7.7]) ran action 7).
    for bad in (1.5, 7.7, 7.0, float("nan"), "3", None, True, False, np.bool_(True), np.float64(7.0),
                np.array([7.7]), np.array([7]), np.array(7.7), np.array([[7]])):
        with pytest.raises(ValueError, match="action must be an integer"):
            env.step(bad)
    strict = amm.Env(invalid_action="raise")
    strict.reset(seed=8)
    a = int(np.flatnonzero(~mask)[0])
    with pytest.raises(ValueError, match=f"action {a} is not executable"):
        strict.step(a)
    assert env.step(np.int64(np.flatnonzero(mask)[0]))[4]["step"] == 1, "NumPy integers are actions too"
    assert env.step(np.array(np.flatnonzero(env.action_masks())[0]))[4]["step"] == 2, "so are 0-d integer arrays"


def test_a_non_executable_action_is_a_no_op_step():
    env = amm.Env()
    obs, info = env.reset(seed=8)
    a = int(np.flatnonzero(info["action_mask"] == 0)[0])
    obs2, reward, terminated, truncated, info2 = env.step(a)
    assert info2["executable"] is False and info2["step"] == 1, "a step is spent"
    np.testing.assert_array_equal(info2["pose"], info["pose"])  # the robot stays
    assert reward >= 0 and not terminated and not truncated
    b = int(np.flatnonzero(info2["action_mask"])[0])
    assert env.step(b)[4]["executable"] is True
    # The no-op is reproducible like any step.
    again = amm.Env()
    again.reset(seed=8)
    assert as_bytes(again.step(a)) == as_bytes((obs2, reward, terminated, truncated, info2))


def test_the_move_goes_where_info_said():
    env = amm.Env(method="lmd_rrt_axis")
    _, info = env.reset(seed=11)
    a = int(np.flatnonzero(info["action_mask"])[0])
    dest = info["actions"][a].copy()
    _, _, _, _, info2 = env.step(a)
    np.testing.assert_array_equal(info2["pose"][:2], dest)
    assert np.linalg.norm(dest - info["pose"][:2]) == pytest.approx(np.linalg.norm(env.action_translations[a]))


def test_methods_and_their_frames():
    assert amm.methods() == ["random", "lmd_rrt_none", "lmd_rrt_axis", "lmd_rrt_axis_origin", "lmd_code",
                             "forward", "greedy_oracle", "frontier", "lookahead_oracle"]
    assert amm.Env(method="forward").ics == "axis+origin"
    assert amm.Env(method="random").ics == "none"
    assert amm.Env(method="lmd_rrt_axis").ics == "axis"
    env = amm.Env(method="lmd_code")
    assert env.ics == "axis+origin" and env.state_kind == "code"
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        amm.Env(method="nope")
    with pytest.raises(ValueError, match="split"):
        amm.Env(split="validation")
    with pytest.raises(ValueError, match="layout"):
        amm.Env(layout="nowhere")


def test_spaces():
    env = amm.Env()
    obs, info = env.reset(seed=2)
    assert env.action_space.n == 24
    assert env.observation_space.contains(obs)
    assert env.observation_space["ranges"].shape == (360,)
    env.action_space.seed(5)
    a = env.action_space.sample(mask=info["action_mask"].astype(np.int8))
    assert env.action_space.contains(a) and info["action_mask"][a]
    sample = env.observation_space.sample()
    assert set(sample) == set(obs)


def test_render_rgb_array():
    env = amm.Env(render_mode="rgb_array", render_size=200)
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (200, 200, 3)
    assert frame.std() > 0, "something is drawn"
    _, _, _, _, info = env.step(int(np.flatnonzero(env.reset(seed=1)[1]["action_mask"])[0]))
    frame2 = env.render()
    assert frame2.shape == frame.shape and not np.array_equal(frame, frame2)
    with pytest.raises(ValueError, match="render_mode"):
        amm.Env().render()
    with pytest.raises(ValueError, match="render_size"):
        amm.Env(render_mode="rgb_array", render_size=10)


def test_attached_model_gives_rrf(tmp_path):
    model = tmp_path / "m.ammmodel"
    run_cli("train", QUICK, "--method", "lmd_rrt_axis_origin", "--layout", "road", "--out", model, "--quiet",
            "--set", "domain_shift.train_environments=20", "--set", "vpr.classes=50")
    with pytest.raises(ValueError, match="another scenario"):
        amm.Env(layout="road").attach_model(model)  # trained with other overrides
    overrides = ["domain_shift.train_environments=20", "vpr.classes=50"]
    env = amm.Env(QUICK, layout="road", overrides=overrides)
    env.attach_model(model)
    assert env.num_classes == 50
    obs, _ = env.reset(seed=4)
    rrf = obs["rrf"]
    assert rrf.dtype == np.float32 and rrf.shape == (50,)
    values = np.sort(rrf[rrf > 0])[::-1]
    np.testing.assert_allclose(values, 1.0 / np.arange(1, 11), rtol=1e-7)  # rrf.top = 10
    assert env.observation_space.contains(obs)
    with pytest.raises(ValueError, match="not learned"):
        amm.Env(layout="road", method="random", overrides=overrides).attach_model(model)
    with pytest.raises(ValueError, match="--set"):
        amm.Env(overrides=["episode.steps=-3"])
