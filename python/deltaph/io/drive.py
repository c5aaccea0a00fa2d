"""Drive conventions: the joint zero, sign and names a servo drive expects, applied at the edge.

deltaph's own convention (``rust/kinematics.rs``, eq. 2): joint ``i``'s angle θ_i is the upper arm's
angle measured **downward from the base plane** (z = 0): θ_i = 0 with the upper arm horizontal,
pointing outward along its arm direction φ_i, and θ_i > 0 with the elbow below the base plane.
A drive may count from another zero or turn the other way. ``DriveConvention`` maps deltaph's
joint values onto the drive's:

    θ_drive = direction · θ + offset,   θ̇_drive = direction · θ̇,   θ̈_drive = direction · θ̈,
    τ_drive = direction · τ

per joint (``direction`` +1 or −1, ``offset`` in rad). It is applied only where setpoints leave
deltaph (CSV export, the ROS message, ``DriveStream``), never inside the planner: limits,
optimisation and checks all work in deltaph's convention.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from deltaph._core import DeltaRobot, InvalidInputError, JointStream, Trajectory

__all__ = ["DriveConvention", "DriveStream", "IDENTITY"]


@dataclass(frozen=True)
class DriveConvention:
    """Per-joint ``offset`` (rad) and ``direction`` (+1/−1) of a drive, and the ``joint_names``
    exported to ROS. Validated on construction; the default is deltaph's own convention."""

    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: tuple[int, int, int] = (1, 1, 1)
    joint_names: tuple[str, str, str] = ("joint1", "joint2", "joint3")

    def __post_init__(self) -> None:
        for name in ("offset", "direction", "joint_names"):
            v = getattr(self, name)
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
                raise TypeError(f"{name} must be a sequence of three, got {type(v).__name__} {v!r}")
        off, dirs, names = tuple(self.offset), tuple(self.direction), tuple(self.joint_names)
        if len(off) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in off):
            raise InvalidInputError(f"offset must be three finite numbers (rad), got {self.offset!r}")
        if len(dirs) != 3 or not all(d in (1, -1) and not isinstance(d, bool) for d in dirs):
            raise InvalidInputError(f"direction must be three of +1 or -1, got {self.direction!r}")
        if len(names) != 3 or not all(isinstance(n, str) and n for n in names) or len(set(names)) != 3:
            raise InvalidInputError(f"joint_names must be three distinct non-empty strings, got {self.joint_names!r}")
        object.__setattr__(self, "offset", tuple(float(x) for x in off))
        object.__setattr__(self, "direction", tuple(int(d) for d in dirs))
        object.__setattr__(self, "joint_names", names)

    @property
    def is_identity(self) -> bool:
        """True when the drive counts as deltaph does."""
        return self.offset == (0.0, 0.0, 0.0) and self.direction == (1, 1, 1)

    def position(self, theta: np.ndarray) -> np.ndarray:
        """Joint angles (..., 3) in the drive's convention."""
        return np.asarray(theta, float) * np.asarray(self.direction, float) + np.asarray(self.offset)

    def rate(self, x: np.ndarray) -> np.ndarray:
        """A joint rate, acceleration or torque (..., 3) in the drive's convention (sign only)."""
        return np.asarray(x, float) * np.asarray(self.direction, float)

    def position_from_drive(self, theta_drive: np.ndarray) -> np.ndarray:
        """The inverse of ``position``: drive angles back to deltaph's."""
        return (np.asarray(theta_drive, float) - np.asarray(self.offset)) * np.asarray(self.direction, float)

    def rate_from_drive(self, x: np.ndarray) -> np.ndarray:
        """The inverse of ``rate``."""
        return self.rate(x)

    def stream(self, traj: Trajectory, robot: DeltaRobot, dt: float = 0.001) -> DriveStream:
        """``traj.stream(robot, dt)`` with every tick in this convention."""
        return DriveStream(traj.stream(robot, dt), self)


IDENTITY = DriveConvention()

_Three = tuple[float, float, float]


class DriveStream:
    """A ``JointStream`` whose ticks are in a drive's convention: iterate for ``(t, θ, θ̇, θ̈)``
    tuples, or ``next_into(buf)`` for the 10-value layout of ``JointStream.next_into``. ``extend``,
    ``reset``, ``dt``, ``tick``, ``remaining`` and ``len`` are the wrapped stream's."""

    def __init__(self, stream: JointStream, drive: DriveConvention) -> None:
        self._s, self.drive = stream, drive
        self._d = np.asarray(drive.direction, float)
        self._o = np.asarray(drive.offset, float)

    def __iter__(self) -> Iterator[tuple[float, _Three, _Three, _Three]]:
        return self

    def __next__(self) -> tuple[float, _Three, _Three, _Three]:
        t, th, om, al = next(self._s)
        d, o = self.drive.direction, self.drive.offset
        return (
            t,
            (d[0] * th[0] + o[0], d[1] * th[1] + o[1], d[2] * th[2] + o[2]),
            (d[0] * om[0], d[1] * om[1], d[2] * om[2]),
            (d[0] * al[0], d[1] * al[1], d[2] * al[2]),
        )

    def next_into(self, out: np.ndarray) -> bool:
        """Writes the next tick (drive convention) into ``out`` (float64, 10); False when done."""
        if not self._s.next_into(out):
            return False
        out[1:4] *= self._d
        out[1:4] += self._o
        out[4:7] *= self._d
        out[7:10] *= self._d
        return True

    def extend(self, move: Trajectory, dwell: float | None = None) -> None:
        """``JointStream.extend``."""
        self._s.extend(move, dwell)

    def reset(self) -> None:
        """Back to the first tick."""
        self._s.reset()

    @property
    def dt(self) -> float:
        return self._s.dt

    @property
    def tick(self) -> int:
        return self._s.tick

    @property
    def remaining(self) -> int:
        return self._s.remaining

    def __len__(self) -> int:
        return len(self._s)


def drive_arg(drive: DriveConvention | None, joint_names: Sequence[str] | None = None) -> DriveConvention:
    """``drive`` (default: deltaph's convention) with ``joint_names`` overriding its names."""
    d = drive or IDENTITY
    if joint_names is not None:
        if isinstance(joint_names, (str, bytes)) or not hasattr(joint_names, "__iter__"):
            raise TypeError(f"joint_names must be a sequence of three strings, got {type(joint_names).__name__} {joint_names!r}")
        names = tuple(joint_names)
        if len(names) != 3:
            raise InvalidInputError(f"joint_names must name 3 joints, got {len(names)}: {names!r}")
        d = DriveConvention(d.offset, d.direction, (names[0], names[1], names[2]))
    return d
