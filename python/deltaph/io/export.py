"""CSV and JSON export of a planned cycle, and a ROS ``trajectory_msgs/JointTrajectory`` layout."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deltaph._core import (
    CartesianLimits,
    DeltaDynamics,
    DeltaRobot,
    InvalidInputError,
    JointLimits,
    JointTrajectory,
    Margin,
    Trajectory,
    cycle_steps,
)
from deltaph.analysis import joint_travel
from deltaph.io.drive import IDENTITY, DriveConvention, drive_arg
from deltaph.limits import margins

CSV_COLUMNS = [
    "t",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "ax",
    "ay",
    "az",
    "theta1",
    "theta2",
    "theta3",
    "omega1",
    "omega2",
    "omega3",
    "alpha1",
    "alpha2",
    "alpha3",
]
#: With dynamics, the motor torques (N·m) follow.
TORQUE_COLUMNS = ["tau1", "tau2", "tau3"]
#: The SI unit of each column, written as the ``# units:`` comment line above the header row.
UNITS = {
    **{c: "s" for c in ("t",)},
    **{c: "m" for c in ("x", "y", "z")},
    **{c: "m/s" for c in ("vx", "vy", "vz")},
    **{c: "m/s^2" for c in ("ax", "ay", "az")},
    **{f"theta{i}": "rad" for i in (1, 2, 3)},
    **{f"omega{i}": "rad/s" for i in (1, 2, 3)},
    **{f"alpha{i}": "rad/s^2" for i in (1, 2, 3)},
    **{f"tau{i}": "N*m" for i in (1, 2, 3)},
}


def units_line(columns: Sequence[str]) -> str:
    """``# units: t [s], x [m], ...`` for ``columns``: a comment line, so a parser that skips ``#``
    lines (``numpy.loadtxt``, pandas ``comment="#"``) reads the header row as before."""
    return "# units: " + ", ".join(f"{c} [{UNITS[c]}]" for c in columns)


def controller_table(
    traj: Trajectory,
    robot: DeltaRobot,
    rate_hz: float = 1000.0,
    dynamics: DeltaDynamics | None = None,
    drive: DriveConvention | None = None,
) -> np.ndarray:
    """The cycle at the controller rate: an (N, 19) array in the order of ``CSV_COLUMNS``, (N, 22)
    with the ``TORQUE_COLUMNS`` when ``dynamics`` is given (N = ceil(T_all · rate) + 1; SI units).
    With ``drive`` the joint columns are in that drive's convention (``deltaph.io.drive``)."""
    js = traj.joint_trajectory(robot, rate_hz, dynamics)
    p, v, a = traj.sample(js.t)
    d = drive or IDENTITY
    cols = [js.t, p, v, a, d.position(js.theta), d.rate(js.omega), d.rate(js.alpha)]
    if js.torque is not None:
        cols.append(d.rate(js.torque))
    return np.column_stack(cols)


def write_csv(
    path: str | Path,
    traj: Trajectory,
    robot: DeltaRobot,
    rate_hz: float = 1000.0,
    violations: Sequence[Margin] | None = None,
    dynamics: DeltaDynamics | None = None,
    drive: DriveConvention | None = None,
) -> int:
    """Writes the cycle at ``rate_hz`` as CSV: a ``# units:`` comment line, then the header row,
    then the data; returns the number of data rows. Joint columns are in ``drive``'s convention
    when given (a ``# drive:`` comment line then says which).

    With ``violations`` (the broken limits of a plan written on purpose) the file starts with a
    ``# WARNING`` comment line naming them. A ``# units:`` comment line precedes the header row.

    Columns: t (s); x, y, z (m); vx, vy, vz (m/s); ax, ay, az (m/s²); theta1-3 (rad); omega1-3
    (rad/s); alpha1-3 (rad/s²); with ``dynamics`` also tau1-3 (N·m). ⌈T_all·rate⌉ + 1 rows.

    Args:
        path: the CSV file to write.
        traj: the ``Trajectory``.
        robot: the ``DeltaRobot``.
        rate_hz: the controller rate (Hz).
        violations: the broken ``Margin``s of a plan written on purpose, or None.
        dynamics: a ``DeltaDynamics`` to add the torque columns.
        drive: a ``DriveConvention`` for the joint columns (applied at the edge), or None.

    Raises:
        UnreachableError: a tick outside the workspace. OSError: the file cannot be written.

    Examples:
        >>> import deltaph.paper
        >>> traj = deltaph.plan(deltaph.paper.cell("case2").task, 0.5)
        >>> deltaph.write_csv("case2.csv", traj, deltaph.DeltaRobot.paper(), 1000.0)
        304
    """
    table = controller_table(traj, robot, rate_hz, dynamics, drive)
    columns = CSV_COLUMNS + (TORQUE_COLUMNS if dynamics is not None else [])
    header = units_line(columns) + "\n" + ",".join(columns)
    if drive is not None and not drive.is_identity:
        header = (
            f"# drive: theta_drive = direction*theta + offset, direction = {list(drive.direction)}, offset = {list(drive.offset)} rad\n"
            + header
        )
    if violations:
        header = (
            f"# WARNING: this plan breaks {len(violations)} joint limit(s): " + "; ".join(m.describe() for m in violations) + "\n" + header
        )
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.10g")
    return len(table)


def to_joint_trajectory_msg(
    js: JointTrajectory, joint_names: Sequence[str] | None = None, drive: DriveConvention | None = None
) -> dict[str, Any]:
    """A dict in the layout of ROS ``trajectory_msgs/JointTrajectory`` (``joint_names``, ``points``
    with ``positions``, ``velocities``, ``accelerations``, ``effort`` and ``time_from_start`` as
    ``{"sec", "nanosec"}``), ready for a ROS 2 message constructor or ``rosidl`` YAML. The joint
    values are in ``drive``'s convention and named by ``joint_names`` (default: ``drive``'s names,
    "joint1".."joint3").

    Args:
        js: a ``JointTrajectory`` (from ``Trajectory.joint_trajectory``; with torques, ``effort`` is filled).
        joint_names: the three joint names, or None for ``drive``'s.
        drive: a ``DriveConvention``, or None for deltaph's own.

    Raises:
        InvalidInputError: ``joint_names`` does not name three joints (a ``ValueError``).
        TypeError: ``joint_names`` is a string.

    Examples:
        >>> import deltaph.paper
        >>> traj = deltaph.plan(deltaph.paper.cell("case2").task, 0.5)
        >>> msg = deltaph.to_joint_trajectory_msg(traj.joint_trajectory(deltaph.DeltaRobot.paper(), 1000.0))
        >>> len(msg["points"]), msg["points"][-1]["time_from_start"]
        (304, {'sec': 0, 'nanosec': 303000000})
    """
    if isinstance(joint_names, (str, bytes)):
        raise TypeError(f"joint_names must be a sequence of three strings, got the string {joint_names!r}")
    if joint_names is not None and len(joint_names) != 3:
        raise InvalidInputError(f"joint_names must name 3 joints, got {len(joint_names)}")
    d = drive_arg(drive, joint_names)
    joint_names = d.joint_names
    theta, omega, alpha = d.position(js.theta), d.rate(js.omega), d.rate(js.alpha)
    torque = None if js.torque is None else d.rate(js.torque)
    points = []
    for k, t in enumerate(np.asarray(js.t)):
        sec = int(math.floor(t))
        nanosec = int(round((t - sec) * 1e9))
        if nanosec >= 1_000_000_000:
            sec, nanosec = sec + 1, nanosec - 1_000_000_000
        points.append(
            {
                "positions": [float(x) for x in theta[k]],
                "velocities": [float(x) for x in omega[k]],
                "accelerations": [float(x) for x in alpha[k]],
                "effort": [] if torque is None else [float(x) for x in torque[k]],
                "time_from_start": {"sec": sec, "nanosec": nanosec},
            }
        )
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}, "joint_names": list(joint_names), "points": points}


def _steps(traj: Trajectory) -> list[dict[str, Any]] | None:
    """A cycle's steps (``cycle_steps``) as plain data: name, kind, start, duration, and for a move
    its planner ("paper" or "time-optimal"), pick and place; None for a single move."""
    if traj.kind != "cycle":
        return None
    out = []
    for st in cycle_steps(traj):
        d: dict[str, Any] = {"name": st.name, "kind": st.kind, "start": st.start, "duration": st.duration}
        if st.motion is not None:
            d |= {"planner": st.motion.kind, "pick": list(st.motion.task.pick), "place": list(st.motion.task.place)}
        else:
            d["at"] = st.at
        out.append(d)
    return out


def plan_summary(
    traj: Trajectory,
    robot: DeltaRobot,
    rate_hz: float = 1000.0,
    limits: JointLimits | None = None,
    result: Any = None,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
) -> dict[str, Any]:
    """The plan as plain data: inputs, case, phases, T_all, F_joint, joint extremes (torques too with
    ``dynamics``) and (with ``limits``) every margin, TCP limits (``tcp``) included, and the binding
    limit.

    Args:
        traj: the ``Trajectory``.
        robot: the ``DeltaRobot``.
        rate_hz: the controller rate (Hz) of F_joint and the extremes.
        limits: ``JointLimits`` for the margins, or None.
        result: the ``OptimizeResult`` that made ``traj``, or None.
        dynamics: a ``DeltaDynamics`` for the torque extremes, or None.
        tcp: a ``CartesianLimits`` checked with the joint limits, or None.

    Raises:
        UnreachableError: a tick outside the workspace.

    Examples:
        >>> import deltaph.paper
        >>> cfg = deltaph.paper.cell("case2")
        >>> s = deltaph.plan_summary(deltaph.plan(cfg.task, 0.5), cfg.robot, 1000.0, cfg.limits)
        >>> s["case"], round(s["T_all"], 5), len(s["limits_broken"]) > 0
        (2, 0.30282, True)
    """
    task = traj.task

    js = traj.joint_trajectory(robot, rate_hz)
    ex = traj.joint_extremes(robot, rate_hz, dynamics)
    out: dict[str, Any] = {
        "inputs": {
            "task": task.to_dict(),
            "robot": {
                "base_radius": robot.base_radius,
                "platform_radius": robot.platform_radius,
                "upper_arm": robot.upper_arm,
                "lower_arm": robot.lower_arm,
                "arm_angles": list(robot.arm_angles),
            },
            "p1": traj.p1,
            "p2": traj.p2,
            "rate_hz": rate_hz,
        },
        "case": traj.case,
        "T_all": traj.duration,
        "path_length": traj.path_length,
        "F_joint": joint_travel(js.theta),
        "speeds": None if traj.speeds is None else {"V_B": traj.speeds.v_b, "V_F": traj.speeds.v_f, "V_max": traj.speeds.v_max},
        "kind": traj.kind,
        "phases": [
            {
                "name": p.name,
                "kind": p.kind,
                "start_time": p.start_time,
                "duration": p.duration,
                "length": p.length,
                "start_speed": p.start_speed,
                "end_speed": p.end_speed,
                "start_point": list(p.start_point),
                "end_point": list(p.end_point),
            }
            for p in traj.phases
        ],
        "steps": _steps(traj),
        "extremes": {
            name: {
                "max": ex.max[q].tolist(),
                "t_max": ex.t_max[q].tolist(),
                "min": ex.min[q].tolist(),
                "t_min": ex.t_min[q].tolist(),
            }
            for q, name in enumerate(ex.quantities)
        },
    }
    if limits is not None:
        ms = margins(traj, robot, limits, rate_hz, dynamics, tcp)
        out["margins"] = [m.to_dict() for m in ms]
        out["binding"] = ms[0].to_dict()
        out["limits_broken"] = [m.to_dict() for m in ms if not m.ok]
    if result is not None and hasattr(result, "bound"):  # a TimeOptimalResult
        out["optimization"] = {
            "method": "time-optimal",
            "bound": result.bound,
            "lower_bound": result.lower_bound,
            "planner": result.planner,
            "iterations": result.iterations,
            "stretch": result.stretch,
            "wall_time": result.wall_time,
        }
    elif result is not None:
        out["optimization"] = {
            "method": result.method,
            "p1": result.p1,
            "limited_by": result.limited_by,
            "evaluations": result.evaluations,
            "wall_time": result.wall_time,
        }
    return out


def write_json(path: str | Path, summary: dict[str, Any], js: JointTrajectory | None = None, drive: DriveConvention | None = None) -> None:
    """Writes ``summary`` (from ``plan_summary``), with the ROS message under ``"joint_trajectory"``
    when ``js`` is given (in ``drive``'s convention and joint names).

    Args:
        path: the JSON file to write.
        summary: the dict of ``plan_summary``.
        js: a ``JointTrajectory`` to include as a ROS message, or None.
        drive: a ``DriveConvention``, or None.

    Raises:
        OSError: the file cannot be written.

    Examples:
        >>> import deltaph.paper
        >>> robot, traj = deltaph.DeltaRobot.paper(), deltaph.plan(deltaph.paper.cell("case2").task, 0.5)
        >>> deltaph.write_json("case2.json", deltaph.plan_summary(traj, robot), traj.joint_trajectory(robot))
    """
    doc = dict(summary)
    if js is not None:
        doc["joint_trajectory"] = to_joint_trajectory_msg(js, drive=drive)
    Path(path).write_text(json.dumps(doc, indent=2), encoding="utf-8")
