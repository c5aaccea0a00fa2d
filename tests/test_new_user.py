"""What a new user runs first: every command on every shipped example, and the surprises a first
session met (a command that ignored [dynamics], files written before a missing matplotlib was
noticed, a silent map, a wall time that left out an import, the planner to use, phase names, docs)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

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
    if cfg.cell is None and cfg.cycle is None:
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
