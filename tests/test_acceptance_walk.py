"""Acceptance walk: a new user's path with a cell that is not in the repository.

A packaging-line engineer writes a template with ``deltaph init``, edits it to their cell (a larger
Delta, a 50 mm partition between the pick and the place stations, velocity/acceleration/jerk limits)
and a four-pick production cycle planned with the time-optimal planner under the jerk limit, runs
``deltaph cycle`` (checked, exported, plotted), plans and streams the same cycle from Python at 1 kHz,
and checks the results against facts computed here, independently of deltaph's own reports.

Only what README.md and docs/ tell is used to drive deltaph.
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph.cli import main

# The cell (SI units).
R, r, UPPER, LOWER = 0.20, 0.05, 0.35, 0.90
# The template's mounting (arm 1 along +y, perpendicular to the motion), written out explicitly.
ARM_ANGLES = (math.pi / 2, math.pi / 2 + 2 * math.pi / 3, math.pi / 2 + 4 * math.pi / 3)
POSITION, VELOCITY, ACCELERATION, JERK = 1.2, 6.0, 120.0, 5000.0  # rad, rad/s, rad/s², rad/s³
Z = -0.90  # the pick and the place conveyors' plane
# A 50 mm partition, 10 mm thick, standing on the conveyors' plane between pick (x < 0) and place (x > 0).
WALL_MIN, WALL_MAX = (-0.005, -0.20, Z), (0.005, 0.20, Z + 0.050)
MARGIN = 0.002
TRANSITION, DWELL = 0.020, 0.05
YS = (-0.06, -0.02, 0.02, 0.06)
MOVES = [((-0.12, y, Z), (0.12, y, Z)) for y in YS]  # four picks
RATE = 1000.0
DT = 1.0 / RATE


def _fmt(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return repr(float(v))


def _set(text: str, table: str, key: str, value) -> str:
    """Sets ``key = value`` in ``[table]`` of a TOML text, keeping the line's comment."""
    head = re.search(rf"^\[{re.escape(table)}\][^\n]*\n", text, flags=re.M)
    assert head, f"the template has no [{table}] table"
    nxt = re.search(r"^\[", text[head.end() :], flags=re.M)
    end = head.end() + (nxt.start() if nxt else len(text[head.end() :]))
    body = text[head.end() : end]
    # an active key, or a commented-out one (the template shows optional keys as "# key = ...")
    pat = re.compile(rf"^(#\s*)?{re.escape(key)}\s*=\s*(\[[^\]]*\]|\"[^\"]*\"|[^\s#]+)([ \t]*)(#.*)?$", flags=re.M)
    m = pat.search(body)
    assert m, f"the template's [{table}] has no {key}"
    new = f"{key} = {_fmt(value)}"
    if m.group(4):
        new = new.ljust(33) + m.group(4)
    body = body[: m.start()] + new + body[m.end() :]
    return text[: head.end()] + body + text[end:]


def _write_cell(path: Path) -> None:
    text = path.read_text()
    for key, value in {
        "base_radius": R,
        "platform_radius": r,
        "upper_arm": UPPER,
        "lower_arm": LOWER,
        "arm_angles": list(ARM_ANGLES),
    }.items():
        text = _set(text, "robot", key, value)
    # [task]: the single move of `deltaph plan` and the transition and accelerations of the cycle's moves
    text = _set(text, "task", "pick", list(MOVES[0][0]))
    text = _set(text, "task", "place", list(MOVES[0][1]))
    text = _set(text, "task", "clearance_z", WALL_MAX[2] + MARGIN)
    text = _set(text, "task", "transition", TRANSITION)
    for key, value in {"position": POSITION, "velocity": VELOCITY, "acceleration": ACCELERATION, "jerk": JERK}.items():
        text = _set(text, "limits", key, value)
    text = _set(text, "optimize", "method", "time-optimal")
    text = _set(text, "optimize", "rate_hz", RATE)
    # The template has no [cell] or [cycle]: written from the TOML schema page.
    text += "\n[cell]\nmargin = " + _fmt(MARGIN) + "\n\n[[cell.partitions]]\n"
    text += f"min = {_fmt(WALL_MIN)}\nmax = {_fmt(WALL_MAX)}\n"
    text += f'\n[cycle]\ndwell = {_fmt(DWELL)}\nreturning = true\nmethod = "time-optimal"\n'
    for pick, place in MOVES:
        text += f"\n[[cycle.moves]]\npick = {_fmt(pick)}\nplace = {_fmt(place)}\n"
    path.write_text(text)

    # the file says what was meant (read back as deltaph reads it)
    cfg = deltaph.load_config(path)
    robot = cfg.robot
    assert (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.lower_arm) == (R, r, UPPER, LOWER)
    assert robot.arm_angles == pytest.approx(ARM_ANGLES, abs=1e-15)
    assert cfg.limits.velocity == ((-VELOCITY, VELOCITY),) * 3 and cfg.limits.jerk == ((-JERK, JERK),) * 3
    assert cfg.limits.acceleration == ((-ACCELERATION, ACCELERATION),) * 3


def _inside(p: np.ndarray, lo, hi) -> np.ndarray:
    return np.all((p > np.asarray(lo)) & (p < np.asarray(hi)), axis=1)


def _box_distance(p: np.ndarray, lo, hi) -> np.ndarray:
    """Euclidean distance from each point to the box (0 inside)."""
    d = np.maximum(np.maximum(np.asarray(lo) - p, p - np.asarray(hi)), 0.0)
    return np.linalg.norm(d, axis=1)


@pytest.mark.slow
def test_new_cell_four_pick_cycle_end_to_end(tmp_path, capsys):
    # 1. a template, edited to this cell and a four-pick time-optimal, jerk-limited cycle
    config = tmp_path / "line3.toml"
    assert main(["init", str(config)]) == 0
    assert config.stat().st_size > 0
    _write_cell(config)
    capsys.readouterr()

    # 2. `deltaph cycle`: checked, exported, plotted
    out_csv, out_json, out_png = tmp_path / "cycle.csv", tmp_path / "cycle.json", tmp_path / "cycle.png"
    rc = main(["cycle", str(config), "--csv", str(out_csv), "--json", str(out_json), "--plot", str(out_png)])
    printed = capsys.readouterr()
    assert rc == 0, printed.err
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out_png.stat().st_size > 1000
    summary = json.loads(out_json.read_text())
    assert summary["kind"] == "cycle"
    assert summary["limits_broken"] == []  # every limit held
    margins = summary["margins"]
    assert margins and all(m["used"] <= 1.0 for m in margins)
    # the jerk limit was applied: every joint's jerk is among the margins, at 5000 rad/s³
    jerk = [m for m in margins if m["quantity"] == "jerk"]
    assert sorted({m["joint"] for m in jerk}) == [1, 2, 3] and all(abs(m["limit"]) == JERK for m in jerk)
    # The JSON does not name the planner; the time-optimal planner is checked in step 3 instead.
    duration_json = summary["T_all"]
    shown = re.search(r"cycle time ([\d.]+) s, (\d+) pick\(s\): ([\d.]+) picks/min", printed.out)
    assert shown, printed.out
    assert int(shown[2]) == 4 and abs(float(shown[1]) - duration_json) < 1e-5
    assert abs(float(shown[3]) - 60 * 4 / duration_json) < 0.05

    # 3. the same cycle from Python, streamed at 1 kHz
    robot = deltaph.DeltaRobot(base_radius=R, platform_radius=r, upper_arm=UPPER, lower_arm=LOWER, arm_angles=ARM_ANGLES)
    limits = deltaph.JointLimits(position=POSITION, velocity=VELOCITY, acceleration=ACCELERATION, jerk=JERK)
    wall = deltaph.Box(min=WALL_MIN, max=WALL_MAX)
    cell = deltaph.Cell([wall], margin=MARGIN)
    cycle = deltaph.plan_cycle(
        robot, MOVES, cell=cell, limits=limits, transition=TRANSITION, dwell=DWELL, method="time-optimal", returning=True
    )
    traj = cycle.trajectory
    T = cycle.duration
    assert traj.kind == "cycle" and traj.duration == T
    assert abs(T - duration_json) < 1e-9  # the CLI planned this cycle
    # time-optimal with jerk: each move lasts what plan_time_optimal gives its door move under these limits
    moves = [s for s in cycle.segments if s.kind == "move"]
    assert [s.name for s in moves] == [f"{w} {k}" for k in range(1, 5) for w in ("move", "return")]
    for s in moves:
        assert s.p1 is None
        assert abs(deltaph.plan_time_optimal(s.task, robot, limits).duration - s.duration) < 1e-9, s.name
    no_jerk = deltaph.plan_time_optimal(moves[0].task, robot, limits.replace(jerk=None))
    assert no_jerk.duration < moves[0].duration  # the jerk limit costs time: it was applied

    stream = traj.stream(robot, dt=DT)
    ticks = [(t, theta) for t, theta, _omega, _alpha in stream]
    times = np.array([t for t, _ in ticks])
    theta = np.array([th for _, th in ticks])
    n = math.ceil(T * RATE - 1e-9) + 1
    assert len(ticks) == n
    k = np.arange(n)
    assert np.allclose(times, k * DT, rtol=0, atol=1e-12)
    assert times[0] == 0.0 and times[-1] >= T and times[-2] < T  # the whole cycle, and not a tick more
    p, _v, _a = traj.sample(k * DT)
    ik = np.array([robot.inverse(pt) for pt in p])
    assert np.max(np.abs(theta - ik)) < 1e-9
    assert np.max(np.abs(np.diff(theta, axis=0))) <= VELOCITY * DT * (1 + 1e-6)

    # the exported CSV: the same ticks
    lines = out_csv.read_text().splitlines()
    assert lines[0].startswith("# units: t [s]")
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert len(rows) == n
    csv_t = np.array([float(row["t"]) for row in rows])
    csv_theta = np.array([[float(row[f"theta{j}"]) for j in (1, 2, 3)] for row in rows])
    assert np.allclose(csv_t, times, rtol=0, atol=1e-9)
    assert np.max(np.abs(csv_theta - theta)) < 1e-9
    # The CSV's last time is the first 1 kHz tick at or after the cycle duration (⌈T·rate⌉ + 1 rows,
    # as the docs say), not the duration itself: T = 2.85838 s, last row t = 2.859 s.
    assert csv_t[-1] == pytest.approx(math.ceil(T * RATE - 1e-9) * DT, abs=1e-12)
    assert T <= csv_t[-1] < T + DT

    # 4. independent facts
    assert cycle.moves == 4 and len(MOVES) == 4
    assert cycle.picks_per_minute == pytest.approx(60 * 4 / T, rel=1e-12)
    t10k = np.linspace(0.0, T, int(math.ceil(T * 10_000)) + 1)
    p10k, _v, _a = traj.sample(t10k)
    for pick, place in MOVES:
        for point in (pick, place):
            gap = np.min(np.linalg.norm(p10k - np.asarray(point), axis=1))
            assert gap < 1e-6, (point, gap)
    assert not np.any(_inside(p10k, WALL_MIN, WALL_MAX))
    assert np.min(_box_distance(p10k, WALL_MIN, WALL_MAX)) >= MARGIN - 1e-9
    # every move and return crosses the partition (it is between every pick and place)
    for s in moves:
        seg = (t10k >= s.start) & (t10k <= s.start + s.duration)
        assert p10k[seg, 0].min() < WALL_MIN[0] and p10k[seg, 0].max() > WALL_MAX[0], s.name
