"""Cross-check of the time-optimal planner (deltaph.plan_time_optimal) against TOPP-RA."""

from __future__ import annotations

import logging
from pathlib import Path

import deltaph
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent


def _toppra_duration(task: deltaph.PickPlace, robot: deltaph.DeltaRobot, v: float, a: float) -> float:
    ta = pytest.importorskip("toppra")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    # The door path as joint waypoints at uniform arc length.
    door = task.path()
    s = np.linspace(0.0, door.length, 1001)
    path = ta.SplineInterpolator(s, robot.inverse(door.points(s)))
    inst = algo.TOPPRA(
        [constraint.JointVelocityConstraint(np.array([[-v, v]] * 3)), constraint.JointAccelerationConstraint(np.array([[-a, a]] * 3))],
        path,
        parametrizer="ParametrizeConstAccel",
        gridpoints=np.linspace(0.0, s[-1], 801),
    )
    return float(inst.compute_trajectory(0.0, 0.0).duration)


@pytest.mark.parametrize(("config", "v", "a"), [("case1.toml", 4.0, 70.0), ("case2.toml", 3.0, 70.0)])
def test_no_jerk_matches_toppra(config: str, v: float, a: float) -> None:
    pytest.importorskip("toppra")
    cfg = deltaph.load_config(ROOT / "examples" / config)
    ours = deltaph.plan_time_optimal(cfg.task, cfg.robot, deltaph.JointLimits(position=3.0, velocity=v, acceleration=a))
    theirs = _toppra_duration(cfg.task, cfg.robot, v, a)
    assert abs(ours.duration / theirs - 1.0) < 0.01, (ours.duration, theirs)
    assert ours.bound == pytest.approx(ours.duration)


def test_jerk_limited_plan_samples_and_meets_its_limits() -> None:
    cfg = deltaph.load_config(ROOT / "examples" / "case2.toml")
    plan = deltaph.plan_time_optimal(
        cfg.task, cfg.robot, deltaph.JointLimits(position=3.0, velocity=3.0, acceleration=70.0, jerk=8000.0), nodes=150
    )
    assert plan.jerk_limited and plan.duration >= plan.bound
    js = plan.trajectory.joint_trajectory(cfg.robot, 20_000.0, jerk=True)
    assert np.abs(js.omega).max() <= 3.0 * (1 + 1e-6) and np.abs(js.alpha).max() <= 70.0 * (1 + 1e-6)
    assert np.abs(js.jerk).max() <= 8000.0 * (1 + 1e-6)
    p, _, _ = plan.trajectory.sample(js.t)
    assert p.shape == (len(js), 3)
    assert plan.binding.ok and all(m.ok for m in plan.margins)


def test_a_velocity_only_override_is_planned_time_optimally():
    """A cell run at a low velocity limit (a commissioning override of the velocity alone, the
    acceleration and jerk limits kept): where every row but the speed's is loose, the jerk stage's
    first round once stopped the profile between two nodes, and the slowed paper plan, 1.8 times
    the motion without jerk, was returned. It is now a time-optimal plan within 6 % of it."""
    cfg = deltaph.paper.cell("case1")
    for v in (0.03, 0.01):
        lim = deltaph.JointLimits(position=1.2, velocity=v, acceleration=70.0, jerk=8000.0)
        slow = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim)
        free = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim.replace(jerk=None))
        assert slow.planner == "time-optimal", (v, slow.planner)
        assert free.duration <= slow.duration <= 1.06 * free.duration, (v, slow.duration, free.duration)
        assert slow.binding.used <= 1.0 + 1e-6


@pytest.mark.xfail(
    strict=True,
    reason="known gap (BENCHMARKS, 'A velocity-only override'): the tightenings after the first round cost 4-5 % "
    "where the jerk limit hardly matters",
)
def test_a_velocity_only_override_plans_near_its_time_without_jerk():
    """At 0.03 rad/s the jerk limit hardly matters: the plan should be within 1 % of the one
    without it. (An override of every limit alike plans the same motion slower: the next test.)"""
    cfg = deltaph.paper.cell("case1")
    lim = deltaph.JointLimits(position=1.2, velocity=0.03, acceleration=70.0, jerk=8000.0)
    slow = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim)
    free = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim.replace(jerk=None))
    assert slow.duration <= 1.01 * free.duration, (slow.duration, free.duration)


def test_an_override_of_every_limit_plans_the_same_motion_slower():
    """Limits v·k, a·k², j·k³ (a speed override) are the same problem in time scaled by 1/k: the
    plan's duration is the full-speed one over k, to the planner's own tolerances (its rounds stop
    on gains under 5e-4; measured 1e-5 at k = 0.3 and 0.01, 4e-4 at k = 0.001)."""
    cfg = deltaph.paper.cell("case1")
    full = deltaph.plan_time_optimal(cfg.task, cfg.robot, deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0, jerk=8000.0))
    for k in (0.3, 0.01):
        lim = deltaph.JointLimits(position=1.2, velocity=4.0 * k, acceleration=70.0 * k**2, jerk=8000.0 * k**3)
        r = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim)
        assert r.planner == "time-optimal" and abs(r.duration * k / full.duration - 1.0) <= 2e-4, (k, r.duration * k, full.duration)
