"""The time-optimal planner through the public API: plan_time_optimal, its Trajectory, config and CLI."""

from pathlib import Path

import deltaph
import deltaph.cli
import numpy as np
import pytest
from conftest import limits_with
from deltaph import paper

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def plans(cell):
    return {j: deltaph.plan_time_optimal(cell.task, cell.robot, limits_with(cell, j)) for j in (None, 8000.0, 2000.0)}


def test_every_limit_holds_on_the_exact_extremes(cell, plans):
    for jerk, r in plans.items():
        ms = r.trajectory.margins(cell.robot, limits_with(cell, jerk))
        assert all(m.used <= 1.0 + 1e-9 for m in ms), (jerk, r.binding.describe())
        assert r.binding.used == pytest.approx(1.0, abs=2e-2)  # some limit binds: it is time-optimal


def test_faster_than_the_paper_and_never_faster_than_the_bound(cell, plans):
    paper_opt = deltaph.optimize_p1(cell.task, cell.robot, cell.limits, method="bracket")
    for r in plans.values():
        assert r.duration >= r.bound * (1 - 1e-9)
        assert r.duration < paper_opt.duration
        # No motion beats the lower bound, this one included; without jerk it is the TOPP time
        # on a finer grid, within 0.5 % of the verified TOPP-RA profile.
        assert r.lower_bound <= r.duration
    assert plans[None].lower_bound == pytest.approx(plans[None].bound, rel=5e-3)
    # A tighter jerk limit never shortens the cycle, nor lowers the bound.
    assert plans[None].duration <= plans[8000.0].duration <= plans[2000.0].duration
    assert plans[None].lower_bound < plans[8000.0].lower_bound < plans[2000.0].lower_bound


def test_the_trajectory_has_the_paper_interface(cell, plans):
    traj = plans[8000.0].trajectory
    assert traj.kind == "time-optimal" and traj.p1 is None and traj.speeds is None
    js = traj.joint_trajectory(cell.robot, 1000.0)
    assert len(js) == traj.tick_count(1000.0)
    buf = np.zeros(10)
    s = traj.stream(cell.robot, 0.001)
    k = 0
    while s.next_into(buf):
        assert np.allclose(buf[1:4], js.theta[k], atol=1e-12)
        k += 1
    assert k == len(js)
    # At rest with zero acceleration at both ends; on the task's pick and place points.
    for t, point in ((0.0, cell.task.pick), (traj.duration, cell.task.place)):
        p, v, a = traj.at_time(t)
        assert np.allclose(p, point, atol=1e-12) and np.allclose(v, 0, atol=1e-12) and np.allclose(a, 0, atol=1e-9)
    assert [ph.name for ph in traj.phases][0] == "A-B"


def test_jerk_limited_acceleration_is_continuous(cell, plans):
    traj = plans[2000.0].trajectory
    ts = np.linspace(0.0, traj.duration, 20_001)
    _, _, a = traj.sample(ts)
    _, _, alpha = cell.robot.joint_motion(*traj.sample(ts))
    h = ts[1] - ts[0]
    # Bounded jerk: by the mean value theorem no acceleration step between neighbouring samples
    # exceeds jerk·h, at the planner's guarantee (1 + 1e-6) plus rounding.
    assert np.abs(np.diff(alpha, axis=0)).max() <= 2000.0 * h * (1.0 + 1e-6) + 1e-9
    assert np.abs(np.diff(a, axis=0)).max() < 1.0


def test_cli_plans_time_optimal_from_the_config(tmp_path, cli):
    text = (ROOT / "examples" / "case2.toml").read_text()
    text = text.replace('method = "bracket"', 'method = "time-optimal"').replace(
        "acceleration = 70.0", "acceleration = 70.0\njerk = 8000.0"
    )
    cfg = tmp_path / "c.toml"
    cfg.write_text(text + "\n[tcp_limits]\nacceleration = 50.0\n")
    r = cli("plan", cfg, "--csv", tmp_path / "o.csv")
    assert r.returncode == 0, r.stderr
    assert "time-optimal" in r.stdout and (tmp_path / "o.csv").exists()


def test_never_slower_than_the_papers_optimum_even_on_tight_corners():
    """The 25/305/25 mm move (5 mm strokes under 20 mm corners), where the jerk stage alone settles
    on a slow profile: with the jerk limit at the paper optimum's own peak jerk, the result is never
    slower than that optimum, and every limit holds."""
    cfg = paper.cell("case1")
    task = deltaph.PickPlace(
        pick=(-0.1525, 0.0, -0.8),
        place=(0.1525, 0.0, -0.8),
        clearance_z=-0.795,
        transition=0.02,
        vertical_accel=15.0,
        horizontal_accel=30.0,
    )
    best = deltaph.optimize_p1(task, cfg.robot, cfg.limits, method="bracket")
    ex = best.trajectory.joint_extremes(cfg.robot, jerk=True)
    peak = float(np.maximum(np.abs(ex.max[3]), np.abs(ex.min[3])).max())
    limits = limits_with(cfg, peak * (1 + 1e-6))
    opt = deltaph.plan_time_optimal(task, cfg.robot, limits)
    assert opt.duration <= best.duration * (1 + 1e-9)
    assert all(m.used <= 1.0 + 1e-9 for m in opt.margins), opt.binding.describe()


@pytest.mark.parametrize("jerk", [None, 8000.0])
def test_result_margins_are_the_exact_margins_of_its_trajectory(jerk):
    """plan_time_optimal takes its margins from the planner's final exact extremes; they equal a
    fresh deltaph.margins of the returned trajectory."""
    cfg = deltaph.paper.cell("case2")
    lim = cfg.limits.replace(jerk=jerk)
    res = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim)
    fresh = deltaph.margins(res.trajectory, cfg.robot, lim, 1000.0)
    assert res.planner == "time-optimal"
    key = {(m.quantity, m.joint, m.side): m for m in fresh}
    assert len(res.margins) == len(fresh) == len(key)
    for a in res.margins:
        b = key[(a.quantity, a.joint, a.side)]
        assert a.value == pytest.approx(b.value, rel=1e-7, abs=1e-12) and a.phase == b.phase
    assert [m.used for m in res.margins] == sorted((m.used for m in res.margins), reverse=True)


def test_tcp_limits_hold_whichever_motion_is_returned(tmp_path):
    """Case 2 at jerk 8000 with a TCP speed limit of 0.3 m/s: the returned motion (time-optimal or
    the slowed paper plan) keeps it on a 100 kHz resample, its margins report it, and `deltaph
    plan` exports it with the TCP limit in its JSON margins and nothing broken."""
    import json

    cfg = paper.cell("case2")
    lim = cfg.limits.replace(jerk=8000.0)
    tcp = deltaph.CartesianLimits(speed=0.3)
    res = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim, tcp=tcp)
    ts = np.arange(0.0, res.duration, 1e-5)
    _, v, _ = res.trajectory.sample(ts)
    assert np.linalg.norm(v, axis=1).max() <= 0.3 * (1 + 1e-6)
    speed = next(m for m in res.margins if m.quantity == "tcp_speed")
    assert speed.joint is None and speed.ok and speed.used > 0.99
    assert res.duration >= res.lower_bound
    text = (ROOT / "examples" / "case2.toml").read_text().replace('method = "bracket"', 'method = "time-optimal"')
    text = text.replace("acceleration = 70.0", "acceleration = 70.0\njerk = 8000.0")
    path = tmp_path / "c.toml"
    path.write_text(text + "\n[tcp_limits]\nspeed = 0.3\n")
    out = tmp_path / "o.json"
    assert deltaph.cli.main(["plan", str(path), "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["limits_broken"] == []
    assert any(m["quantity"] == "tcp_speed" and m["used"] <= 1 + 1e-6 for m in summary["margins"])
    assert summary["T_all"] >= summary["optimization"]["lower_bound"]


@pytest.mark.parametrize("transition", [1e-3, 5e-4, 3e-4, 2e-4, 1e-4])
def test_tiny_corners_with_a_jerk_limit_are_planned(transition):
    """The smallest reproducer of the refusals: every corner from 0.1 to 1 mm plans within its
    limits, between its lower bound and twice it."""
    robot = deltaph.DeltaRobot.paper()
    lim = deltaph.JointLimits(position=1.5, velocity=3, acceleration=70, jerk=8000)
    task = deltaph.PickPlace(
        pick=(-0.1, 0, -0.8), place=(0.1, 0, -0.8), clearance_z=-0.79, transition=transition, vertical_accel=15, horizontal_accel=30
    )
    res = deltaph.plan_time_optimal(task, robot, lim)
    assert all(m.ok for m in res.margins)
    assert res.lower_bound <= res.duration < 2 * res.lower_bound


def test_phase_index_indexes_the_phases_of_a_time_optimal_move(plans):
    # A time-optimal move has one phase per door segment but hundreds of grid pieces.
    traj = plans[2000.0].trajectory
    phases = traj.phases
    assert len(traj.breakpoints) > 10 * len(phases)
    for t in np.linspace(0.0, traj.duration, 997):
        ph = phases[traj.phase_index(t)]
        assert ph.start_time - 1e-12 <= t <= ph.start_time + ph.duration + 1e-12, (t, ph.name)
