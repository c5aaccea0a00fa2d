"""The lower bound that lets plan_time_optimal skip the paper fallback (issue 10): the paper's plan
at the upper p1 bound is never slower than the paper's optimum slowed to the jerk limit, and the
fallback is skipped only when that bound proves it cannot win."""

import deltaph
import numpy as np
import pytest
from conftest import limits_with
from deltaph.optimize import OptimizeOptions, _line_phase_jerk_floor, _paper_fallback

HI = OptimizeOptions(method="bracket").bounds[1]


def test_the_paper_cycle_time_falls_with_p1(cell):
    lo, hi = OptimizeOptions(method="bracket").bounds
    d = np.array([deltaph.plan(cell.task, p).duration for p in np.linspace(lo, hi, 97)])
    assert np.all(np.diff(d) < 0.0)


def floor_bound(cell, jerk):
    top = deltaph.plan(cell.task, HI)
    return max(1.0, float(np.max(_line_phase_jerk_floor(top, cell.robot) / jerk)) ** (1.0 / 3.0)) * top.duration


def test_the_line_phase_jerk_floor_is_below_the_exact_peak(cell):
    for p1 in (0.1, 0.46, 1.0, HI):
        traj = deltaph.plan(cell.task, p1)
        ex = traj.joint_extremes(cell.robot, 1000.0, None, True)
        peak = np.maximum(np.abs(ex.max[3]), np.abs(ex.min[3]))
        floor = _line_phase_jerk_floor(traj, cell.robot)
        assert np.all(floor > 0.0) and np.all(floor <= peak * (1.0 + 1e-9))
        # The line phases do not depend on p1: the same floor for every p1.
        np.testing.assert_allclose(floor, _line_phase_jerk_floor(deltaph.plan(cell.task, HI), cell.robot), rtol=1e-9)


@pytest.mark.parametrize("jerk", [8000.0, 2000.0, 500.0])
def test_the_fallback_is_never_faster_than_the_bound(cell, jerk):
    fb = _paper_fallback(cell.task, cell.robot, limits_with(cell, jerk), None)
    assert fb is not None
    assert fb[0] >= deltaph.plan(cell.task, HI).duration * (1.0 - 1e-12)
    assert fb[0] >= floor_bound(cell, jerk) * (1.0 - 1e-9)
    # The same plan as the paper's own optimiser, only slower (the jerk stretch is ≥ 1).
    assert fb[0] >= deltaph.optimize_p1(cell.task, cell.robot, cell.limits, method="bracket").duration * (1.0 - 1e-9)


@pytest.mark.parametrize("jerk", [8000.0, 500.0])
def test_the_fallback_is_skipped_only_when_it_cannot_win(cell, jerk):
    lim = limits_with(cell, jerk)
    bound = floor_bound(cell, jerk)
    assert _paper_fallback(cell.task, cell.robot, lim, None, beat=bound * (1.0 - 1e-5)) is None
    fb = _paper_fallback(cell.task, cell.robot, lim, None, beat=bound * 1.001)
    assert fb is None or fb[0] >= bound * (1.0 - 1e-9)


def test_plan_time_optimal_is_never_slower_than_the_fallback(cell):
    for jerk in (8000.0, 2000.0):
        lim = limits_with(cell, jerk)
        opt = deltaph.plan_time_optimal(cell.task, cell.robot, lim)
        fb = _paper_fallback(cell.task, cell.robot, lim, None)
        assert fb is not None and opt.duration <= fb[0] * (1.0 + 1e-12)
