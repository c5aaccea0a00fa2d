"""`deltaph demo` puts the paper's optimum and the time-optimal plans side by side, and
`deltaph plan` writes a time-optimal plan."""

import csv
import json
import re
from pathlib import Path

import deltaph
import deltaph.paper
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
JERK = 8000.0


def planner_lines(stdout, cell):
    """The three planner rows of ``cell``'s side-by-side table: label -> (T, picks/min, jerk, tick jerk)."""
    block = stdout.split(f"=== {cell}:")[1].split("\n=== ")[0]
    head = block.index("\nplanner ") + 1  # the table's header line (an error above may name a planner)
    rows = {}
    for line in block[head:].splitlines()[1:4]:
        m = re.match(r"(.+?)\s+(\d+\.\d{5})\s+(\d+\.\d)\s+(\d+)\s+(\d+)$", line)
        assert m is not None, line
        rows[m.group(1)] = tuple(float(x) for x in m.groups()[1:])
    return rows


def limits_without_jerk(limits):
    return deltaph.JointLimits(limits.position, limits.velocity, limits.acceleration)


@pytest.mark.parametrize("cell", deltaph.paper.NAMES)
@pytest.mark.slow
def test_cycle_times_equal_the_planners_called_directly(demo, cell):
    stdout, _ = demo
    cfg = deltaph.paper.cell(cell)
    free = deltaph.plan_time_optimal(cfg.task, cfg.robot, limits_without_jerk(cfg.limits))
    capped = deltaph.plan_time_optimal(
        cfg.task, cfg.robot, deltaph.JointLimits(cfg.limits.position, cfg.limits.velocity, cfg.limits.acceleration, jerk=JERK)
    )
    try:
        paper_t = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, method="bracket").duration
    except deltaph.InfeasibleError:  # the demo then plans at p1 = 0.5
        paper_t = deltaph.plan(cfg.task, 0.5).duration
    rows = planner_lines(stdout, cell)
    assert len(rows) == 3
    (paper_label, paper_row), (free_label, free_row), (capped_label, capped_row) = rows.items()
    assert paper_label.startswith("paper") and free_label.startswith("time-optimal, no jerk") and "jerk <= 8000" in capped_label
    for row, t in ((paper_row, paper_t), (free_row, free.duration), (capped_row, capped.duration)):
        assert row[0] == pytest.approx(t, abs=5.1e-6)
        assert row[1] == pytest.approx(60.0 / (2.0 * t), abs=0.051)  # there and back, no dwell
    # The time-optimal plans are faster than the paper's; the jerk limit costs time and holds.
    assert free_row[0] < capped_row[0] < paper_row[0]
    assert capped_row[2] <= JERK + 1 and capped_row[3] <= JERK + 1
    # Without a jerk limit the acceleration steps: between servo ticks that is far above the limit.
    assert free_row[3] > 5 * JERK


@pytest.mark.slow
def test_planner_figures_are_written(demo):
    pytest.importorskip("matplotlib")
    stdout, out = demo
    for cell in deltaph.paper.NAMES:
        path = out / f"{cell}_planners.png"
        assert path.stat().st_size > 20_000 and f"wrote {path}" in stdout


def test_path_speed_integrates_to_the_path_length():
    cfg = deltaph.paper.cell("case2")
    from deltaph.plots import path_speed

    traj = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits).trajectory
    s, sd = path_speed(traj, 4001)
    assert sd[0] == pytest.approx(0.0, abs=1e-9) and sd[-1] == pytest.approx(0.0, abs=1e-9)
    assert s[-1] == pytest.approx(traj.path_length, rel=1e-4) and np.all(np.diff(s) >= 0)


def test_joint_jerk_samples_against_the_exact_extremes():
    """Inside smooth pieces the tick differences approach the jerk: on the jerk-limited plan their
    peak stays under the limit and near the exact peak of joint_extremes."""
    cfg = deltaph.paper.cell("case2")
    from deltaph.plots import joint_jerk_samples

    limits = deltaph.JointLimits(cfg.limits.position, cfg.limits.velocity, cfg.limits.acceleration, jerk=JERK)
    traj = deltaph.plan_time_optimal(cfg.task, cfg.robot, limits).trajectory
    t, jerk = joint_jerk_samples(traj, cfg.robot, 1000.0)
    assert jerk.shape == (t.size, 3) and np.all(np.diff(t) > 0)
    ex = traj.joint_extremes(cfg.robot, 1000.0, None, True)
    exact = float(np.maximum(np.abs(ex.max[3]), np.abs(ex.min[3])).max())
    peak = float(np.abs(jerk).max())
    assert peak <= JERK * (1 + 1e-6) and peak == pytest.approx(exact, rel=0.02)


def test_plot_planners(tmp_path):
    pytest.importorskip("matplotlib")
    from deltaph.plots import plot_planners

    cfg = deltaph.paper.cell("case2")
    motions = {
        "paper": deltaph.plan(cfg.task, 0.5),
        "time-optimal": deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits).trajectory,
    }
    out = plot_planners(motions, cfg.robot, tmp_path / "p.png", jerk_limit=JERK, title="case2")
    assert out == tmp_path / "p.png" and out.stat().st_size > 20_000


def test_plan_writes_a_time_optimal_csv_and_json(tmp_path, cli):
    text = (ROOT / "examples" / "case2.toml").read_text().replace('method = "bracket"', 'method = "time-optimal"')
    cfg_path = tmp_path / "to.toml"
    cfg_path.write_text(text)
    r = cli("plan", cfg_path, "--csv", tmp_path / "o.csv", "--json", tmp_path / "o.json")
    assert r.returncode == 0, r.stderr
    cfg = deltaph.paper.cell("case2")
    opt = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits)
    summary = json.loads((tmp_path / "o.json").read_text())
    assert summary["kind"] == "time-optimal" and summary["inputs"]["p1"] is None
    assert summary["T_all"] == pytest.approx(opt.duration, rel=1e-9)
    assert "optimization" in summary and summary["limits_broken"] == []
    with open(tmp_path / "o.csv") as f:
        rows = [row for row in csv.reader(f) if not row[0].startswith("#")]
    t = np.array([float(row[0]) for row in rows[1:]])
    assert rows[0][0] == "t" and t.size == opt.trajectory.tick_count(1000.0)
    assert t[0] == 0.0 and t[-1] == pytest.approx(opt.duration, abs=1e-3)


def test_the_config_s_grid_reaches_the_time_optimal_plan(tmp_path, cli):
    """``[optimize] nodes`` is the grid ``deltaph plan`` plans on (its duration is
    ``plan_time_optimal(nodes=...)``'s, not the default grid's); a bad one is a config error naming
    the key."""
    text = (ROOT / "examples" / "case2.toml").read_text().replace('method = "bracket"', 'method = "time-optimal"\nnodes = 60')
    cfg_path = tmp_path / "to.toml"
    cfg_path.write_text(text)
    cfg = deltaph.load_config(cfg_path)
    assert cfg.optimize.nodes == 60
    r = cli("plan", cfg_path, "--json", tmp_path / "o.json")
    assert r.returncode == 0, r.stderr
    coarse = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits, nodes=60).duration
    fine = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits).duration
    assert json.loads((tmp_path / "o.json").read_text())["T_all"] == pytest.approx(coarse, rel=1e-9)
    assert abs(coarse / fine - 1.0) > 1e-6
    for bad in ("3", "2.5", "true", '"many"'):
        cfg_path.write_text(text.replace("nodes = 60", f"nodes = {bad}"))
        with pytest.raises(deltaph.ConfigError, match="optimize.nodes must be an integer in \\[8, 100000\\]"):
            deltaph.load_config(cfg_path)
    with pytest.raises(deltaph.InvalidInputError, match="nodes"):
        deltaph.OptimizeOptions(nodes=0)
