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
