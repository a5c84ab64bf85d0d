"""The examples under examples/python/ run and print what they promise."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run(script, *args):
    p = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True,
                       timeout=300, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_random_agent_prints_detection_per_step():
    out = run("random_agent.py", "--seed", "3", "--layout", "road")
    lines = [l for l in out.splitlines() if l.startswith("step ")]
    assert len(lines) == 51 and "detected" in lines[-1]


def test_q_learning_trains_and_compares_with_random():
    out = run("q_learning.py", "--train-envs", "10", "--epochs", "1", "--test-envs", "2")
    assert "trained on 10 training environments" in out
    assert "q-learning:" in out and "random:" in out


def test_benchmark_reports_the_overhead():
    out = run("bench_step.py", "--episodes", "2", "--repeat", "1")
    assert "overhead of env.step()" in out


def test_maskable_ppo_example_trains_and_compares():
    if os.environ.get("AMM_REQUIRE_RL") != "1":
        import pytest
        pytest.importorskip("sb3_contrib")
    out = run("train_maskable_ppo.py", "--steps", "500", "--episodes", "1")
    assert "maskable_ppo: detected" in out and "random: detected" in out
