"""Small figures of merit computed from trajectories: joint travel and peaks, the path speed, the
joint jerk a drive sees, picks per minute."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from deltaph._core import DeltaRobot, Trajectory


def joint_travel(theta: ArrayLike) -> float:
    """F_joint of eq. (48): the summed absolute joint motion ``Σ_i Σ_j |θ_i,j+1 − θ_i,j|`` (rad).

    Args:
        theta: (N, 3) joint angles along the cycle (rad), e.g. ``JointTrajectory.theta``.

    Returns:
        F_joint (rad).

    Raises:
        InvalidInputError: ``theta`` is not of shape (N, 3).

    Examples:
        >>> round(deltaph.joint_travel([[0.0, 0.0, 0.0], [0.1, -0.2, 0.0], [0.0, 0.0, 0.3]]), 12)
        0.9
    """
    th = np.asarray(theta, dtype=np.float64)
    if th.ndim != 2 or th.shape[1] != 3:
        from deltaph._core import InvalidInputError

        raise InvalidInputError(f"theta must have shape (N, 3), got {th.shape}")
    return float(np.abs(np.diff(th, axis=0)).sum())


def peak_joint_rates(traj: Trajectory, robot: DeltaRobot, rate_hz: float = 1000.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-joint peak |θ̇| (rad/s) and |θ̈| (rad/s²) over the cycle, refined between samples.

    Args:
        traj: the ``Trajectory``.
        robot: the ``DeltaRobot`` that moves it.
        rate_hz: the controller rate the extremes are sampled at before refinement (Hz).

    Returns:
        (peak_velocity, peak_acceleration), two (3,) arrays indexed by joint (column 0 is joint 1).

    Raises:
        UnreachableError: a tick outside the workspace.

    Examples:
        >>> task = deltaph.PickPlace(pick=(-0.025, 0, -0.78), place=(0.025, 0, -0.775), clearance_z=-0.75,
        ...                          transition=0.03, vertical_accel=15.0, horizontal_accel=30.0)
        >>> w, a = deltaph.peak_joint_rates(deltaph.plan(task, 0.5), deltaph.DeltaRobot.paper())
        >>> [round(float(x), 2) for x in a]
        [88.5, 70.94, 70.94]
    """
    ex = traj.joint_extremes(robot, rate_hz)
    peak = np.maximum(np.abs(ex.max), np.abs(ex.min))
    return peak[1].copy(), peak[2].copy()


def path_speed(traj: Trajectory, samples: int = 2001) -> tuple[Any, Any]:
    """The path speed ṡ = |ṗ| (m/s) against the arc length s (m) at ``samples`` equally spaced times
    of ``traj``; s is the trapezoidal integral of ṡ from the start (it ends at ``traj.path_length``
    to the integration error). Works for every planner: the path is the same geometric curve, so ṡ
    is the TCP speed."""
    t = np.linspace(0.0, traj.duration, max(int(samples), 2))
    _, v, _ = traj.sample(t)
    sd = np.linalg.norm(v, axis=1)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (sd[1:] + sd[:-1]) * np.diff(t))])
    return s, sd


def joint_jerk_samples(traj: Trajectory, robot: DeltaRobot, rate_hz: float = 1000.0) -> tuple[Any, Any]:
    """The joint jerk a drive at ``rate_hz`` sees: (Δθ̈/Δt) between neighbouring ticks, (N − 1, 3)
    in rad/s³, at the tick midpoints (N − 1,). Inside smooth pieces this is the jerk to O(Δt²); a
    step in θ̈ (the bang-bang switches of a planner without a jerk limit) shows as a spike of
    height step·rate_hz, not as the infinity it is."""
    js = traj.joint_trajectory(robot, rate_hz)
    t, alpha = np.asarray(js.t), np.asarray(js.alpha)
    return 0.5 * (t[1:] + t[:-1]), np.diff(alpha, axis=0) / np.diff(t)[:, None]


def picks_per_minute(move_duration: float) -> float:
    """Picks per minute of a there-and-back cycle of two moves of ``move_duration`` s, no dwell."""
    return 60.0 / (2.0 * move_duration)
