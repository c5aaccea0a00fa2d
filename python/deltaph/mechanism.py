"""The mechanism as line segments: where a Delta robot's links are for given joint angles, and the
exact distance between two sets of segments.

One home for the links' geometry (eq. 2 of the paper: the elbow is the base joint plus
``r_f (cos φ cos θ, sin φ cos θ, −sin θ)``), used by the 3-D view (:mod:`deltaph.view.scene`) and
by the line's check that neighbouring stations keep clear of each other (:mod:`deltaph.line`).
A link is its centreline; its thickness is the caller's margin.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from deltaph._core import DeltaRobot

F64 = NDArray[np.float64]

#: The links, in the order :func:`segments` returns them: the upper arms (base joint to elbow),
#: the forearms (elbow to platform joint, the parallelogram's centreline) and the platform's edges
#: (between its joints).
LINKS = ("arm 1", "arm 2", "arm 3", "forearm 1", "forearm 2", "forearm 3", "platform 1-2", "platform 2-3", "platform 3-1")


def joints(robot: DeltaRobot, theta: Any, platform: Any, origin: Any = (0.0, 0.0, 0.0)) -> tuple[F64, F64, F64]:
    """The base joints (3, 3), elbows (M, 3, 3) and platform joints (M, 3, 3) (m; arm index second)
    for joint angles ``theta`` (M, 3) rad and platform centres ``platform`` (M, 3) m in the robot's
    base frame, shifted by ``origin`` (where the base is)."""
    theta = np.asarray(theta, dtype=float).reshape(-1, 3)
    p = np.asarray(platform, dtype=float).reshape(-1, 3)
    o = np.asarray(origin, dtype=float)
    phi = np.asarray(robot.arm_angles)
    d = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(3)])  # (3 arms, 3)
    c, s = np.cos(theta), np.sin(theta)  # (M, 3 arms)
    base = robot.base_radius * d + o
    elbows = base[None, :, :] + robot.upper_arm * np.stack([c * d[None, :, 0], c * d[None, :, 1], -s], axis=2)
    platform_joints = p[:, None, :] + o + robot.platform_radius * d[None, :, :]
    return base, elbows, platform_joints


def segments(robot: DeltaRobot, theta: Any, platform: Any, origin: Any = (0.0, 0.0, 0.0)) -> tuple[F64, F64]:
    """The links of :data:`LINKS` as segments: their start and end points, each (M, 9, 3) (m)."""
    base, elbows, pj = joints(robot, theta, platform, origin)
    m = elbows.shape[0]
    start = np.concatenate([np.broadcast_to(base, (m, 3, 3)), elbows, pj], axis=1)
    end = np.concatenate([elbows, pj, np.roll(pj, -1, axis=1)], axis=1)
    return start, end


def segment_distance(p0: Any, p1: Any, q0: Any, q1: Any) -> F64:
    """The exact distance between segments ``p0``-``p1`` and ``q0``-``q1`` (arrays of points, (..., 3),
    broadcast against each other): the distance between their :func:`closest_points`."""
    cp, cq = closest_points(p0, p1, q0, q1)
    return np.asarray(np.linalg.norm(cp - cq, axis=-1), dtype=float)


def closest_points(p0: Any, p1: Any, q0: Any, q1: Any) -> tuple[F64, F64]:
    """The closest points of segments ``p0``-``p1`` and ``q0``-``q1`` (each (..., 3), broadcast), by
    minimising over both parameters, each clamped to its segment (Ericson, *Real-Time Collision
    Detection*, 5.1.9), degenerate and parallel segments included."""
    p0, p1, q0, q1 = (np.asarray(x, dtype=float) for x in (p0, p1, q0, q1))
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a = np.einsum("...i,...i", d1, d1)
    e = np.einsum("...i,...i", d2, d2)
    f = np.einsum("...i,...i", d2, r)
    c = np.einsum("...i,...i", d1, r)
    b = np.einsum("...i,...i", d1, d2)
    tiny = 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = a * e - b * b
        # s on the first segment from the lines' closest points (any s when parallel: 0).
        s = np.where(denom > 1e-12 * np.maximum(a * e, tiny), np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        s = np.where(a > tiny, s, 0.0)
        # t on the second for that s (0 on a point), then s again where t was clamped or the
        # second segment is a point.
        t = np.where(e > tiny, (b * s + f) / e, 0.0)
        t_c = np.clip(t, 0.0, 1.0)
        again = (t != t_c) | (e <= tiny)
        s = np.where(a > tiny, np.where(again, np.clip((t_c * b - c) / a, 0.0, 1.0), s), 0.0)
    return p0 + s[..., None] * d1, q0 + t_c[..., None] * d2
