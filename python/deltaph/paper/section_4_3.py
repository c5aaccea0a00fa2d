"""The seed paper's Section 4.3 comparison (Figs. 14-16), rebuilt.

The paper compares its door path with the two methods of its ref. [4] (Su, Cheng, Wang, Liang,
Zheng & Zhang) in one scenario: pick (−140, 0, −780) mm, place (140, 0, −780) mm, w = 280 mm,
h1 = h2 = 50 mm (the height of the path's top above the pick and place points), and a 40 mm
partition at (−139.1, 0, −780) mm. Both methods of ref. [4] hit the partition; the door path clears
it. The paper prints neither ref. [4]'s equations nor its timing, so the two baselines here are
documented reconstructions from the paper's description and figure captions:

(a) :class:`PhCornerMotion`, "the trajectory planning method based on PH curves in [4]" (Fig. 14):
    the path A → C → E → G with no vertical strokes. The quintic PH corner transitions (eq. 14-20,
    the same symmetric corner as the door path's) *start at the pick and place points*: the first
    leaves A vertically with both legs h1 (its control polygon's corner is the point H above A at
    the top height, m = k = h1), a straight top follows, and the second corner arrives at G
    vertically with legs h2. Assumed timing: one rest-to-rest quintic (3-4-5) law over the whole
    arc length L, s(τ) = L(10τ³ − 15τ⁴ + 6τ⁵), with its duration set so the peak tangential
    acceleration 10√3/3 · L/T² equals ``path_accel``.

(b) :class:`SuperpositionMotion`, "vertical and horizontal motion superposition in [4]" (Fig. 15):
    a vertical rise of h1, a horizontal move of w and a vertical descent of h2, each a rest-to-rest
    3-4-5 law with its peak acceleration at ``vertical_accel`` or ``horizontal_accel``, added. The
    horizontal move starts when the rise is the fraction ``overlap`` (default 1/2) of its duration
    under way, and the descent is timed symmetrically: the horizontal move ends when the descent
    is the same fraction under way. So the part leaves the pick point on a slanted curve.

(c) the door path: ``Cell.task`` derives clearance_z from the partition (its top, −740 mm, for a
    point part and margin 0), the corner legs are h1 − j1 = 10 mm so the top is at the same height
    as the baselines', and ``deltaph.plan`` times it (the paper's laws, vertical 15 and horizontal
    30 m/s², p1 = 0.5 unless given).

The partition's other dimensions are not in the paper (it is a red line in Figs. 14-16). Here it is
a thin wall across the motion: x from −139.1 to −138.1 mm (1 mm thick, on the place side of the
given point so that the pick point itself is free), y from −100 to 100 mm, z from −780 to −740 mm.

Each baseline is a timed motion with ``duration`` and ``sample(times) -> (p, v, a)`` (platform
positions in m, SI units), so ``Cell.clearance`` and ``Cell.check`` take it like a ``Trajectory``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from deltaph._core import Box, Cell, ClearanceReport, DeltaRobot, DoorPath, InvalidInputError, plan

F64 = NDArray[np.float64]
Vec = Sequence[float] | F64

#: Peak of s''(τ) of the 3-4-5 law s = 10τ³ − 15τ⁴ + 6τ⁵ (at τ = 1/2 ± √3/6): 10√3/3.
QUINTIC_PEAK_ACCEL = 10.0 * math.sqrt(3.0) / 3.0


class Motion(Protocol):
    """What ``Cell.clearance`` and the plots take: a duration and batch sampling."""

    @property
    def duration(self) -> float: ...

    def sample(self, times: Vec) -> tuple[F64, F64, F64]: ...


def _quintic(tau: F64) -> tuple[F64, F64, F64]:
    """The rest-to-rest 3-4-5 law and its first two τ-derivatives, clamped to τ ∈ [0, 1]."""
    t = np.clip(tau, 0.0, 1.0)
    inside = (tau > 0.0) & (tau < 1.0)
    s = t**3 * (10.0 - 15.0 * t + 6.0 * t * t)
    ds = np.where(inside, 30.0 * t * t * (1.0 - t) ** 2, 0.0)
    dds = np.where(inside, 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t), 0.0)
    return s, ds, dds


def _duration_for(distance: float, accel: float) -> float:
    """The duration of a 3-4-5 move over ``distance`` whose peak acceleration is ``accel``."""
    if not (distance > 0.0 and math.isfinite(distance)):
        raise InvalidInputError(f"the move's distance must be finite and > 0, got {distance} m")
    if not (accel > 0.0 and math.isfinite(accel)):
        raise InvalidInputError(f"the acceleration must be finite and > 0, got {accel} m/s²")
    return math.sqrt(QUINTIC_PEAK_ACCEL * distance / accel)


class _Frame:
    """The vertical plane through pick and place: (ξ, z) ↦ (pick.xy + ξ·dir, z)."""

    def __init__(self, pick: Vec, place: Vec) -> None:
        self.pick = np.asarray(pick, dtype=float)
        self.place = np.asarray(place, dtype=float)
        d = self.place[:2] - self.pick[:2]
        self.w = float(np.hypot(d[0], d[1]))
        if not self.w > 0.0:
            raise InvalidInputError("pick and place are at the same horizontal position; the comparison needs a horizontal move")
        self.dir = d / self.w

    def lift(self, xi: F64, z: F64) -> F64:
        """(N,) ξ and z to (N, 3) points."""
        return np.column_stack([self.pick[0] + xi * self.dir[0], self.pick[1] + xi * self.dir[1], z])

    def lift_vector(self, dxi: F64, dz: F64) -> F64:
        return np.column_stack([dxi * self.dir[0], dxi * self.dir[1], dz])


class PhCornerMotion:
    """Baseline (a), ref. [4]'s PH-curve method as reconstructed here (see the module docstring):
    PH corners starting at the pick and place points, no vertical strokes, one 3-4-5 law over the
    path. ``h1``, ``h2``: the top's height above pick and place (the corners' legs), m."""

    name = "PH corners from the pick and place points (ref. [4], Fig. 14)"

    def __init__(self, pick: Vec, place: Vec, h1: float = 0.05, h2: float = 0.05, path_accel: float = 30.0) -> None:
        # The core's door geometry (eq. 14-20) with zero-length strokes.
        self.path = DoorPath.corners(tuple(map(float, pick)), tuple(map(float, place)), h1, h2)
        self.path_length = self.path.length
        self._duration = _duration_for(self.path_length, path_accel)

    @property
    def duration(self) -> float:
        return self._duration

    def sample(self, times: Vec) -> tuple[F64, F64, F64]:
        t = np.asarray(times, dtype=float)
        s, ds, dds = _quintic(t / self._duration)
        length = self.path_length
        sv, v, a = s * length, ds * length / self._duration, dds * length / self._duration**2
        p, d1, d2 = self.path.states(sv)
        return p, v[:, None] * d1, a[:, None] * d1 + (v * v)[:, None] * d2


class SuperpositionMotion:
    """Baseline (b), ref. [4]'s vertical and horizontal motion superposition as reconstructed here
    (see the module docstring): rise h1, move w, descend h2, each a 3-4-5 law, the horizontal one
    starting ``overlap`` of the way through the rise."""

    name = "vertical and horizontal motion superposition (ref. [4], Fig. 15)"

    def __init__(
        self,
        pick: Vec,
        place: Vec,
        h1: float = 0.05,
        h2: float = 0.05,
        vertical_accel: float = 15.0,
        horizontal_accel: float = 30.0,
        overlap: float = 0.5,
    ) -> None:
        self.frame = f = _Frame(pick, place)
        if not (0.0 <= overlap <= 1.0):
            raise InvalidInputError(f"overlap must be in [0, 1] (the part of the rise before the horizontal move starts), got {overlap}")
        if abs(float(f.pick[2]) + h1 - (float(f.place[2]) + h2)) > 1e-9:
            raise InvalidInputError(f"h1 = {h1} and h2 = {h2} m must give one top height: pick z + h1 = place z + h2")
        self.h1, self.h2, self.overlap = h1, h2, overlap
        self.t_up = _duration_for(h1, vertical_accel)
        self.t_down = _duration_for(h2, vertical_accel)
        self.t_move = _duration_for(f.w, horizontal_accel)
        self.move_start = overlap * self.t_up
        # The horizontal move ends when the descent is `overlap` of its duration under way.
        self.down_start = self.move_start + self.t_move - overlap * self.t_down
        self._duration = max(self.down_start + self.t_down, self.t_up, self.move_start + self.t_move)

    @property
    def duration(self) -> float:
        return self._duration

    def sample(self, times: Vec) -> tuple[F64, F64, F64]:
        t = np.asarray(times, dtype=float)
        su, dsu, ddsu = _quintic(t / self.t_up)
        sd, dsd, ddsd = _quintic((t - self.down_start) / self.t_down)
        sm, dsm, ddsm = _quintic((t - self.move_start) / self.t_move)
        f = self.frame
        z = f.pick[2] + self.h1 * su - self.h2 * sd
        vz = self.h1 * dsu / self.t_up - self.h2 * dsd / self.t_down
        az = self.h1 * ddsu / self.t_up**2 - self.h2 * ddsd / self.t_down**2
        xi, vxi, axi = f.w * sm, f.w * dsm / self.t_move, f.w * ddsm / self.t_move**2
        return f.lift(xi, z), f.lift_vector(vxi, vz), f.lift_vector(axi, az)


@dataclass(frozen=True)
class MethodResult:
    """One method of the comparison: its motion, cycle time (s), minimum clearance to the partitions
    (m; negative = penetration depth, the shortest translation that frees the part), the partition
    it collides with (None if clear), the full report, and ``vertical_gap``: the least height of the
    part's bottom above the closest partition's top while the part is over that partition's
    footprint (m, sampled at 20 000 points; negative = the path passes through the partition that
    far below its top; None if the part never passes over it)."""

    name: str
    motion: Motion
    cycle_time: float
    min_clearance: float
    collided_partition: int | None
    report: ClearanceReport
    vertical_gap: float | None


@dataclass(frozen=True)
class ComparisonResult:
    """The Section 4.3 scenario: the cell and the three methods."""

    cell: Cell
    pick: tuple[float, float, float]
    place: tuple[float, float, float]
    h1: float
    h2: float
    ph_corners: MethodResult
    superposition: MethodResult
    door_path: MethodResult

    @property
    def methods(self) -> tuple[MethodResult, MethodResult, MethodResult]:
        """The three methods: (a) PH corners of ref. [4], (b) superposition of ref. [4], (c) the door path."""
        return (self.ph_corners, self.superposition, self.door_path)

    def table(self) -> str:
        """A plain-text table: method, cycle time, minimum clearance, collision."""
        rows = [f"{'method':<74} {'T [s]':>8} {'min clearance [mm]':>19} {'over the top [mm]':>18}  collides"]
        for m in self.methods:
            hit = "no" if m.collided_partition is None else f"partition {m.collided_partition}"
            gap = "-" if m.vertical_gap is None else f"{1e3 * m.vertical_gap:.3f}"
            rows.append(f"{m.name:<74} {m.cycle_time:8.4f} {1e3 * m.min_clearance:19.3f} {gap:>18}  {hit}")
        return "\n".join(rows)


#: The paper's partition, as assumed here (see the module docstring): a 1 mm wall across the move.
PAPER_PARTITION = ((-0.1391, -0.100, -0.780), (-0.1381, 0.100, -0.740))


def _vertical_gap(motion: Motion, cell: Cell, partition: int, samples: int = 20000) -> float | None:
    """The least (part bottom − partition top) over the samples where the part's footprint overlaps
    the partition's (sampled), or None."""
    box = cell.partitions[partition]
    p, _, _ = motion.sample(np.linspace(0.0, motion.duration, samples))
    carried = cell.part_at((0.0, 0.0, 0.0))
    lo, hi = np.asarray(p) + np.asarray(carried.min), np.asarray(p) + np.asarray(carried.max)
    over = np.all((lo[:, :2] <= np.asarray(box.max[:2])) & (hi[:, :2] >= np.asarray(box.min[:2])), axis=1)
    if not over.any():
        return None
    return float((lo[over, 2] - box.max[2]).min())


def _result(name: str, motion: Motion, cell: Cell, rate_hz: float) -> MethodResult:
    report = cell.clearance(motion, rate_hz)
    v = report.violation
    closest = report.closest
    return MethodResult(
        name=name,
        motion=motion,
        cycle_time=float(motion.duration),
        min_clearance=report.min_distance,
        collided_partition=None if v is None else v.partition,
        report=report,
        vertical_gap=None if closest is None else _vertical_gap(motion, cell, closest.partition),
    )


def compare_section_4_3(
    pick: Sequence[float] = (-0.140, 0.0, -0.780),
    place: Sequence[float] = (0.140, 0.0, -0.780),
    h1: float = 0.050,
    h2: float = 0.050,
    partitions: Sequence[Box] | None = None,
    part: Box | None = None,
    tool_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
    margin: float = 0.0,
    vertical_accel: float = 15.0,
    horizontal_accel: float = 30.0,
    p1: float = 0.5,
    overlap: float = 0.5,
    robot: DeltaRobot | None = None,
    rate_hz: float = 1000.0,
) -> ComparisonResult:
    """Runs the paper's Section 4.3 scenario (defaults) or a variant: the two baselines of ref. [4]
    and the door path, each checked against the partitions with ``Cell.clearance`` at ``rate_hz``.

    The door path's clearance_z comes from ``Cell.task`` and its corner legs are
    ``h1 − (clearance_z − pick z)``, so all three paths top out at the same height. ``robot``
    (default the paper's) checks the door path's reachability in ``deltaph.plan``. The baselines'
    path acceleration is ``horizontal_accel`` (baseline a) and their component accelerations
    ``vertical_accel``/``horizontal_accel`` (baseline b). Expected with the defaults: both baselines
    collide with the partition, the door path clears it (by 0.9 mm, its horizontal distance).

    Args:
        pick: A (m).
        place: G (m).
        h1: the path's top above the pick point (m).
        h2: the path's top above the place point (m).
        partitions: the obstacles (``Box``, m); default the paper's 40 mm wall.
        part: the carried part in the tool frame (m), as ``Cell``'s.
        tool_offset: the TCP relative to the platform centre (m).
        margin: the clearance asked for (m).
        vertical_accel: the vertical accelerations (m/s²).
        horizontal_accel: the horizontal and baseline (a)'s path acceleration (m/s²).
        p1: the door path's speed ratio.
        overlap: baseline (b)'s overlap fraction.
        robot: the ``DeltaRobot`` (default the paper's).
        rate_hz: the rate of the clearance checks (Hz).

    Returns:
        A ``ComparisonResult`` (``ph_corners``, ``superposition``, ``door_path``: ``MethodResult`` each; ``table()``).

    Raises:
        InvalidInputError: partitions that need a clearance line above pick z + h1 (raise h1).

    Examples:
        >>> res = deltaph.paper.compare_section_4_3()
        >>> [m.collided_partition is None for m in res.methods]
        [False, False, True]
    """
    if partitions is None:
        partitions = [Box(min=PAPER_PARTITION[0], max=PAPER_PARTITION[1])]
    cell = Cell(list(partitions), part=part, tool_offset=tool_offset, margin=margin)
    a = (float(pick[0]), float(pick[1]), float(pick[2]))
    g = (float(place[0]), float(place[1]), float(place[2]))
    line = cell.clearance_line(a, g)
    transition = a[2] + h1 - line.clearance_z
    if not transition > 0.0:
        raise InvalidInputError(
            f"the partitions need clearance_z = {line.clearance_z} m, at or above the top pick z + h1 = {a[2] + h1} m: "
            f"raise h1 above {line.clearance_z - a[2]} m"
        )
    task = cell.task(a, g, transition=transition, vertical_accel=vertical_accel, horizontal_accel=horizontal_accel)
    door = plan(task, p1=p1, robot=robot if robot is not None else DeltaRobot.paper())
    ph = PhCornerMotion(a, g, h1=h1, h2=h2, path_accel=horizontal_accel)
    sup = SuperpositionMotion(a, g, h1=h1, h2=h2, vertical_accel=vertical_accel, horizontal_accel=horizontal_accel, overlap=overlap)
    return ComparisonResult(
        cell=cell,
        pick=a,
        place=g,
        h1=h1,
        h2=h2,
        ph_corners=_result(PhCornerMotion.name, ph, cell, rate_hz),
        superposition=_result(SuperpositionMotion.name, sup, cell, rate_hz),
        door_path=_result("door path with PH corners above the clearance line (this paper, Fig. 16)", door, cell, rate_hz),
    )
