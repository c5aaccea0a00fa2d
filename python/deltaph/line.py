"""A packaging line: several Delta stations along one infeed belt, parts arriving at random, who
picks what, and what is missed.

Coordinates are the line's (m): each station's robot has its base at ``Station.origin``; its place,
start and the parts are given in line coordinates and turned into the robot's base frame here (a
translation: every robot of a line hangs level, axes parallel to the line's). Times are the line's
clock (s). Each pick is planned by :func:`deltaph.plan_intercept` from where and when the station's
last job ended, so every station's motion keeps its limits on exact extremes and clears its cell.

A part is offered to the stations in an order the ``strategy`` gives; the first that can pick it
claims it (so no part is claimed twice), and a part that no station can reach in time is missed,
with every station's reason:

- ``"first-come"``: upstream first (stations sorted by how far along the belt their origin is);
  adding a station downstream never misses more parts on the same arrivals while no part is
  refused for clearance (below: the upstream stations' choices do not change, the new one only
  takes what they left);
- ``"nearest"``: every station plans the part, the earliest pick wins (the most planning);
- ``"share"``: the station furthest below its share of the picks so far (``Line.shares``, load
  percentages as vendors' controllers use) first, then the others upstream first. Adding a station
  changes every share, so a share line can miss more with a station more.

Stations reach into each other's space. With ``Line.avoid_collisions`` (the default) a station
does not take a part whose move would bring its links within ``Line.link_clearance`` of another
station's planned motion or of where it stands (the part goes on to the next station; the
first-come promise then holds only while no part is refused so). Every simulation reports how
close every two stations came (``LineResult.clearances``, :class:`StationClearance`).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from deltaph import _core, mechanism
from deltaph._core import (
    CartesianLimits,
    Cell,
    Conveyor,
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    InvalidTaskError,
    JointLimits,
    Part,
    Trajectory,
    plan_intercept,
)

#: The strategies a line shares its parts by (see the module docs).
STRATEGIES = ("first-come", "nearest", "share")
#: Most parts one simulation plans (each is one to N interception plans).
MAX_PARTS = 100_000
#: The rate (Hz) at which a line's check of its stations against each other samples the mechanisms.
CLEARANCE_RATE_HZ = 1000.0
#: Intervals per block of the check's pruning by bounding boxes (see ``_pair_clearance``), and
#: samples of one station's links held at once (bounds the check's memory on long simulations).
_CLEARANCE_BLOCK = 50
_CLEARANCE_WINDOW = 20_000

Point = tuple[float, float, float]
F64 = NDArray[np.float64]


def _point(value: Sequence[float], what: str) -> Point:
    try:
        x, y, z = (float(v) for v in value)
    except (TypeError, ValueError) as e:
        raise InvalidInputError(f"{what} must be three numbers (x, y, z) in m, got {value!r}") from e
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise InvalidInputError(f"{what} must be finite, got {value!r}")
    return (x, y, z)


def _minus(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _plus(a: Sequence[float], b: Point) -> Point:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@dataclass(frozen=True, kw_only=True)
class Station:
    """One robot of a line: its base at ``origin`` (line coordinates, m), its limits, where it
    places (a point in line coordinates, or a moving ``Part`` such as a tray slot on an outfeed
    belt, also in line coordinates) and its door path (``clearance_z``, ``transition`` in the
    robot's base frame, as for every plan). ``start`` is where it waits at time 0 (line
    coordinates; default over its place). ``method="paper"`` times each move with the paper's
    phase laws and needs ``vertical_accel`` and ``horizontal_accel`` (m/s², and ``p1``, default
    0.5); ``nodes`` is the time-optimal planner's grid (None: its default, 300). The rest as
    :func:`deltaph.plan_intercept`."""

    robot: DeltaRobot
    limits: JointLimits
    place: Sequence[float] | Part
    clearance_z: float
    transition: float
    origin: Sequence[float] = (0.0, 0.0, 0.0)
    grip: float = 0.05
    release: float = 0.0
    start: Sequence[float] | None = None
    method: str = "time-optimal"
    p1: float | None = None
    vertical_accel: float | None = None
    horizontal_accel: float | None = None
    nodes: int | None = None
    tcp: CartesianLimits | None = None
    dynamics: DeltaDynamics | None = None
    cell: Cell | None = None
    window: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.robot, DeltaRobot):
            raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(self.robot).__name__}")
        if not isinstance(self.limits, JointLimits):
            raise TypeError(f"limits must be a deltaph.JointLimits, got {type(self.limits).__name__}")
        _point(self.origin, "origin")
        if not isinstance(self.place, Part):
            _point(self.place, "place")
        if self.start is not None:
            _point(self.start, "start")
        if self.method not in ("time-optimal", "paper"):
            raise InvalidInputError(f'method must be "time-optimal" or "paper", got {self.method!r}')
        if self.method == "paper" and self.nodes is not None:
            raise InvalidInputError('nodes is the time-optimal planner\'s grid: a station with method="paper" takes none')
        if self.method == "paper" and (self.vertical_accel is None or self.horizontal_accel is None):
            # Else every pick would fail alike and every part be reported missed.
            raise InvalidInputError(
                'method="paper" times each move with the paper\'s phase laws: give the station vertical_accel and '
                "horizontal_accel (m/s²), as for plan()"
            )

    def local(self, p: Sequence[float]) -> Point:
        """A point of the line in the robot's base frame."""
        return _minus(_point(p, "point"), _point(self.origin, "origin"))

    def local_part(self, part: Part) -> Part:
        """A part (or moving place) of the line in the robot's base frame."""
        return Part(position=self.local(part.position), time=part.time, conveyor=part.conveyor)

    def local_place(self) -> Part | Point:
        """The place in the robot's base frame (a point, or a moving ``Part``)."""
        return self.local_part(self.place) if isinstance(self.place, Part) else self.local(self.place)

    def local_start(self) -> Point:
        """Where the robot waits at time 0, in its base frame (default: over its place)."""
        if self.start is not None:
            return self.local(self.start)
        place = self.local_place()
        return place.at(0.0) if isinstance(place, Part) else place


@dataclass(frozen=True)
class PartResult:
    """What became of one part: ``picked_by`` (station index, or None when missed), when it was
    picked and placed (s, the line's clock), for a missed part every station's ``reason``, and the
    stations that could have picked it but did not, as their move would have come within
    ``link_clearance`` of another station (``refused_by``, with ``avoid_collisions``)."""

    index: int
    part: Part
    picked_by: int | None
    pick_time: float | None
    place_time: float | None
    reason: str | None
    refused_by: tuple[int, ...] = ()


@dataclass(frozen=True)
class StationResult:
    """One station over a simulation: its jobs (``plan_intercept`` results, in its base frame and
    in order), the picks per minute (picks within the simulated ``duration``) and utilisation (the
    share of that time it moves, waits excluded), its worst limit use and its whole ``trajectory`` from t = 0 (None
    when it picked nothing)."""

    jobs: list[_core.InterceptResult]
    picks_per_minute: float
    utilisation: float
    worst_use: float
    trajectory: Trajectory | None


@dataclass(frozen=True)
class StationClearance:
    """How close the mechanisms of two stations (indices ``stations``) come over a simulation.

    Each mechanism is its links' centrelines (:data:`deltaph.mechanism.LINKS`: upper arms,
    forearms, platform edges) at the planned joint angles, sampled at :data:`CLEARANCE_RATE_HZ` over
    the simulated time (a station holds its last pose after its last job). ``distance`` (m) is the
    least distance between the two sets of segments at the samples, exact there, reached at
    ``time`` (s) between the ``links`` named (the first station's, the second's). Between two samples
    every point of a link moves at most as fast as its ends (an elbow at ``r_f |θ̇|``, a platform
    joint at the platform's speed), so the distance changes at most at the sum ``L`` of the two
    mechanisms' speeds, bounded on each interval by the larger end value plus ``h/2`` times the
    larger end acceleration; ``lower_bound = min over intervals of (d_k + d_k+1 − L·h)/2`` bounds the
    true distance (exact to first order in ``h``, as the partitions' chord error). The pair is
    ``clear`` when ``lower_bound`` is at least ``required``: :attr:`Line.link_clearance`, the links'
    thickness and a margin."""

    stations: tuple[int, int]
    distance: float
    lower_bound: float
    time: float
    links: tuple[str, str]
    required: float

    @property
    def clear(self) -> bool:
        """True when the two mechanisms keep at least ``required`` apart between the samples too."""
        return self.lower_bound >= self.required


@dataclass(frozen=True)
class LineResult:
    """A simulation: one ``PartResult`` per part (in the order given), one ``StationResult`` per
    station, the number of parts missed, the simulated duration (s) and, for every two stations
    whose mechanisms can reach each other, how close they came (``clearances``)."""

    parts: list[PartResult]
    stations: list[StationResult]
    missed: int
    duration: float
    clearances: list[StationClearance] = field(default_factory=list)

    @property
    def collisions(self) -> list[StationClearance]:
        """The pairs of stations that come closer than the line's ``link_clearance``."""
        return [c for c in self.clearances if not c.clear]

    @property
    def picks_per_minute(self) -> float:
        """Picks of the whole line (within the simulated time) per minute of it."""
        return sum(s.picks_per_minute for s in self.stations)

    @property
    def miss_rate(self) -> float:
        """Missed parts over all parts (0 when there were none)."""
        return self.missed / len(self.parts) if self.parts else 0.0


@dataclass
class _State:
    time: float = 0.0
    point: Point = (0.0, 0.0, 0.0)
    velocity: Point = (0.0, 0.0, 0.0)
    jobs: list[_core.InterceptResult] = field(default_factory=list)


@dataclass(frozen=True)
class Line:
    """Stations along one ``infeed`` belt, sharing its parts by ``strategy`` (``"first-come"``,
    ``"nearest"``, ``"share"`` with ``shares``: one load fraction per station, normalised here),
    keeping ``link_clearance`` (m) between any two stations' links when ``avoid_collisions``."""

    infeed: Conveyor
    stations: Sequence[Station]
    strategy: str = "first-come"
    shares: Sequence[float] | None = None
    #: The least distance (m) between the link centrelines of two stations that counts as clear:
    #: the links' radii plus a margin (see :class:`StationClearance`).
    link_clearance: float = 0.05
    #: True: a station does not take a part whose move would come closer than ``link_clearance``
    #: to another station's planned motion (the part goes to the next station, or is missed with
    #: that reason). False: the stations plan as if alone, and ``LineResult.collisions`` says where
    #: they would meet.
    avoid_collisions: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.infeed, Conveyor):
            raise TypeError(f"infeed must be a deltaph.Conveyor, got {type(self.infeed).__name__}")
        if not self.stations or not all(isinstance(s, Station) for s in self.stations):
            raise InvalidInputError("stations must be a non-empty list of deltaph.Station")
        if self.strategy not in STRATEGIES:
            raise InvalidInputError(f"strategy = {self.strategy!r} is not one of {', '.join(STRATEGIES)}")
        if self.strategy == "share":
            if self.shares is None or len(self.shares) != len(self.stations):
                raise InvalidInputError("strategy='share' needs shares: one load fraction per station (e.g. [0.5, 0.5])")
            if not all(isinstance(x, (int, float)) and math.isfinite(x) and x > 0 for x in self.shares):
                raise InvalidInputError(f"shares must be positive numbers, got {list(self.shares)!r}")
        c = self.link_clearance
        if isinstance(c, bool) or not (isinstance(c, (int, float)) and math.isfinite(c) and c >= 0):
            raise InvalidInputError(f"link_clearance must be a distance >= 0 in m (the links' radii plus a margin), got {c!r}")
        if not isinstance(self.avoid_collisions, bool):
            raise InvalidInputError(f"avoid_collisions must be True or False, got {self.avoid_collisions!r}")

    def with_infeed(self, infeed: Conveyor) -> Line:
        """The same line on another belt (a sweep's belt speed)."""
        return replace(self, infeed=infeed)

    def upstream_order(self) -> list[int]:
        """Station indices from upstream to downstream (along the belt's direction)."""
        d = self.infeed.direction
        return sorted(range(len(self.stations)), key=lambda i: sum(a * b for a, b in zip(self.stations[i].origin, d, strict=True)))

    def simulate(
        self, parts: Sequence[Part], duration: float | None = None, progress: Callable[[int, int], None] | None = None
    ) -> LineResult:
        """Plans every part's pick in the order they were seen (see the module docs for who gets
        it). ``duration`` (s) is the time the rates are over (default: the last release or the last
        part's time, whichever is later); ``progress(done, total)`` is called after each part."""
        parts = list(parts)
        if len(parts) > MAX_PARTS:
            raise InvalidInputError(f"{len(parts)} parts in one simulation (at most {MAX_PARTS}); simulate shorter runs")
        for i, p in enumerate(parts):
            if not isinstance(p, Part):
                raise TypeError(f"parts[{i}] must be a deltaph.Part, got {type(p).__name__}")
        states = [_State(point=s.local_start()) for s in self.stations]
        if self.avoid_collisions:
            self._check_start()
        order = sorted(range(len(parts)), key=lambda i: (parts[i].time, i))
        results: list[PartResult | None] = [None] * len(parts)
        upstream = self.upstream_order()
        shares = None if self.shares is None else np.asarray(self.shares, dtype=float) / float(np.sum(self.shares))
        for done, i in enumerate(order, start=1):
            part = parts[i]
            reasons: list[str] = []
            if self.strategy == "share":
                assert shares is not None
                picked = np.array([len(s.jobs) for s in states], dtype=float)
                total = max(1.0, picked.sum())
                lag = shares - picked / total
                first = int(np.argmax(lag))
                candidates = [first, *[k for k in upstream if k != first]]
            else:
                candidates = upstream
            best: tuple[int, _core.InterceptResult] | None = None
            refused: list[int] = []
            for k in candidates:
                job = self._try(k, part, states[k], reasons)
                if job is None:
                    continue
                if self.avoid_collisions and (why := self._collision(k, job, states)) is not None:
                    reasons.append(why)
                    refused.append(k)
                    continue
                if self.strategy != "nearest":
                    best = (k, job)
                    break
                if best is None or job.pick_time < best[1].pick_time:
                    best = (k, job)
            if best is None:
                results[i] = PartResult(i, part, None, None, None, "; ".join(reasons), tuple(refused))
            else:
                k, job = best
                st = states[k]
                st.time, st.point, st.velocity = job.end_time, job.end_point, job.end_velocity
                st.jobs.append(job)
                results[i] = PartResult(i, part, k, job.pick_time, job.place_time, None, tuple(refused))
            if progress is not None:
                progress(done, len(parts))
        out = [r for r in results if r is not None]
        ends = [s.time for s in states] + [p.time for p in parts]
        horizon = float(duration) if duration is not None else max([*ends, 0.0])
        if not (math.isfinite(horizon) and horizon > 0):
            raise InvalidInputError(f"duration must be a finite number of seconds > 0, got {duration!r}")
        stations = [self._station_result(s, horizon) for s in states]
        return LineResult(
            parts=out,
            stations=stations,
            missed=sum(1 for r in out if r.picked_by is None),
            duration=horizon,
            clearances=self.station_clearances(stations, horizon),
        )

    def station_clearances(self, stations: Sequence[StationResult], duration: float) -> list[StationClearance]:
        """How close every two stations come over ``[0, duration]`` (see :class:`StationClearance`),
        sampled at :data:`CLEARANCE_RATE_HZ`; pairs too far apart to meet, or whose links' bounding
        boxes stay more than ``link_clearance`` apart (between the samples too), are left out."""
        times = _clearance_times(0.0, duration)
        return self._pairs([_Track(s, r.jobs) for s, r in zip(self.stations, stations, strict=True)], times)

    def link_segments(self, result: LineResult, k: int, times: Sequence[float]) -> tuple[F64, F64]:
        """Station ``k``'s links (:data:`deltaph.mechanism.LINKS`) in ``result`` at ``times`` (s, the
        line's clock) as the clearance check sees them: their start and end points, each (M, 9, 3),
        in line coordinates (before its first job it stands at its start, after its last it holds
        the last pose)."""
        pts, _, _ = _Track(self.stations[k], result.stations[k].jobs).links(np.asarray(times, dtype=float))
        return pts[:, :9], pts[:, 9:]

    def _check_start(self) -> None:
        """Stations that stand too close at their start poses would refuse every part: say so."""
        for c in self._pairs([_Track(s, []) for s in self.stations], _clearance_times(0.0, 0.0)):
            if not c.clear:
                i, j = c.stations
                raise InvalidInputError(
                    f"stations {i} and {j} stand {1e3 * c.distance:.1f} mm apart at their start poses ({c.links[0]} / "
                    f"{c.links[1]}), closer than link_clearance = {1e3 * self.link_clearance:.1f} mm: move their origins apart "
                    "or start them elsewhere (Station.start)"
                )

    def _pairs(self, tracks: Sequence[_Track], times: F64) -> list[StationClearance]:
        """:class:`StationClearance` of every two of ``tracks`` (one per station) over ``times`` that
        come near each other."""
        blocks = [_Blocks.of(t, times) for t in tracks]
        out = []
        for i in range(len(blocks)):
            for j in range(i + 1, len(blocks)):
                if not _may_meet(self.stations[i], self.stations[j], self.link_clearance):
                    continue
                c = _pair_clearance((i, j), blocks[i], blocks[j], self.link_clearance)
                if c is not None:
                    out.append(c)
        return out

    def _collision(self, k: int, job: _core.InterceptResult, states: Sequence[_State]) -> str | None:
        """Why station ``k`` cannot take ``job`` (its motion would come closer than
        ``link_clearance`` to another station's planned motion), or None."""
        times = _clearance_times(job.start_time, job.end_time)
        mine = _Blocks.of(_Track(self.stations[k], [*states[k].jobs, job]), times)
        for j, st in enumerate(states):
            if j == k or not _may_meet(self.stations[k], self.stations[j], self.link_clearance):
                continue
            c = _pair_clearance((k, j), mine, _Blocks.of(_Track(self.stations[j], st.jobs), times), self.link_clearance)
            # 1 µm over: the line's own check, on the same samples, then finds it clear too.
            if c is not None and c.lower_bound < self.link_clearance + 1e-6:
                return (
                    f"station {k}: its move would come within {1e3 * max(c.lower_bound, 0.0):.1f} mm of station {j} "
                    f"({c.links[0]} / {c.links[1]} at t = {c.time:.3f} s; link_clearance {1e3 * self.link_clearance:.1f} mm)"
                )
        return None

    def _try(self, k: int, part: Part, st: _State, reasons: list[str]) -> _core.InterceptResult | None:
        s = self.stations[k]
        try:
            return plan_intercept(
                s.robot,
                s.local_part(part),
                place=s.local_place(),
                limits=s.limits,
                clearance_z=s.clearance_z,
                transition=s.transition,
                start=st.point,
                start_time=st.time,
                start_velocity=st.velocity,
                grip=s.grip,
                release=s.release,
                method=s.method,
                p1=s.p1,
                vertical_accel=s.vertical_accel,
                horizontal_accel=s.horizontal_accel,
                nodes=s.nodes,
                window=s.window,
                cell=s.cell,
                dynamics=s.dynamics,
                tcp=s.tcp,
            )
        except DeltaphError as e:
            if isinstance(e, InvalidInputError) and not isinstance(e, InvalidTaskError):
                # A bad argument of the station, not of this part: every part would fail alike.
                raise InvalidInputError(f"station {k}: {e}") from e
            reasons.append(f"station {k}: {e}")
            return None

    @staticmethod
    def _station_result(st: _State, horizon: float) -> StationResult:
        # Over the simulated time only: a job that ends after it counts up to it.
        busy = sum(max(0.0, min(j.end_time, horizon) - min(j.depart_time, horizon)) for j in st.jobs)
        trajectory = _core.cycle_of([j.trajectory for j in st.jobs], 0.0, st.jobs[0].start_time) if st.jobs else None
        return StationResult(
            jobs=list(st.jobs),
            picks_per_minute=60.0 * sum(1 for j in st.jobs if j.pick_time <= horizon) / horizon,
            utilisation=busy / horizon,
            worst_use=max((j.binding.used for j in st.jobs), default=0.0),
            trajectory=trajectory,
        )


@dataclass(frozen=True)
class _Track:
    """A station's motion on the line's clock: its jobs (contiguous, in order) from its start point
    (base frame); before the first it stands at the start, after the last it holds the last pose."""

    station: Station
    jobs: Sequence[_core.InterceptResult]

    def sample(self, times: F64) -> tuple[F64, F64, F64]:
        """Platform position, velocity and acceleration (M, 3) in the base frame at ``times``."""
        p = np.tile(np.asarray(self.station.local_start(), dtype=float), (len(times), 1))
        v, a = np.zeros_like(p), np.zeros_like(p)
        if not self.jobs:
            return p, v, a
        starts = np.array([j.start_time for j in self.jobs])
        which = np.searchsorted(starts, times, side="right") - 1
        for k in np.unique(which[which >= 0]):
            job = self.jobs[int(k)]
            m = which == k
            local = times[m] - job.start_time
            tr = job.trajectory
            pk, vk, ak = (np.asarray(x, dtype=float) for x in tr.sample(np.minimum(local, tr.duration)))
            held = local > tr.duration
            vk[held], ak[held] = 0.0, 0.0
            p[m], v[m], a[m] = pk, vk, ak
        return p, v, a

    def links(self, times: F64) -> tuple[F64, F64, F64]:
        """The link segments' end points (M, 18, 3: the starts of :data:`deltaph.mechanism.LINKS`,
        then their ends; line coordinates), a bound on how fast any point of them moves (M,) m/s,
        and on how fast that bound changes (M,) m/s² (see :class:`StationClearance`)."""
        r = self.station.robot
        p, v, a = self.sample(times)
        theta, omega, alpha = (np.asarray(x, dtype=float) for x in r.joint_motion(p, v, a))
        start, end = mechanism.segments(r, theta, p, self.station.origin)
        speed = np.maximum(r.upper_arm * np.abs(omega).max(axis=1), np.linalg.norm(v, axis=1))
        rate = np.maximum(r.upper_arm * np.abs(alpha).max(axis=1), np.linalg.norm(a, axis=1))
        return np.concatenate([start, end], axis=1), speed, rate


def _may_meet(a: Station, b: Station, clearance: float) -> bool:
    """False when two stations' links can never come within ``clearance``: every point of a
    robot's links is within ``R + r_f + r_e + r`` of its base horizontally (base joint, elbow, the
    forearm to the platform joint, the platform's edges)."""
    reach = [s.robot.base_radius + s.robot.upper_arm + s.robot.lower_arm + s.robot.platform_radius for s in (a, b)]
    return math.dist(a.origin[:2], b.origin[:2]) <= reach[0] + reach[1] + clearance


def _clearance_times(start: float, end: float) -> F64:
    """The check's samples covering ``[start, end]``: the line clock's multiples of
    ``1 / CLEARANCE_RATE_HZ`` from the last at or before ``start`` to the first at or after ``end``, so
    a job's check and the whole line's see the same samples."""
    lo = math.floor(start * CLEARANCE_RATE_HZ)
    hi = max(lo + 1, math.ceil(end * CLEARANCE_RATE_HZ))
    return np.arange(max(lo, 0), hi + 1) / CLEARANCE_RATE_HZ


@dataclass(frozen=True)
class _Blocks:
    """A track summarised over blocks of ``_CLEARANCE_BLOCK`` intervals of ``times`` (block ``c``
    holds samples ``starts[c]..ends[c]``): its links' bounding box per block (``lo``, ``hi``: (B, 3)),
    the most its links can move in any interval of the block (``reach``: (B,) m, the interval's
    speed bound times its length) and its links at the block's first sample (``pose``: (B, 54))."""

    track: _Track
    times: F64
    starts: NDArray[np.int64]
    ends: NDArray[np.int64]
    lo: F64
    hi: F64
    reach: F64
    pose: F64

    @staticmethod
    def of(track: _Track, times: F64) -> _Blocks:
        n = len(times)
        starts = np.arange(0, n - 1, _CLEARANCE_BLOCK)
        ends = np.minimum(starts + _CLEARANCE_BLOCK, n - 1)
        lo, hi, reach = np.empty((len(starts), 3)), np.empty((len(starts), 3)), np.empty(len(starts))
        pose = np.empty((len(starts), 54))
        # In windows of whole blocks, so that a long simulation is never held at once.
        per = max(1, _CLEARANCE_WINDOW // _CLEARANCE_BLOCK)
        for c0 in range(0, len(starts), per):
            c1 = min(len(starts), c0 + per)
            s0, s1 = int(starts[c0]), int(ends[c1 - 1])
            pts, speed, rate = track.links(times[s0 : s1 + 1])
            box_lo, box_hi = pts.min(axis=1), pts.max(axis=1)
            step = _interval_reach(speed, rate, np.diff(times[s0 : s1 + 1]))
            first = starts[c0:c1] - s0
            lo[c0:c1] = np.minimum(np.minimum.reduceat(box_lo, first), box_lo[ends[c0:c1] - s0])
            hi[c0:c1] = np.maximum(np.maximum.reduceat(box_hi, first), box_hi[ends[c0:c1] - s0])
            reach[c0:c1] = np.maximum.reduceat(step, first)
            pose[c0:c1] = pts[first].reshape(len(first), -1)
        return _Blocks(track, times, starts, ends, lo, hi, reach, pose)


def _interval_reach(speed: F64, rate: F64, h: F64) -> F64:
    """How far any point of a track's links can move in each interval (N − 1,) m: the larger end
    speed plus ``h/2`` times the larger end rate of change, times ``h`` (see :class:`StationClearance`)."""
    return (np.maximum(speed[:-1], speed[1:]) + 0.5 * h * np.maximum(rate[:-1], rate[1:])) * h


def _pair_clearance(pair: tuple[int, int], first: _Blocks, second: _Blocks, required: float) -> StationClearance | None:
    """:class:`StationClearance` of two summarised tracks on the same samples, or None when their
    blocks' bounding boxes stay more than ``required`` apart (between the samples too). Exact
    distances are computed only on the blocks whose boxes come within reach of ``required`` or of
    the least distance found; on the others the boxes' gap bounds the distance."""
    times = first.times
    gap = np.linalg.norm(np.maximum(0.0, np.maximum(second.lo - first.hi, first.lo - second.hi)), axis=1)
    gap_bound = gap - 0.5 * (first.reach + second.reach)
    near = gap_bound < required + 1e-3
    if not near.any():
        return None
    nb = len(gap)
    done = np.zeros(nb, dtype=bool)
    block_d, block_bound = np.full(nb, np.inf), np.full(nb, np.inf)
    block_at = np.zeros((nb, 2), dtype=np.int64)  # the sample and the link pair of each block's least distance

    def exact(blocks: NDArray[np.bool_]) -> None:
        todo = np.flatnonzero(blocks & ~done)
        # Blocks in which both stand still at the same poses as another such block (a station
        # waiting for parts) have its distances: one of each is computed.
        still = todo[(first.reach[todo] == 0.0) & (second.reach[todo] == 0.0)]
        twin = still[:0]
        if len(still) < 2:
            still = twin
        else:
            _, rep, inverse = np.unique(np.hstack([first.pose[still], second.pose[still]]), axis=0, return_index=True, return_inverse=True)
            twin = still[rep[inverse.ravel()]]
            todo = np.union1d(np.setdiff1d(todo, still), still[rep])
        per = max(1, _CLEARANCE_WINDOW // (4 * _CLEARANCE_BLOCK))
        for b0 in range(0, len(todo), per):
            batch = todo[b0 : b0 + per]
            spans = [(int(first.starts[c]), int(first.ends[c])) for c in batch]
            t = np.concatenate([times[s0 : s1 + 1] for s0, s1 in spans])
            pa, speed_a, rate_a = first.track.links(t)
            pb, speed_b, rate_b = second.track.links(t)
            dd = mechanism.segment_distance(pa[:, :9, None], pa[:, 9:, None], pb[:, None, :9], pb[:, None, 9:]).reshape(len(t), -1)
            k = np.argmin(dd, axis=1)
            d = dd[np.arange(len(t)), k]
            h = np.diff(t)
            slack = _interval_reach(speed_a, rate_a, h) + _interval_reach(speed_b, rate_b, h)
            at = 0
            for c, (s0, s1) in zip(batch, spans, strict=True):
                n = s1 - s0 + 1
                db, sb = d[at : at + n], slack[at : at + n - 1]  # the block's samples and its own intervals
                m = int(np.argmin(db))
                block_d[c], block_at[c] = db[m], (s0 + m, k[at + m])
                block_bound[c] = float(np.min(0.5 * (db[:-1] + db[1:] - sb)))
                at += n
            done[batch] = True
        for c, of in zip(still, twin, strict=True):
            block_d[c], block_at[c], block_bound[c] = block_d[of], (first.starts[c], block_at[of, 1]), block_bound[of]
            done[c] = True

    exact(near)
    while (more := (gap < block_d.min()) & ~done).any():
        exact(more)
    bound = float(np.min(np.where(done, block_bound, gap_bound)))
    c = int(np.argmin(block_d))
    names = mechanism.LINKS
    link_a, link_b = divmod(int(block_at[c, 1]), 9)
    d_min = float(block_d[c])
    return StationClearance(pair, d_min, min(bound, d_min), float(times[block_at[c, 0]]), (names[link_a], names[link_b]), float(required))


def arrivals(
    *,
    rate_per_min: float,
    start: Sequence[float],
    duration: float,
    conveyor: Conveyor,
    lateral: tuple[float, float] = (0.0, 0.0),
    seed: int | None = None,
) -> list[Part]:
    """Parts seen at ``start`` (line coordinates, m) shifted across the belt by a uniform offset
    in ``lateral`` (m, to the belt's left), at Poisson arrival times of ``rate_per_min`` parts a
    minute over ``[0, duration)`` s; the same ``seed`` gives the same parts."""
    if not (isinstance(rate_per_min, (int, float)) and math.isfinite(rate_per_min) and rate_per_min > 0):
        raise InvalidInputError(f"rate_per_min must be a positive number of parts a minute, got {rate_per_min!r}")
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a finite number of seconds > 0, got {duration!r}")
    expected = rate_per_min * duration / 60.0
    if expected > MAX_PARTS:
        raise InvalidInputError(f"{expected:.0f} parts expected (at most {MAX_PARTS}); lower the rate or the duration")
    lo, hi = (float(x) for x in lateral)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise InvalidInputError(f"lateral must be (low, high) in m with low <= high, got {lateral!r}")
    origin = _point(start, "start")
    rng = np.random.default_rng(seed)
    d = conveyor.direction
    left = (-d[1], d[0], 0.0)
    out: list[Part] = []
    t = float(rng.exponential(60.0 / rate_per_min))
    while t < duration:
        u = float(rng.uniform(lo, hi)) if hi > lo else lo
        out.append(Part(position=_plus(origin, (left[0] * u, left[1] * u, 0.0)), time=t, conveyor=conveyor))
        t += float(rng.exponential(60.0 / rate_per_min))
    return out


def read_detections(path: str | Path, conveyor: Conveyor) -> list[Part]:
    """Parts from a camera's detection CSV: a header ``time,x,y,z`` (s, m, line coordinates) and one
    row per part."""
    out: list[Part] = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = {"time", "x", "y", "z"} - set(reader.fieldnames or [])
        if missing:
            raise InvalidInputError(f"{path}: the detection CSV needs the columns time, x, y, z (missing {', '.join(sorted(missing))})")
        for n, row in enumerate(reader, start=2):
            try:
                t, x, y, z = (float(row[k]) for k in ("time", "x", "y", "z"))
            except (TypeError, ValueError) as e:
                raise InvalidInputError(f"{path}, line {n}: time, x, y, z must be numbers, got {row!r}") from e
            out.append(Part(position=(x, y, z), time=t, conveyor=conveyor))
            if len(out) > MAX_PARTS:
                raise InvalidInputError(f"{path}: more than {MAX_PARTS} detections; split the file")
    return out
