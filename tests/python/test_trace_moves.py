"""scripts/trace_moves.py classifies hand-made traces as its docstring says, and reads
the traces `amm render --trace` writes."""

import importlib.util
import subprocess
import sys

from conftest import QUICK, SOURCE_DIR, run_cli

SCRIPT = SOURCE_DIR / "scripts" / "trace_moves.py"
HEADER = "step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized\n"


def load():
    spec = importlib.util.spec_from_file_location("trace_moves", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_trace(path, moves, new_poles):
    """A trace from moves (world frame) and the new poles of each step (step 0 first)."""
    x = y = 0.0
    detected = 0
    rows = []
    for t, ((dx, dy), fresh) in enumerate(zip([(0.0, 0.0)] + moves, new_poles)):
        x, y, detected = x + dx, y + dy, detected + fresh
        rows.append(f"{t},{x},{y},0,{dx},{dy},{fresh},{detected},1\n")
    path.write_text(HEADER + "".join(rows))


def test_moves_are_classified_against_the_previous_move(tmp_path):
    # 10 m on, a diagonal (14 m, 45 degrees: a turn), 28 m back (a reverse), a stay, 14 m
    # on (after the stay the previous move is still the reverse: a continue).
    trace = tmp_path / "m.0.csv"
    write_trace(trace, [(10, 0), (10, 10), (-20, -20), (0, 0), (-10, -10)], [5, 20, 1, 0, 0, 4])
    lengths, kinds, wasted, final, before_rev, lost, first = load().analyse([str(trace)], [0.0, 1000.0])
    assert lengths == {10: 1, 14: 2, 28: 1}
    assert kinds["continue"] == 1 and kinds["turn"] == 1 and kinds["reverse"] == 1 and kinds["stay"] == 1
    assert final == [30]
    assert before_rev == [1]  # the step before the reverse detected 1 new pole
    assert lost == [2]        # from step 3, the next step with >= 3 new poles is step 5
    assert wasted["turn"] == 1 and wasted["reverse"] == 1 and wasted["continue"] == 0
    assert wasted["near an end"] == 2  # x = 20 and x = 0 are within 20 m of x = 0
    assert first == [2]


def test_reads_the_traces_amm_render_writes(tmp_path):
    for method in ("random", "forward"):
        run_cli("render", QUICK, "--episode", "test:0", "--method", method, "--quiet",
                "--trace", tmp_path / f"{method}.0.csv")
    p = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert "random: 1 episodes" in p.stdout and "forward: 1 episodes" in p.stdout
    assert "moves by length" in p.stdout
    empty = tmp_path / "empty"
    empty.mkdir()
    p = subprocess.run([sys.executable, str(SCRIPT), str(empty)], capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "no METHOD.K.csv files" in p.stderr
