"""The scene model of ``deltaph view``: typed items in one frame (the line's coordinates, m, z up)
and their rendering to one self-contained HTML page.

A :class:`Scene` holds robots (:class:`RobotTrack`: a robot's dimensions, where its base sits and
its joint angles over time), fixed boxes (:class:`BoxItem`: partitions), belts
(:class:`BeltItem`), moving parts (:class:`PartTrack`), polylines (:class:`PathItem`: the TCP
path, the clearance line), labelled points (:class:`Marker`: pick, place, the binding limit) and
time spans for the timeline (:class:`Span`: phases, cycle segments). Nothing in it knows about
planners: the builders of :mod:`deltaph.view.build` fill it from a trajectory or a config, and any
other source (a conveyor cell, a line of stations) can fill it the same way.

The page draws every frame from geometry computed here (:meth:`Scene.frames`): the robot's elbows
and platform joints come from its joint angles by forward kinematics, so what is drawn is the
robot's real pose, and the tests check it (forearm lengths, platform position, joint angles).
"""

from __future__ import annotations

import html
import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from deltaph import mechanism
from deltaph._core import DeltaRobot, InvalidInputError

__all__ = [
    "MAX_FRAMES",
    "BeltItem",
    "BoxItem",
    "Marker",
    "PartTrack",
    "PathItem",
    "RobotTrack",
    "Scene",
    "Span",
    "frame_count",
]

F64 = NDArray[np.float64]
Vec3 = tuple[float, float, float]

#: Most animation frames a page holds: a cycle of several seconds at ``FRAME_DENSITY``, few enough
#: that the page stays well under a megabyte.
MAX_FRAMES = 600
#: Frames per second of motion (capped by ``MAX_FRAMES``): smooth at real speed, and a page of a
#: few hundred kB.
FRAME_DENSITY = 100.0
#: Fewest frames of a moving scene, so that a short move (0.2 s) still plays smoothly in slow motion.
MIN_FRAMES = 60
#: Most points of one polyline in the page (a longer path is thinned evenly, ends kept).
MAX_PATH_POINTS = 2000
#: Decimals of the coordinates written into the page (m, rad): 1 nm, so that the page holds the
#: pose to the 1e-9 m the tests check.
DECIMALS = 9

#: The colours of the page (CSS hex), one home for the legend, the renderer and the tests.
COLORS = {
    "upper_arm": "#e8590c",
    "forearm": "#5c677d",
    "base": "#495057",
    "motor": "#212529",
    "platform": "#0ca678",
    "tcp": "#212529",
    "path": "#1c7ed6",
    "clearance": "#7048e8",
    "partition": "#fa5252",
    "part": "#fab005",
    "belt": "#343a40",
    "pick": "#2f9e44",
    "place": "#364fc7",
    "binding": "#d6336c",
    "collision": "#c92a2a",
    "closest": "#f76707",
}


def frame_count(duration: float, max_frames: int = MAX_FRAMES) -> int:
    """Frames for ``duration`` seconds of motion: ``FRAME_DENSITY`` per second, at least
    ``MIN_FRAMES`` (1 for a motion of no duration), at most ``max_frames``."""
    if not duration > 0:
        return 1
    return int(min(max_frames, max(MIN_FRAMES, math.ceil(duration * FRAME_DENSITY) + 1)))


def _fail(msg: str) -> InvalidInputError:
    return InvalidInputError(msg)


def _vec3(v: Any, what: str) -> Vec3:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise _fail(f"{what} must be three numbers (x, y, z), got {v!r}") from None
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise _fail(f"{what} must be three finite numbers (x, y, z), got {v!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


def _array(v: Any, what: str, cols: int | None) -> F64:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise _fail(f"{what} must be an array of numbers, got {type(v).__name__}") from None
    if cols is None:
        if a.ndim != 1 or a.size == 0:
            raise _fail(f"{what} must be a non-empty 1-D array, got shape {a.shape}")
    elif a.ndim != 2 or a.shape[1] != cols or a.shape[0] == 0:
        raise _fail(f"{what} must have shape (N, {cols}) with N >= 1, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise _fail(f"{what} must be finite (no NaN or infinity)")
    return a


def _times(v: Any, what: str) -> F64:
    t = _array(v, what, None)
    if np.any(np.diff(t) < 0):
        raise _fail(f"{what} must be non-decreasing")
    return t


def _color(c: str, what: str) -> str:
    if not isinstance(c, str) or not (len(c) == 7 and c[0] == "#" and all(ch in "0123456789abcdefABCDEF" for ch in c[1:])):
        raise _fail(f"{what} must be a colour '#rrggbb', got {c!r}")
    return c


def _round(a: Any) -> Any:
    """``a`` as nested lists of floats rounded to ``DECIMALS`` (what the page stores)."""
    return np.round(np.asarray(a, dtype=float), DECIMALS).tolist()


def _interp(t: F64, times: F64, values: F64) -> F64:
    """``values`` (N, k) at ``times`` linearly interpolated to ``t``, held outside the span."""
    if len(times) == 1:
        return np.repeat(values[:1], len(t), axis=0)
    return np.column_stack([np.interp(t, times, values[:, j]) for j in range(values.shape[1])])


def _thin(n: int, limit: int) -> NDArray[np.int64]:
    """At most ``limit`` evenly spread indices of ``range(n)``, first and last kept."""
    if n <= limit:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, limit)).astype(np.int64))


@dataclass(frozen=True)
class RobotTrack:
    """One robot in the scene: its dimensions (``robot``), where its base frame's origin sits in
    the scene (``origin``, m; the base frame is not rotated: turn a robot with its ``arm_angles``)
    and its joint angles ``theta`` (N, 3) rad at ``times`` (N,) s, on the scene's clock.

    Between the given times the joint angles are interpolated linearly and the pose is the forward
    kinematics of the interpolated angles (so every drawn pose is an assembled robot); before the
    first and after the last time the robot holds its pose. ``tool_offset`` (m) is the tool point
    from the platform centre, drawn as a short rod.
    """

    robot: DeltaRobot
    times: Any
    theta: Any
    origin: Vec3 = (0.0, 0.0, 0.0)
    name: str = "robot"
    tool_offset: Vec3 = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not isinstance(self.robot, DeltaRobot):
            raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(self.robot).__name__}")
        t = _times(self.times, "RobotTrack.times")
        th = _array(self.theta, "RobotTrack.theta", 3)
        if len(th) != len(t):
            raise _fail(f"RobotTrack.theta has {len(th)} rows but times has {len(t)}: give one row of three joint angles per time")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "theta", th)
        object.__setattr__(self, "origin", _vec3(self.origin, "RobotTrack.origin"))
        object.__setattr__(self, "tool_offset", _vec3(self.tool_offset, "RobotTrack.tool_offset"))

    @property
    def start(self) -> float:
        """The first time (s)."""
        return float(self.times[0])

    @property
    def end(self) -> float:
        """The last time (s)."""
        return float(self.times[-1])

    def axes(self) -> F64:
        """The three joint axes (3, 3): horizontal unit vectors across each arm's direction."""
        phi = np.asarray(self.robot.arm_angles)
        return np.column_stack([-np.sin(phi), np.cos(phi), np.zeros(3)])

    def base_joints(self) -> F64:
        """The three motor axes' centres (3, 3) in the scene (m): radius R at the arm angles, z = 0
        of the base frame."""
        phi = np.asarray(self.robot.arm_angles)
        rr = self.robot.base_radius
        return np.column_stack([rr * np.cos(phi), rr * np.sin(phi), np.zeros(3)]) + np.asarray(self.origin)

    def base_plate(self) -> F64:
        """The base plate's corners (3, 3) in the scene (m): where the lines of neighbouring motor
        axes meet (each motor then sits on an edge, as on a real Delta), or the motor axes'
        centres themselves when two axes are parallel."""
        return _plate(self.base_joints(), self.axes())

    def platform_plate(self) -> F64:
        """The moving platform's corners (3, 3) relative to its centre (m), built like
        :meth:`base_plate` from the platform joints at radius r."""
        phi = np.asarray(self.robot.arm_angles)
        rr = self.robot.platform_radius
        return _plate(np.column_stack([rr * np.cos(phi), rr * np.sin(phi), np.zeros(3)]), self.axes())

    def pose(self, t: Any) -> dict[str, F64]:
        """The robot's geometry at times ``t`` (M,), in the scene (m): ``theta`` (M, 3) rad,
        ``platform`` (M, 3) the platform centre, ``elbows`` (M, 3, 3) and ``joints`` (M, 3, 3) the
        ends of each forearm (elbow, platform joint; arm index second).

        Raises:
            InvalidInputError: joint angles for which the forearms cannot meet (not assemblable).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        theta = _interp(t, self.times, self.theta)
        rb = self.robot
        p = np.asarray(rb.forward(theta), dtype=float).reshape(-1, 3)
        _, elbows, joints = mechanism.joints(rb, theta, p, self.origin)
        p = p + np.asarray(self.origin)
        return {"theta": theta, "platform": p, "elbows": elbows, "joints": joints}


@dataclass(frozen=True)
class BoxItem:
    """A fixed axis-aligned box (a partition, a table, a guard): corners ``min`` and ``max`` (m)."""

    min: Vec3
    max: Vec3
    label: str = ""
    color: str = COLORS["partition"]
    opacity: float = 0.3

    def __post_init__(self) -> None:
        lo, hi = _vec3(self.min, "BoxItem.min"), _vec3(self.max, "BoxItem.max")
        if any(a > b for a, b in zip(lo, hi, strict=True)):
            raise _fail(f"BoxItem.min {lo} must be <= max {hi} on every axis")
        object.__setattr__(self, "min", lo)
        object.__setattr__(self, "max", hi)
        _color(self.color, "BoxItem.color")
        if not 0.0 <= self.opacity <= 1.0:
            raise _fail(f"BoxItem.opacity must be in [0, 1], got {self.opacity}")


@dataclass(frozen=True)
class BeltItem:
    """A conveyor belt: a flat strip whose top surface starts at ``start`` (the middle of its
    upstream edge, m) and runs ``length`` m along the horizontal ``direction``, ``width`` m wide;
    its surface moves at ``speed`` m/s (drawn as moving cross stripes every ``pitch`` m)."""

    start: Vec3
    direction: Vec3
    length: float
    width: float
    speed: float = 0.0
    label: str = "belt"
    color: str = COLORS["belt"]
    pitch: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vec3(self.start, "BeltItem.start"))
        d = np.asarray(_vec3(self.direction, "BeltItem.direction"))
        n = float(np.hypot(d[0], d[1]))
        if not n > 0 or abs(d[2]) > 1e-9 * max(n, 1.0):
            raise _fail(f"BeltItem.direction must be horizontal and non-zero (z = 0), got {tuple(d)}")
        object.__setattr__(self, "direction", (float(d[0] / n), float(d[1] / n), 0.0))
        for name in ("length", "width", "pitch"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise _fail(f"BeltItem.{name} must be a finite number > 0 (m), got {v!r}")
        if not (isinstance(self.speed, (int, float)) and math.isfinite(self.speed)):
            raise _fail(f"BeltItem.speed must be a finite number (m/s), got {self.speed!r}")
        _color(self.color, "BeltItem.color")

    @property
    def across(self) -> Vec3:
        """The horizontal unit vector across the belt (the direction turned +90° about z)."""
        return (-self.direction[1], self.direction[0], 0.0)

    def corners(self) -> F64:
        """The top surface's four corners (4, 3) m, in order around the strip."""
        s, d, a = np.asarray(self.start), np.asarray(self.direction), np.asarray(self.across) * self.width / 2
        e = s + d * self.length
        return np.array([s - a, e - a, e + a, s + a])


@dataclass(frozen=True)
class PartTrack:
    """A moving part: its reference point at ``positions`` (N, 3) m at ``times`` (N,) s
    (interpolated linearly between them) and its box ``min``/``max`` relative to that point (m).
    Outside ``[times[0], times[-1]]`` it holds its first/last position when ``hold``, else it is
    not drawn (a part that enters on a belt and leaves the scene)."""

    times: Any
    positions: Any
    min: Vec3 = (-0.01, -0.01, -0.01)
    max: Vec3 = (0.01, 0.01, 0.01)
    label: str = ""
    color: str = COLORS["part"]
    hold: bool = False

    def __post_init__(self) -> None:
        t = _times(self.times, "PartTrack.times")
        p = _array(self.positions, "PartTrack.positions", 3)
        if len(p) != len(t):
            raise _fail(f"PartTrack.positions has {len(p)} rows but times has {len(t)}")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "positions", p)
        lo, hi = _vec3(self.min, "PartTrack.min"), _vec3(self.max, "PartTrack.max")
        if any(a > b for a, b in zip(lo, hi, strict=True)):
            raise _fail(f"PartTrack.min {lo} must be <= max {hi} on every axis")
        object.__setattr__(self, "min", lo)
        object.__setattr__(self, "max", hi)
        _color(self.color, "PartTrack.color")

    def at(self, t: Any) -> list[list[float] | None]:
        """The reference point at each time of ``t`` (None where the part is not drawn)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        p = _interp(t, self.times, self.positions)
        seen = np.ones(len(t), dtype=bool) if self.hold else (t >= self.times[0] - 1e-12) & (t <= self.times[-1] + 1e-12)
        rows = _round(p)
        return [row if ok else None for row, ok in zip(rows, seen, strict=True)]


@dataclass(frozen=True)
class PathItem:
    """A polyline through ``points`` (N, 3) m. With ``times`` (N,) s the part already travelled is
    drawn strong and the rest faint (the TCP path); ``dashed`` for a reference line (the clearance
    line)."""

    points: Any
    times: Any = None
    label: str = ""
    color: str = COLORS["path"]
    width: float = 2.5
    dashed: bool = False

    def __post_init__(self) -> None:
        p = _array(self.points, "PathItem.points", 3)
        object.__setattr__(self, "points", p)
        if self.times is not None:
            t = _times(self.times, "PathItem.times")
            if len(t) != len(p):
                raise _fail(f"PathItem.times has {len(t)} entries but points has {len(p)} rows")
            object.__setattr__(self, "times", t)
        _color(self.color, "PathItem.color")
        if not (math.isfinite(self.width) and self.width > 0):
            raise _fail(f"PathItem.width must be > 0 (px), got {self.width}")


@dataclass(frozen=True)
class Marker:
    """A labelled point (m). With a ``time`` (s) it is also a tick on the timeline and is
    highlighted while the animation passes that time (the binding limit); ``detail`` is the longer
    text shown in the info panel."""

    position: Vec3
    label: str
    color: str = COLORS["binding"]
    time: float | None = None
    detail: str = ""
    size: float = 5.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vec3(self.position, "Marker.position"))
        _color(self.color, "Marker.color")
        if self.time is not None and not math.isfinite(self.time):
            raise _fail(f"Marker.time must be finite or None, got {self.time}")


@dataclass(frozen=True)
class Span:
    """A named stretch of time (s) on the timeline: a phase of a move, a segment of a cycle.
    Spans of the same ``lane`` share one row (one lane per robot of a line)."""

    start: float
    end: float
    label: str
    lane: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and math.isfinite(self.end) and self.end >= self.start):
            raise _fail(f"Span needs finite start <= end, got {self.start}, {self.end}")


def _legend(scene: Scene) -> list[dict[str, str]]:
    """The legend's entries for what the scene holds."""
    out: list[dict[str, str]] = []

    def add(label: str, color: str, kind: str) -> None:
        if not any(e["label"] == label for e in out):
            out.append({"label": label, "color": color, "kind": kind})

    if scene.robots:
        add("upper arms", COLORS["upper_arm"], "line")
        add("forearms (parallelograms)", COLORS["forearm"], "thin")
        add("platform", COLORS["platform"], "fill")
    for p in scene.paths:
        if p.label:
            add(p.label, p.color, "dash" if p.dashed else "line")
    for b in scene.boxes:
        add("partitions" if b.color == COLORS["partition"] else (b.label or "box"), b.color, "fill")
    for pt in scene.parts:
        add("parts" if pt.color == COLORS["part"] else (pt.label or "part"), pt.color, "fill")
    for belt in scene.belts:
        add("belts" if belt.color == COLORS["belt"] else belt.label, belt.color, "fill")
    for m in scene.markers:
        key = {COLORS["pick"]: "pick", COLORS["place"]: "place"}.get(m.color, m.label.split(":")[0])
        add(key, m.color, "dot")
    return out


@dataclass
class Scene:
    """Everything a ``deltaph view`` page shows, in the scene's frame (m, s; z up).

    Build one with :func:`deltaph.view.scene_of_trajectory`, :func:`deltaph.view.scene_of_config`
    or by hand, combine stations with :meth:`combine`, and write it with :meth:`to_html`.

    Attributes:
        title: the page's heading.
        info: lines under the heading (dimensions, cycle time, the binding limit).
        warnings: lines shown in red (a broken limit, a collision).
        robots, boxes, belts, parts, paths, markers, spans: the items (see their classes).
        max_frames: the most animation frames (at most ``MAX_FRAMES``).
        camera: ``(azimuth, elevation)`` in degrees of the first view, or None to choose one
            looking across the main motion.
        speed: the first playback speed (× real time), or None to choose one.
    """

    title: str = "deltaph view"
    info: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    robots: list[RobotTrack] = field(default_factory=list)
    boxes: list[BoxItem] = field(default_factory=list)
    belts: list[BeltItem] = field(default_factory=list)
    parts: list[PartTrack] = field(default_factory=list)
    paths: list[PathItem] = field(default_factory=list)
    markers: list[Marker] = field(default_factory=list)
    spans: list[Span] = field(default_factory=list)
    max_frames: int = MAX_FRAMES
    camera: tuple[float, float] | None = None
    speed: float | None = None

    @staticmethod
    def combine(scenes: Iterable[Scene], title: str | None = None) -> Scene:
        """One scene holding every item of ``scenes`` (a line of stations: build each with its
        robot's ``origin``); the title is ``title`` or the first scene's, the info and warnings
        are joined."""
        scenes = list(scenes)
        if not scenes:
            raise _fail("Scene.combine needs at least one scene")
        out = Scene(title=title if title is not None else scenes[0].title, max_frames=min(s.max_frames for s in scenes))
        for s in scenes:
            for name in ("info", "warnings", "robots", "boxes", "belts", "parts", "paths", "markers", "spans"):
                getattr(out, name).extend(getattr(s, name))
        out.camera = scenes[0].camera
        return out

    def span(self) -> tuple[float, float]:
        """The scene's time span (s): from the earliest to the latest time of its tracks and paths
        (0, 0 for a still scene)."""
        lo, hi = [], []
        for r in self.robots:
            lo.append(r.start)
            hi.append(r.end)
        for p in self.parts:
            lo.append(float(p.times[0]))
            hi.append(float(p.times[-1]))
        for path in self.paths:
            if path.times is not None:
                lo.append(float(path.times[0]))
                hi.append(float(path.times[-1]))
        return (min(lo), max(hi)) if lo else (0.0, 0.0)

    def frame_times(self) -> F64:
        """The times (s) of the page's frames: evenly spaced over :meth:`span`, ``frame_count``
        of them."""
        if not (isinstance(self.max_frames, int) and 1 <= self.max_frames <= MAX_FRAMES):
            raise _fail(f"max_frames must be an integer in [1, {MAX_FRAMES}], got {self.max_frames!r}")
        t0, t1 = self.span()
        return np.linspace(t0, t1, frame_count(t1 - t0, self.max_frames))

    def frames(self) -> dict[str, Any]:
        """The page's data: every item and, per frame, every moving point (JSON-ready, m and s,
        rounded to 1 nm). The page draws exactly this; the tests read it back from the HTML."""
        t = self.frame_times()
        robots = []
        for r in self.robots:
            pose = r.pose(t)
            robots.append(
                {
                    "name": r.name,
                    "R": r.robot.base_radius,
                    "r": r.robot.platform_radius,
                    "L": r.robot.upper_arm,
                    "l": r.robot.lower_arm,
                    "origin": list(r.origin),
                    "base": _round(r.base_joints()),
                    "axes": _round(r.axes()),
                    "plate": _round(r.base_plate()),
                    "platform": _round(r.platform_plate()),
                    "rod_gap": _rod_gap(r.robot),
                    "tool": list(r.tool_offset),
                    "theta": _round(pose["theta"]),
                    "p": _round(pose["platform"]),
                    "elbows": _round(pose["elbows"]),
                    "joints": _round(pose["joints"]),
                }
            )
        paths = []
        for p in self.paths:
            keep = _thin(len(p.points), MAX_PATH_POINTS)
            paths.append(
                {
                    "points": _round(p.points[keep]),
                    "times": None if p.times is None else np.round(p.times[keep], 6).tolist(),
                    "label": p.label,
                    "color": p.color,
                    "width": p.width,
                    "dashed": p.dashed,
                }
            )
        return {
            "title": self.title,
            "info": list(self.info),
            "warnings": list(self.warnings),
            "t": t.tolist(),
            "robots": robots,
            "boxes": [
                {"min": list(b.min), "max": list(b.max), "label": b.label, "color": b.color, "opacity": b.opacity} for b in self.boxes
            ],
            "belts": [
                {
                    "start": list(b.start),
                    "dir": list(b.direction),
                    "across": list(b.across),
                    "corners": _round(b.corners()),
                    "length": b.length,
                    "width": b.width,
                    "speed": b.speed,
                    "label": b.label,
                    "color": b.color,
                    "pitch": b.pitch,
                }
                for b in self.belts
            ],
            "parts": [{"pos": p.at(t), "min": list(p.min), "max": list(p.max), "label": p.label, "color": p.color} for p in self.parts],
            "paths": paths,
            "markers": [
                {"pos": list(m.position), "label": m.label, "color": m.color, "time": m.time, "detail": m.detail, "size": m.size}
                for m in self.markers
            ],
            "spans": [{"start": s.start, "end": s.end, "label": s.label, "lane": s.lane} for s in self.spans],
            "camera": list(self.camera) if self.camera is not None else list(self._camera()),
            "speed": self.speed if self.speed is not None else _speed(float(t[-1] - t[0])),
            "legend": _legend(self),
            "colors": COLORS,
        }

    def _camera(self) -> tuple[float, float]:
        """Azimuth and elevation (degrees) looking across the main horizontal motion (the first
        timed path from its start to its end, or its widest extent for a returning cycle; the line
        of robots when there are several), a little from the start's side and from above."""
        d = np.array([1.0, 0.0])
        timed = [p for p in self.paths if p.times is not None and len(p.points) > 1]
        if len(self.robots) > 1:
            o = np.array([r.origin[:2] for r in self.robots])
            d = o[-1] - o[0]
        elif timed:
            pts = timed[0].points[:, :2]
            d = pts[-1] - pts[0]
            if not np.linalg.norm(d) > 1e-6:
                extent = pts.max(axis=0) - pts.min(axis=0)
                d = np.array([1.0, 0.0]) if extent[0] >= extent[1] else np.array([0.0, 1.0])
        if not np.linalg.norm(d) > 1e-9:
            d = np.array([1.0, 0.0])
        az = math.degrees(math.atan2(-d[0], d[1]))
        return (az - 28.0, 16.0)

    def html(self) -> str:
        """The page: one HTML file, every script and style inline, no network access."""
        data = json.dumps(self.frames(), ensure_ascii=True, separators=(",", ":"), allow_nan=False)
        data = data.replace("</", "<\\/")  # the JSON cannot end its <script> element
        parts = {
            "TITLE": html.escape(self.title),
            "STYLE": _asset("viewer.css"),
            "HOOK": _asset("hook.js"),
            "SCRIPT": _asset("viewer.js"),
            "DATA": data,
        }
        return re.sub(r"@(TITLE|STYLE|HOOK|SCRIPT|DATA)@", lambda m: parts[m.group(1)], _TEMPLATE)

    def to_html(self, path: str | Path) -> Path:
        """Writes :meth:`html` to ``path`` (UTF-8) and returns the path."""
        out = Path(path)
        out.write_text(self.html(), encoding="utf-8")
        return out

    def shifted(self, offset: Sequence[float]) -> Scene:
        """A copy with every item moved by ``offset`` (m): a station placed along a line."""
        d = np.asarray(_vec3(offset, "offset"))

        def mv(v: Vec3) -> Vec3:
            x = np.asarray(v) + d
            return (float(x[0]), float(x[1]), float(x[2]))

        return replace(
            self,
            info=list(self.info),
            warnings=list(self.warnings),
            robots=[replace(r, origin=mv(r.origin)) for r in self.robots],
            boxes=[replace(b, min=mv(b.min), max=mv(b.max)) for b in self.boxes],
            belts=[replace(b, start=mv(b.start)) for b in self.belts],
            parts=[replace(p, positions=p.positions + d) for p in self.parts],
            paths=[replace(p, points=p.points + d) for p in self.paths],
            markers=[replace(m, position=mv(m.position)) for m in self.markers],
            spans=list(self.spans),
        )


def _plate(points: F64, axes: F64) -> F64:
    """The corners where the horizontal lines through ``points[i]`` along ``axes[i]`` meet their
    neighbours' (corner i between lines i and i + 1); ``points`` where two lines are parallel."""
    out = np.array(points, dtype=float)
    for i in range(3):
        j = (i + 1) % 3
        a, b = axes[i, :2], axes[j, :2]
        det = a[0] * (-b[1]) - a[1] * (-b[0])
        if abs(det) < 1e-9:
            return np.array(points, dtype=float)
        rhs = points[j, :2] - points[i, :2]
        s = (rhs[0] * (-b[1]) - rhs[1] * (-b[0])) / det
        out[i, :2] = points[i, :2] + s * a
        out[i, 2] = points[i, 2]
    return out


def _rod_gap(robot: DeltaRobot) -> float:
    """The spacing (m) of a forearm's two parallel rods as drawn: 60 % of the platform radius (a
    fifth of the base radius for a point platform), at most a tenth of the forearm."""
    r = robot.platform_radius if robot.platform_radius > 0 else 0.33 * robot.base_radius
    return float(min(0.6 * r, 0.1 * robot.lower_arm))


#: The playback speeds the page offers (× real time).
SPEEDS = (0.05, 0.1, 0.25, 0.5, 1.0)


def _speed(duration: float) -> float:
    """The playback speed that shows ``duration`` s of motion in about 5 s."""
    want = duration / 5.0
    return min(SPEEDS, key=lambda s: abs(math.log(s / want))) if want > 0 else 1.0


def _asset(name: str) -> str:
    return Path(__file__).with_name(name).read_text(encoding="utf-8")


_TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="deltaph view">
<title>@TITLE@</title>
<script>@HOOK@</script>
<style>@STYLE@</style>
</head>
<body>
<div id="stage">
<canvas id="view" aria-label="3-D view of the robot cell"></canvas>
<div id="info" class="panel"><h1 id="title"></h1><div id="lines"></div><div id="warnings"></div><div id="now"></div></div>
<div id="legend" class="panel"></div>
<div id="hint">drag: rotate &middot; shift-drag or right-drag: pan &middot; wheel: zoom &middot;
double-click: reset &middot; space: play/pause</div>
<pre id="deltaph-errors" hidden></pre>
</div>
<div id="bar">
<button id="play" type="button" title="play / pause (space)">&#10074;&#10074;</button>
<div id="track"><canvas id="timeline"></canvas><input id="time" type="range" min="0" max="0" step="1" value="0" aria-label="time"></div>
<span id="clock"></span>
<label>speed <select id="speed" title="playback speed, x real time"></select></label>
<span id="views"><button type="button" data-view="3d">3-D</button><button type="button" data-view="front">front</button><button
type="button" data-view="side">side</button><button type="button" data-view="top">top</button><button
type="button" data-view="all" title="frame the whole robot">robot</button><button type="button" data-view="work"
title="frame the path, the partitions and the markers">work area</button></span>
</div>
<script type="application/json" id="deltaph-scene">@DATA@</script>
<script>@SCRIPT@</script>
</body>
</html>
"""
