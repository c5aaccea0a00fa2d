"""The paper's plan beside the time-optimal planner on one cell: each planner's cycle time, picks
per minute and peak joint jerk (``deltaph demo`` prints them as a table)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deltaph._core import DeltaphError, DeltaRobot, JointLimits, PickPlace, Trajectory, plan_time_optimal
from deltaph.analysis import joint_jerk_samples, picks_per_minute

__all__ = ["PlannerRow", "planner_row", "planner_rows"]


@dataclass(frozen=True)
class PlannerRow:
    """One planner's motion on a demo cell: ``duration`` (s), ``picks_per_minute`` (there and back,
    no dwell: ``deltaph.study.picks_per_minute``), ``peak_jerk`` the largest |θ⃛| over the joints
    inside the motion's smooth pieces (exact extremes, ``joint_extremes(..., jerk=True)``) and
    ``peak_tick_jerk`` the largest |Δθ̈/Δt| between neighbouring servo ticks (which also sees the
    steps of θ̈ a planner without a jerk limit makes); ``error`` why the planner gave no motion."""

    label: str
    trajectory: Trajectory | None
    duration: float = float("nan")
    picks_per_minute: float = float("nan")
    peak_jerk: float = float("nan")
    peak_tick_jerk: float = float("nan")
    error: str | None = None


def planner_row(label: str, traj: Trajectory, robot: DeltaRobot, rate: float) -> PlannerRow:
    """The figures of :class:`PlannerRow` for ``traj``."""
    ex = traj.joint_extremes(robot, rate, None, True)
    peak = float(np.maximum(np.abs(ex.max[3]), np.abs(ex.min[3])).max())
    _, tick = joint_jerk_samples(traj, robot, rate)
    return PlannerRow(label, traj, traj.duration, picks_per_minute(traj.duration), peak, float(np.abs(tick).max()))


def planner_rows(
    paper_traj: Trajectory, paper_label: str, task: PickPlace, robot: DeltaRobot, limits: JointLimits, rate: float, jerk: float
) -> list[PlannerRow]:
    """The paper's plan and ``plan_time_optimal`` without a jerk limit and with ``jerk`` (rad/s³)
    on the same task and velocity/acceleration limits, side by side."""
    free = limits.replace(jerk=None)
    capped = limits.replace(jerk=jerk)
    rows = [planner_row(paper_label, paper_traj, robot, rate)]
    for label, lim in (("time-optimal, no jerk limit", free), (f"time-optimal, jerk <= {jerk:g}", capped)):
        try:
            opt = plan_time_optimal(task, robot, lim)
        except DeltaphError as e:
            rows.append(PlannerRow(label, None, error=f"{type(e).__name__}: {e}"))
            continue
        if opt.planner != "time-optimal":
            label = f"{label} ({opt.planner})"
        rows.append(planner_row(label, opt.trajectory, robot, rate))
    return rows
