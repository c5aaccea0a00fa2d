"""Cross-check of the time-optimal planner (deltaph._core._plan_time_optimal) against TOPP-RA."""

from __future__ import annotations

import logging
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph import _core

ROOT = Path(__file__).resolve().parent.parent


def _toppra_duration(task: deltaph.PickPlace, robot: deltaph.DeltaRobot, v: float, a: float) -> float:
    ta = pytest.importorskip("toppra")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    # The door path as joint waypoints at uniform arc length (points from a no-jerk plan's samples).
    ref = _core._plan_time_optimal(task, robot, deltaph.JointLimits(position=3.0, velocity=1e3, acceleration=1e5), nodes=200)
    smp = ref.sample(np.linspace(0.0, ref.duration, 20001))
    s_all, p_all = np.asarray(smp.s), np.asarray(smp.p)
    keep = np.concatenate([[True], np.diff(s_all) > 1e-12])
    s = np.linspace(0.0, s_all[keep][-1], 1001)
    p = np.column_stack([np.interp(s, s_all[keep], p_all[keep][:, k]) for k in range(3)])
    path = ta.SplineInterpolator(s, robot.inverse(p))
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
    ours = _core._plan_time_optimal(cfg.task, cfg.robot, deltaph.JointLimits(position=3.0, velocity=v, acceleration=a))
    theirs = _toppra_duration(cfg.task, cfg.robot, v, a)
    assert abs(ours.duration / theirs - 1.0) < 0.01, (ours.duration, theirs)
    assert ours.bound == pytest.approx(ours.duration)


def test_jerk_limited_plan_samples_and_meets_its_limits() -> None:
    cfg = deltaph.load_config(ROOT / "examples" / "case2.toml")
    plan = _core._plan_time_optimal(
        cfg.task, cfg.robot, deltaph.JointLimits(position=3.0, velocity=3.0, acceleration=70.0, jerk=8000.0), nodes=150
    )
    assert plan.jerk_limited and plan.duration >= plan.bound
    ts = np.linspace(0.0, plan.duration, 2001)
    js = plan.joint_sample(ts)
    assert np.abs(js.omega).max() <= 3.0 * 1.005 and np.abs(js.alpha).max() <= 70.0 * 1.005
    assert np.abs(js.jerk).max() <= 8000.0 * 1.02
    smp = plan.sample(ts)
    assert smp.p.shape == (2001, 3) and smp.s.shape == (2001,)
    assert np.all(np.diff(smp.s) >= -1e-12)
    assert plan.binding["used"] <= 1.0 + 1e-9
