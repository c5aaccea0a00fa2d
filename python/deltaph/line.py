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
  adding a station downstream never misses more parts on the same arrivals (the upstream stations'
  choices do not change, the new one only takes what they left);
- ``"nearest"``: every station plans the part, the earliest pick wins (the most planning);
- ``"share"``: the station furthest below its share of the picks so far (``Line.shares``, load
  percentages as vendors' controllers use) first, then the others upstream first. Adding a station
  changes every share, so a share line can miss more with a station more.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from deltaph import _core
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

Point = tuple[float, float, float]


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
    0.5); ``nodes`` is the time-optimal planner's grid. The rest as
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
    nodes: int = 300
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
    picked and placed (s, the line's clock), and for a missed part every station's ``reason``."""

    index: int
    part: Part
    picked_by: int | None
    pick_time: float | None
    place_time: float | None
    reason: str | None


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
class LineResult:
    """A simulation: one ``PartResult`` per part (in the order given), one ``StationResult`` per
    station, the number of parts missed and the simulated duration (s)."""

    parts: list[PartResult]
    stations: list[StationResult]
    missed: int
    duration: float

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
    ``"nearest"``, ``"share"`` with ``shares``: one load fraction per station, normalised here)."""

    infeed: Conveyor
    stations: Sequence[Station]
    strategy: str = "first-come"
    shares: Sequence[float] | None = None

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

    def with_infeed(self, infeed: Conveyor) -> Line:
        """The same line on another belt (a sweep's belt speed)."""
        return Line(infeed=infeed, stations=self.stations, strategy=self.strategy, shares=self.shares)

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
            for k in candidates:
                job = self._try(k, part, states[k], reasons)
                if job is None:
                    continue
                if self.strategy != "nearest":
                    best = (k, job)
                    break
                if best is None or job.pick_time < best[1].pick_time:
                    best = (k, job)
            if best is None:
                results[i] = PartResult(i, part, None, None, None, "; ".join(reasons))
            else:
                k, job = best
                st = states[k]
                st.time, st.point, st.velocity = job.end_time, job.end_point, job.end_velocity
                st.jobs.append(job)
                results[i] = PartResult(i, part, k, job.pick_time, job.place_time, None)
            if progress is not None:
                progress(done, len(parts))
        out = [r for r in results if r is not None]
        ends = [s.time for s in states] + [p.time for p in parts]
        horizon = float(duration) if duration is not None else max([*ends, 0.0])
        if not (math.isfinite(horizon) and horizon > 0):
            raise InvalidInputError(f"duration must be a finite number of seconds > 0, got {duration!r}")
        return LineResult(
            parts=out,
            stations=[self._station_result(s, horizon) for s in states],
            missed=sum(1 for r in out if r.picked_by is None),
            duration=horizon,
        )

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
