"""What a new user runs first: every command on every shipped example, and the surprises a first
session met (a command that ignored [dynamics], files written before a missing matplotlib was
noticed, a silent map, a wall time that left out an import, the planner to use, phase names, docs)."""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from deltaph.io.config import load_config

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))

# A belt past the [task] place and a one-station line on it: lets `intercept` and `line` run on
# every example, with the example's robot, limits and [dynamics].
BELT = """
[conveyor]
direction = [1.0, 0.0, 0.0]
speed = 0.2
grip = 0.05
method = "time-optimal"
[[conveyor.parts]]
position = [{x:.4f}, 0.0, {z:.4f}]
time = 0.0

[line]
duration = 2.0
[[line.stations]]
origin = [0.0, 0.0, 0.0]
"""


def _point(p) -> str:
    return ",".join(f"{v:.6g}" for v in p)


def _commands(path: Path, tmp: Path) -> list[tuple[str, ...]]:
    """Every subcommand that takes a config, with cheap arguments, that this config can run."""
    cfg = load_config(path)
    task = cfg.task
    out = [
        ("plan", str(path)),
        ("check", str(path)),
        ("sweep", str(path), "--p1", "0.3:0.9:0.3"),
        ("map", str(path), f"--picks={_point(task.pick)}", f"--places={_point(task.place)}"),
        ("view", str(path), "-o", str(tmp / f"{path.stem}.html")),
    ]
    if cfg.dynamics is not None and cfg.limits is not None and cfg.limits.torque is not None:
        out.append(("payload", str(path), "--steps", "1"))
    if cfg.dynamics is not None and importlib.util.find_spec("mujoco") is not None:
        out.append(("sim", str(path), "--rate", "500"))
    if cfg.cycle is not None:
        out.append(("cycle", str(path)))
    # The config with a belt: intercept and line (kept next to the original so relative paths hold).
    if cfg.conveyor is not None:
        out += [("intercept", str(path))]
        if cfg.line is not None:
            out += [("line", str(path))]
    elif cfg.cell is None and cfg.cycle is None:
        belt = tmp / f"{path.stem}_belt.toml"
        x, z = task.pick[0], task.pick[2]
        belt.write_text(path.read_text() + BELT.format(x=x - 0.15, z=z))
        out += [("intercept", str(belt)), ("line", str(belt))]
    return out


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_every_command_runs_on_every_example(cli, example, tmp_path):
    for args in _commands(example, tmp_path):
        r = cli(*args)
        said = r.stdout + r.stderr
        assert "Traceback" not in said, (args, said)
        assert "torque needs dynamics" not in said and "torque is not known" not in said, (args, said)
        assert r.returncode in (0, 3), (args, r.returncode, said)


@pytest.mark.slow
def test_the_commands_without_a_config(cli, tmp_path):
    for args in (("init", str(tmp_path / "cell.toml")), ("compare",), ("demo", "--out", str(tmp_path / "demo"))):
        r = cli(*args)
        assert "Traceback" not in r.stdout + r.stderr, args
        assert r.returncode in (0, 3), (args, r.returncode, r.stderr)
    r = cli("check", tmp_path / "cell.toml")
    assert r.returncode in (0, 3), r.stderr


def test_sweep_reads_dynamics(cli):
    r = cli("sweep", ROOT / "examples" / "autonox_rl5.toml", "--p1", "0.3:0.9:0.1")
    assert r.returncode == 0, r.stderr
    assert "torque" not in r.stderr
    assert len(r.stdout.strip().splitlines()) == 8  # the head and seven rows


@pytest.mark.parametrize(
    "args",
    [
        ("plan", "examples/case1.toml", "--csv", "{tmp}/a.csv", "--json", "{tmp}/a.json", "--plot", "{tmp}/a.png"),
        ("cycle", "examples/cycle_two_picks.toml", "--csv", "{tmp}/a.csv", "--plot", "{tmp}/a.png"),
        ("map", "examples/case1.toml", "--picks=-0.14,0,-0.78", "--places=0.14,0,-0.775", "--out", "{tmp}/a.npz", "--plot", "{tmp}/a.png"),
        ("compare", "--plot", "{tmp}/figs"),
    ],
    ids=lambda a: a[0],
)
def test_a_plot_without_matplotlib_fails_before_any_work(cli, tmp_path, monkeypatch, args):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # `import matplotlib` raises ImportError
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    r = cli(*(a.format(tmp=tmp_path) if "{tmp}" in a else str(ROOT / a) if a.startswith("examples/") else a for a in args))
    assert r.returncode == 2, r.stderr
    assert "pip install matplotlib" in r.stderr and r.stderr.count("\n") == 1
    assert r.stdout == ""  # nothing planned or printed before the refusal
    assert list(tmp_path.iterdir()) == []  # and nothing written


def test_a_map_reports_its_progress_per_chunk(cli, monkeypatch):
    import deltaph.cli.map
    import deltaph.study
    from tqdm import tqdm

    monkeypatch.setattr(deltaph.study, "PROGRESS_CHUNK", 7)
    quiet = cli("map", ROOT / "examples" / "case1.toml", "--picks=-0.15:-0.05:5,0,-0.78", "--places=0.05:0.15:5,0,-0.78")
    assert quiet.returncode == 0 and quiet.stderr == ""  # stderr is not a terminal here

    def on_a_terminal(*args, **kwargs):
        assert kwargs["disable"] is None  # silent when stderr is not a terminal
        return tqdm(*args, **{**kwargs, "disable": False, "mininterval": 0})

    monkeypatch.setattr(deltaph.cli.map, "tqdm", on_a_terminal)
    r = cli("map", ROOT / "examples" / "case1.toml", "--picks=-0.15:-0.05:5,0,-0.78", "--places=0.05:0.15:5,0,-0.78")
    assert r.returncode == 0, r.stderr
    assert "7/25" in r.stderr and "21/25" in r.stderr and "move/s" in r.stderr


def test_a_chunked_map_is_the_map(monkeypatch):
    import deltaph.study
    from deltaph import paper

    cfg = paper.cell("case1")
    picks = [(-0.15 + 0.02 * i, 0.0, -0.78) for i in range(4)]
    places = [(0.05 + 0.02 * i, 0.0, -0.78) for i in range(5)]
    whole = deltaph.study.cycle_time_map(cfg.robot, cfg.limits, picks, places)
    monkeypatch.setattr(deltaph.study, "PROGRESS_CHUNK", 3)
    steps: list[int] = []
    chunked = deltaph.study.cycle_time_map(cfg.robot, cfg.limits, picks, places, progress=steps.append)
    assert steps == [3] * 6 + [2]
    np.testing.assert_array_equal(whole.duration, chunked.duration)
    np.testing.assert_array_equal(whole.reason, chunked.reason)


def test_the_first_optimisation_reports_the_time_the_caller_waited():
    # A fresh interpreter, so that the first call pays for whatever it imports (scipy).
    code = (
        "import time, deltaph, deltaph.paper\n"
        "cfg = deltaph.paper.cell('case2')\n"
        "t0 = time.perf_counter()\n"
        "res = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits)\n"
        "print(res.wall_time, time.perf_counter() - t0)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    reported, waited = (float(v) for v in out.split())
    assert reported >= waited - 1e-3, (reported, waited)


def _template_with(tmp_path: Path, cli, *edits: tuple[str, str]) -> Path:
    path = tmp_path / f"cell{len(list(tmp_path.glob('cell*.toml')))}.toml"
    assert cli("init", path).returncode == 0
    text = path.read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    path.write_text(text)
    return path


JERK = ("# jerk = 5000.0", "jerk = 5000.0")
TIME_OPTIMAL = ('method = "bracket"', 'method = "time-optimal"')


def test_a_paper_infeasibility_names_the_time_optimal_planner(cli, tmp_path):
    path = _template_with(tmp_path, cli, JERK)
    r = cli("plan", path)
    assert r.returncode == 3
    assert "the time-optimal planner plans this task in " in r.stderr and 'method = "time-optimal"' in r.stderr
    assert "deltaph.plan_time_optimal" in r.stderr and r.stderr.count("\n") == 1
    fixed = cli("plan", _template_with(tmp_path, cli, JERK, TIME_OPTIMAL))
    assert fixed.returncode == 0, fixed.stderr


def test_the_infeasible_error_carries_the_time_optimal_cycle_time():
    import deltaph
    from deltaph import paper

    cfg = paper.cell("case1")
    limits = cfg.limits.replace(jerk=5000.0)
    with pytest.raises(deltaph.InfeasibleError) as e:
        deltaph.optimize_p1(cfg.task, cfg.robot, limits, method="bracket")
    expected = deltaph.plan_time_optimal(cfg.task, cfg.robot, limits).duration
    assert e.value.time_optimal == pytest.approx(expected)
    assert f"plans this task in {expected:.4g} s" in str(e.value)
    # A joint range that no planner meets: no such hint.
    narrow = cfg.limits.replace(position=0.05)
    with pytest.raises(deltaph.InfeasibleError) as e:
        deltaph.optimize_p1(cfg.task, cfg.robot, narrow, method="bracket")
    assert e.value.time_optimal is None and "time-optimal" not in str(e.value)


def test_the_template_and_the_schema_say_which_planner_to_use():
    from deltaph.io.template import TEMPLATE

    assert "reproduce the paper" in TEMPLATE and "production" in TEMPLATE and "jerk" in TEMPLATE
    assert "the time-optimal planner ignores" in TEMPLATE
    toml_doc = (ROOT / "docs" / "toml.md").read_text()
    assert toml_doc.count("ignored by the time-optimal planner") == 2 and '`"time-optimal"`' in toml_doc
    assert "ignores them" in (ROOT / "docs" / "concepts" / "door-path.md").read_text()


def test_a_map_plans_as_the_config_says(cli, tmp_path):
    grid = ("--picks=-0.14,0,-0.78", "--places=0.14,0,-0.775")
    assert "(optimize)" in cli("map", ROOT / "examples" / "case1.toml", *grid).stdout  # p1 = "auto"
    assert "(time-optimal)" in cli("map", _template_with(tmp_path, cli, TIME_OPTIMAL), *grid).stdout
    fixed = _template_with(tmp_path, cli, ('p1 = "auto"  ', "p1 = 0.4      "))
    assert "(paper)" in cli("map", fixed, *grid).stdout
    assert "(time-optimal)" in cli("map", fixed, *grid, "--method", "time-optimal").stdout


@pytest.mark.parametrize("method", ["paper", "time-optimal"])
def test_a_cycle_names_its_phases_as_its_segment_table(cli, tmp_path, method):
    import json

    from deltaph.cycle import plan_cycle, step_names

    src = ROOT / "examples" / "cycle_two_picks.toml"
    text = src.read_text()
    assert 'method = "paper"' in text
    path = tmp_path / "cycle.toml"
    path.write_text(text.replace('method = "paper"', f'method = "{method}"'))
    r = cli("cycle", path, "--json", tmp_path / "c.json")
    assert r.returncode == 0, r.stderr
    table = [line.split("  ")[0].strip() for line in r.stdout.splitlines()[1:] if line[:1] in ("m", "r", "d")]
    phases = [p["name"] for p in json.loads((tmp_path / "c.json").read_text())["phases"]]
    # Every phase is named after its segment of the table, in the table's order, and no two alike.
    steps = list(dict.fromkeys(p.split(":")[0] for p in phases))
    assert steps == table
    assert len(set(phases)) == len(phases)
    assert "return 1: " + ("1 A-B" if method == "paper" else "A-B") in phases and "dwell at place 1" in phases
    # The same names from the Python API, and in the messages.
    cfg = load_config(path)
    res = plan_cycle(
        cfg.robot, cfg.cycle.moves, cell=cfg.cell, limits=cfg.limits, transition=cfg.task.transition, dwell=cfg.cycle.dwell, method=method
    )
    assert [s.name for s in res.segments] == step_names(res.trajectory) == table
    assert [ph.name for ph in res.trajectory.phases] == phases
    worst = max(res.trajectory.margins(cfg.robot, cfg.limits, 1000.0), key=lambda m: m.used)
    said = worst.describe()
    assert any(f"(phase {name})" in said for name in phases), said


def test_the_schema_page_documents_every_table_and_key_the_loader_takes():
    from deltaph.io import config

    doc = (ROOT / "docs" / "toml.md").read_text()
    sections = {m.split("`")[1].strip("[]"): m for m in doc.split("\n## ")[1:] if m.startswith("`[")}
    for table in config._REQUIRED:
        assert table in sections, f"docs/toml.md has no section for [{table}]"
        for key in (*config._REQUIRED[table], *config._OPTIONAL[table]):
            assert f"| `{key}` |" in sections[table], f"docs/toml.md: [{table}] does not document {key}"


def test_the_readme_lists_every_example_and_every_command():
    import argparse

    from deltaph.cli import build_parser

    readme = (ROOT / "README.md").read_text()
    for ex in sorted((ROOT / "examples").iterdir()):
        if ex.suffix in (".py", ".toml"):
            assert f"`examples/{ex.name}`" in readme, f"README.md does not list {ex.name}"
    commands = readme.split("## Command line", 1)[1].split("\n## ", 1)[0]
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name in sub.choices:
        assert f"\ndeltaph {name} " in commands, f"README.md's command line does not list `deltaph {name}`"
    assert "several minutes" in readme


def test_the_docs_show_cycles_and_streaming():
    docs = "\n".join(p.read_text() for p in (ROOT / "docs").glob("**/*.md"))
    for name in ("plan_cycle", "cycle_of", "standard_cycle", "CycleResult", "DriveConvention", "JointStream", ".extend("):
        assert name in docs, name
    assert "five picks" in (ROOT / "docs" / "concepts" / "cycles.md").read_text()  # its loop runs in tests/test_docs.py


def test_printed_jargon_comes_with_a_gloss(cli, tmp_path):
    check = cli("check", ROOT / "examples" / "case1.toml").stdout
    assert "|det J_x| = " in check and "(the lower arms' spread)" in check and "0 is a singularity" in check
    assert "case 1 (pick and place at least 2·transition apart" in check
    plan = cli("plan", ROOT / "examples" / "case2.toml").stdout
    assert "F_joint = " in plan and "the joints' total travel" in plan and "case 2 (pick and place closer" in plan
    fast = cli("plan", _template_with(tmp_path, cli, TIME_OPTIMAL)).stdout
    assert "SLP rounds (rounds of sequential linear programming)" in fast


def test_every_optional_table_of_the_template_loads_checks_and_cycles(cli, tmp_path):
    # The template's commented tables, uncommented as they stand, make a cell that checks and
    # cycles (the [cell] example is cleared by the [task] door path, the [cycle] plans under
    # [tcp_limits] too).
    import re

    from deltaph.cli import main

    assert main(["init", str(tmp_path / "t.toml")]) == 0
    lines = []
    for line in (tmp_path / "t.toml").read_text().splitlines():
        if re.match(r"^# (\[[a-z_.\[\]]+\]( |$)|[a-z_0-9]+ = )", line) and not line.startswith(("# torque", "# p2")):
            line = line[2:]
        lines.append(line)
    path = tmp_path / "all.toml"
    # With the jerk limit uncommented, the planner the template names for it.
    path.write_text("\n".join(lines).replace('method = "bracket"', 'method = "time-optimal"') + "\n")
    cfg = load_config(path)
    assert cfg.cell is not None and cfg.cycle is not None and cfg.tcp is not None and cfg.drive is not None
    assert cfg.dynamics is not None and cfg.limits is not None and cfg.limits.jerk is not None
    assert cli("check", path).returncode == 0
    r = cli("cycle", path, "--json", tmp_path / "c.json")
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "c.json").read_text())["limits_broken"] == []


@pytest.mark.parametrize(("optimize", "cycle"), [("time-optimal", "time-optimal"), ("bracket", "paper"), ("interior-point", "paper")])
def test_a_cycle_without_its_own_method_plans_as_optimize_says(tmp_path, optimize, cycle):
    text = (ROOT / "examples" / "cycle_two_picks.toml").read_text()
    text = re.sub(r'(\[cycle\][^\[]*?)method = "paper"\n', r"\1", text, flags=re.S)
    text = re.sub(r'(\[optimize\][^\[]*?)method = "[a-z-]+"', rf'\1method = "{optimize}"', text, flags=re.S)
    path = tmp_path / "c.toml"
    path.write_text(text)
    assert load_config(path).cycle.method == cycle


def test_a_cycle_holds_the_tcp_limits_while_planning():
    import deltaph.paper

    cfg = deltaph.paper.cell("case1")
    moves = [((-0.1, -0.05, -0.8), (0.1, -0.05, -0.8)), ((-0.1, 0.05, -0.8), (0.1, 0.05, -0.8))]
    kw = dict(limits=cfg.limits, clearance_z=cfg.task.clearance_z, vertical_accel=6.0, horizontal_accel=12.0)
    for method in ("paper", "time-optimal"):
        free = deltaph.plan_cycle(cfg.robot, moves, method=method, **kw)
        # A TCP speed limit 5 % under the speed the cycle reaches without one.
        probe = deltaph.CartesianLimits(speed=1e3)
        peak = max(m.used for m in free.trajectory.margins(cfg.robot, cfg.limits, 1000.0, tcp=probe) if m.joint is None)
        tcp = deltaph.CartesianLimits(speed=0.95 * peak * 1e3)
        assert any(not m.ok for m in free.trajectory.margins(cfg.robot, cfg.limits, 1000.0, tcp=tcp)), method
        if method == "paper":
            # The paper's phase laws set the top speed (horizontal_accel); p1 cannot bring it down 5 %.
            with pytest.raises(deltaph.InfeasibleError, match="TCP speed"):
                deltaph.plan_cycle(cfg.robot, moves, method=method, tcp=tcp, **kw)
            continue
        held = deltaph.plan_cycle(cfg.robot, moves, method=method, tcp=tcp, **kw)
        assert all(m.ok for m in held.trajectory.margins(cfg.robot, cfg.limits, 1000.0, tcp=tcp)), method
        assert held.duration > free.duration
