"""Builders of :class:`~deltaph.view.scene.Scene`: from a planned trajectory (one move or a cycle)
and from a deltaph config file planned the way ``deltaph plan`` / ``deltaph cycle`` plan it.

The robot is drawn from its joint angles: the planned platform positions at the frame times go
through ``DeltaRobot.inverse`` and the page's poses come back through ``DeltaRobot.forward`` (see
:meth:`RobotTrack.pose`), so a drawn robot is an assembled robot of the real dimensions.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deltaph import mechanism
from deltaph._core import (
    CartesianLimits,
    Cell,
    CollisionError,
    DeltaDynamics,
    DeltaRobot,
    InvalidInputError,
    JointLimits,
    Margin,
    Trajectory,
    cycle_steps,
)
from deltaph.cycle import step_names
from deltaph.view.scene import (
    COLORS,
    MAX_FRAMES,
    MAX_PATH_POINTS,
    BeltItem,
    BoxItem,
    Marker,
    PartTrack,
    PathItem,
    RobotTrack,
    Scene,
    Span,
    Vec3,
    frame_count,
)

__all__ = ["scene_of_comparison", "scene_of_config", "scene_of_trajectory", "write_comparison_html", "write_html"]


def _add(p: Any, o: Any) -> Vec3:
    """``p + o`` as a tuple (points, offsets: sequences or arrays of three, m)."""
    return (float(p[0] + o[0]), float(p[1] + o[1]), float(p[2] + o[2]))


def _kind(motion: Any) -> str:
    """A ``Trajectory``'s kind ("paper", "cycle", ...), "motion" for any other timed motion."""
    return str(motion.kind) if isinstance(motion, Trajectory) else "motion"


def _spans(trajectory: Any, lane: str) -> list[Span]:
    """The timeline's spans: a cycle's steps (moves and dwells), else the move's phases (none for
    a motion that is not a ``Trajectory``)."""
    if not isinstance(trajectory, Trajectory):
        return []
    if trajectory.kind == "cycle":
        steps = cycle_steps(trajectory)
        return [Span(st.start, st.start + st.duration, name, lane) for name, st in zip(step_names(trajectory), steps, strict=True)]
    return [Span(ph.start_time, ph.start_time + ph.duration, ph.name, lane) for ph in trajectory.phases]


def _carried(trajectory: Any, cell: Cell, tool: Vec3, origin: Vec3, times: np.ndarray) -> list[PartTrack]:
    """The carried part (the cell's part box in the tool frame) over each move that carries it:
    the whole move, or in a cycle each move from a pick to a place (odd steps are the returns)."""
    if cell.part is None:
        return []
    box = cell.part
    spans: list[tuple[float, float]] = []
    if _kind(trajectory) == "cycle":
        moves = [st for st in cycle_steps(trajectory) if st.motion is not None]
        spans = [(st.start, st.start + st.duration) for k, st in enumerate(moves) if k % 2 == 0]
    else:
        spans = [(0.0, float(trajectory.duration))]
    out = []
    for a, b in spans:
        t = times[(times >= a) & (times <= b)]
        t = np.unique(np.concatenate([[a], t, [b]]))
        p = np.asarray(trajectory.sample(t)[0], dtype=float) + np.asarray(tool) + np.asarray(origin)
        out.append(PartTrack(t, p, min=box.min, max=box.max, label="carried part"))
    return out


def scene_of_trajectory(
    trajectory: Any,
    robot: DeltaRobot,
    cell: Cell | None = None,
    *,
    limits: JointLimits | None = None,
    margins: Sequence[Margin] | None = None,
    rate_hz: float = 1000.0,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    name: str = "robot",
    title: str | None = None,
    belts: Sequence[BeltItem] = (),
    parts: Sequence[PartTrack] = (),
    max_frames: int = MAX_FRAMES,
) -> Scene:
    """The scene of one robot running ``trajectory`` (a move or a cycle, platform-centre positions
    in the robot's base frame, m), its base placed at ``origin`` (m) in the scene. Any timed
    motion with ``duration`` (s) and ``sample(times) -> (p, v, a)`` works too (a baseline of
    :mod:`deltaph.paper.section_4_3`): it then has no phases, pick and place are its ends, and the binding
    limit needs ``margins``.

    Drawn: the robot at ``frame_count(duration)`` frames (joint angles by ``robot.inverse``), the
    TCP path (platform + the cell's tool offset), pick and place, the cell's partitions and its
    carried part, ``belts`` and ``parts`` as given (already in scene coordinates), and the binding
    limit: the most used of ``margins`` (or of ``trajectory.margins(robot, limits, ...)`` when
    ``limits`` is given) marked where and when it is reached.

    Args:
        trajectory: a ``deltaph.Trajectory`` or another timed motion.
        robot: the ``DeltaRobot`` that runs it.
        cell: the ``Cell`` (partitions, part, tool offset) or None.
        limits: joint limits for the binding marker (ignored when ``margins`` is given).
        margins: the margins to mark (most used first, as ``deltaph.margins`` returns them).
        rate_hz: the controller rate for the margins (Hz).
        dynamics, tcp: as for ``Trajectory.margins`` (torque and TCP limits).
        origin: the robot base frame's origin in the scene (m): a station along a line.
        name: the robot's name on the page.
        title: the page's heading (default: the trajectory's kind and duration).
        belts, parts: conveyor belts and moving parts in scene coordinates.
        max_frames: the most animation frames.

    Returns:
        A :class:`Scene`; write it with :func:`write_html`.
    """
    if not (hasattr(trajectory, "duration") and callable(getattr(trajectory, "sample", None))):
        raise TypeError(f"trajectory must be a deltaph.Trajectory or a motion with duration and sample(), got {type(trajectory).__name__}")
    if not isinstance(robot, DeltaRobot):
        raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(robot).__name__}")
    o = tuple(float(x) for x in origin)
    tool: Vec3 = tuple(cell.tool_offset) if cell is not None else (0.0, 0.0, 0.0)  # type: ignore[assignment]
    dur = float(trajectory.duration)
    times = np.linspace(0.0, dur, frame_count(dur, max_frames))
    theta = np.asarray(robot.inverse(np.asarray(trajectory.sample(times)[0], dtype=float)), dtype=float).reshape(-1, 3)
    track = RobotTrack(robot, times, theta, origin=o, name=name, tool_offset=tool)  # type: ignore[arg-type]

    dense = np.linspace(0.0, dur, max(2, min(MAX_PATH_POINTS, int(np.ceil(dur * 2000)) + 1)))
    trace = np.asarray(trajectory.sample(dense)[0], dtype=float) + np.asarray(tool) + np.asarray(o)
    kind = _kind(trajectory)
    scene = Scene(title=title or f"deltaph view: {kind} move, {dur:.4f} s", max_frames=max_frames)
    scene.robots.append(track)
    scene.paths.append(PathItem(trace, dense, label="TCP path", color=COLORS["path"]))
    task = trajectory.task if kind not in ("cycle", "motion") else None
    if kind == "cycle":
        moves = [st.motion for st in cycle_steps(trajectory) if st.motion is not None]
        picks = {tuple(m.task.pick) for k, m in enumerate(moves) if k % 2 == 0}
        places = {tuple(m.task.place) for k, m in enumerate(moves) if k % 2 == 0}
    elif task is not None:
        picks, places = {tuple(task.pick)}, {tuple(task.place)}
    else:
        ends = np.asarray(trajectory.sample([0.0, dur])[0], dtype=float)
        picks, places = {tuple(map(float, ends[0]))}, {tuple(map(float, ends[1]))}
    for k, p in enumerate(sorted(picks)):
        scene.markers.append(Marker(_add(_add(p, tool), o), f"pick {k + 1}" if len(picks) > 1 else "pick", COLORS["pick"]))
    for k, p in enumerate(sorted(places)):
        scene.markers.append(Marker(_add(_add(p, tool), o), f"place {k + 1}" if len(places) > 1 else "place", COLORS["place"]))
    if task is not None:
        a, b = np.asarray(task.pick), np.asarray(task.place)
        z = task.clearance_z + tool[2]
        line = np.array([[a[0], a[1], z], [b[0], b[1], z]]) + np.asarray(tool) * [1, 1, 0] + np.asarray(o)
        scene.paths.append(PathItem(line, label="clearance line", color=COLORS["clearance"], width=1.5, dashed=True))
    if cell is not None:
        for k, box in enumerate(cell.partitions):
            scene.boxes.append(BoxItem(_add(box.min, o), _add(box.max, o), label=f"partition {k + 1}"))
        scene.parts.extend(_carried(trajectory, cell, tool, o, times))  # type: ignore[arg-type]
    scene.belts.extend(belts)
    scene.parts.extend(parts)
    scene.spans.extend(_spans(trajectory, name if o != (0.0, 0.0, 0.0) else ""))

    ms = list(margins) if margins is not None else (list(trajectory.margins(robot, limits, rate_hz, dynamics, tcp)) if limits else [])
    scene.info.append(
        f"{name}: R = {1000 * robot.base_radius:.0f} mm, r = {1000 * robot.platform_radius:.0f} mm, "
        f"upper arm {1000 * robot.upper_arm:.0f} mm, forearm {1000 * robot.lower_arm:.0f} mm"
    )
    p1 = "" if kind in ("cycle", "motion") or trajectory.p1 is None else f", p1 = {trajectory.p1:.4f}"
    length = f", path {1000 * trajectory.path_length:.1f} mm" if hasattr(trajectory, "path_length") else ""
    scene.info.append(f"{kind}: {dur:.4f} s{length}{p1}")
    if ms:
        m = max(ms, key=lambda x: x.used)
        at = _add(_add(np.asarray(trajectory.sample([m.time])[0], dtype=float).reshape(3), tool), o)
        joint = f" joint {m.joint}" if m.joint is not None else ""
        scene.markers.append(
            Marker(
                at,
                f"binding: {m.quantity}{joint} {100 * m.used:.0f}%",
                COLORS["binding"],
                time=m.time,
                detail=m.describe(),
                size=6.0,
            )
        )
        scene.info.append(f"binding limit: {m.quantity}{joint}, {100 * m.used:.1f}% used at t = {m.time:.4f} s (pink marker)")
        bad = [x for x in ms if not x.ok]
        if bad:
            scene.warnings.append(f"{len(bad)} limit(s) broken, worst {bad[0].describe()}")
    return scene


def _plan_cycle(cfg: Any, rate: float) -> Trajectory:
    """The ``[cycle]`` of ``cfg`` planned with the arguments ``deltaph cycle`` passes."""
    from deltaph.cli.common import EXIT_INFEASIBLE, CliError

    try:
        r = cfg.plan_cycle(rate)
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    return r.trajectory


def scene_of_config(
    path: str | Path,
    *,
    p1: str | None = None,
    cycle: bool | None = None,
    rate_hz: float | None = None,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    max_frames: int = MAX_FRAMES,
) -> Scene:
    """The scene of a deltaph config file, planned as the CLI plans it: its ``[cycle]`` as
    ``deltaph cycle`` does when it has one (and ``cycle`` is not False), else its ``[task]`` as
    ``deltaph plan`` does (``p1``: "auto" or a value over the config's ``optimize.p1``); the
    binding limit from its ``[limits]`` (and ``[dynamics]``, ``[tcp_limits]``) at ``rate_hz``
    (default ``optimize.rate_hz``). The title names the config file.
    """
    from deltaph.cli.common import EXIT_INVALID, CliError, planned
    from deltaph.io.config import load_config

    cfg = load_config(path)
    rate = float(rate_hz) if rate_hz is not None else cfg.optimize.rate_hz
    use_cycle = cfg.cycle is not None if cycle is None else bool(cycle)
    if use_cycle:
        if cfg.cycle is None:
            raise CliError(f"{cfg.path}: a cycle view needs a [cycle] table with [[cycle.moves]] (pick, place)", EXIT_INVALID)
        traj = _plan_cycle(cfg, rate)
    else:
        traj, _ = planned(cfg, p1)
    ms = cfg.margins(traj, rate)
    what = f"cycle of {len(cfg.cycle.moves)} pick(s)" if use_cycle and cfg.cycle else f"{traj.kind} move"
    scene = scene_of_trajectory(
        traj,
        cfg.robot,
        cfg.cell,
        margins=ms,
        origin=origin,
        title=f"{Path(path).name}: {what}, {traj.duration:.4f} s",
        max_frames=max_frames,
    )
    if use_cycle:
        scene.info.insert(1, f"{60 * len(cfg.cycle.moves) / traj.duration:.1f} picks/min")  # type: ignore[union-attr]
    return scene


#: Spacing (m) of the comparison's stations along x: a Delta's reach (arm + forearm) apart.
COMPARE_SPACING = 1.2


def scene_of_comparison(result: Any, robot: DeltaRobot | None = None, spacing: float = COMPARE_SPACING) -> Scene:
    """One scene of ``deltaph compare``'s Section 4.3 (a ``deltaph.paper.ComparisonResult``):
    the three methods side by side as three stations of a line (origins ``spacing`` m apart along
    x), each robot running its method in its own copy of the cell, all on one clock, and where a
    method's part first comes closest to a partition (its collision when it collides) marked."""
    robot = robot if robot is not None else DeltaRobot.paper()
    scenes = []
    for k, m in enumerate(result.methods):
        o = ((k - 1) * spacing, 0.0, 0.0)
        name = COMPARE_NAMES[k]
        sc = scene_of_trajectory(m.motion, robot, result.cell, origin=o, name=name, title="")
        sc.paths[0] = PathItem(sc.paths[0].points, sc.paths[0].times, label=f"TCP path {name[:3]}", color=COMPARE_COLORS[k])
        near = m.report.violation or m.report.closest
        if near is not None:
            hit = m.collided_partition is not None
            q = np.asarray(m.motion.sample([near.time])[0], dtype=float).reshape(3) + np.asarray(result.cell.tool_offset)
            text = f"{'collision' if hit else 'closest'}: {1000 * near.distance:.1f} mm"
            sc.markers.append(Marker(_add(q, o), text, COLORS["collision" if hit else "closest"], time=near.time, detail=f"{name}: {text}"))
        verdict = f"collides with partition {m.collided_partition}" if m.collided_partition is not None else "clears"
        sc.info = [f"{name[:3]} {m.name}: {m.cycle_time:.4f} s, min clearance {1000 * m.min_clearance:.1f} mm, {verdict}"]
        scenes.append(sc)
    out = Scene.combine(scenes, title="deltaph compare: Section 4.3, three methods on one clock")
    out.info.insert(0, "pick (-140, 0, -780) mm, place (140, 0, -780) mm, a 40 mm partition; left to right: (a), (b), (c)")
    return out


#: The comparison's three methods as the page names them (their full names are in the info lines).
COMPARE_NAMES = ("(a) PH corners [4]", "(b) superposition [4]", "(c) door path")
#: The comparison's three path colours: (a), (b), (c) the door path.
COMPARE_COLORS = ("#f08c00", "#9c36b5", COLORS["path"])


def write_comparison_html(result: Any, path: str | Path, robot: DeltaRobot | None = None) -> Path:
    """Writes :func:`scene_of_comparison` of ``result`` as one interactive page (``deltaph compare
    --plot DIR`` writes it as ``DIR/cell_3d.html``) and returns the path."""
    return write_html(scene_of_comparison(result, robot), path)


def write_html(scene: Scene, path: str | Path) -> Path:
    """Writes ``scene`` as one self-contained HTML page (every script and style inline, nothing
    fetched: it opens from a file, offline) and returns the path."""
    return scene.to_html(path)


def scene_of_line(line: Any, result: Any, title: str | None = None, max_frames: int = MAX_FRAMES) -> Scene:
    """The scene of a line simulation (``Line.simulate``'s ``result`` of ``line``): every station
    that picked something at its origin running its motion, the infeed belt, and every part on it
    until it is picked (or, missed, until the belt's end)."""
    belt = line.infeed
    d = np.asarray(belt.direction)
    scenes = []
    for k, (st, sr) in enumerate(zip(line.stations, result.stations, strict=True)):
        if sr.trajectory is None:
            continue
        scenes.append(
            scene_of_trajectory(
                sr.trajectory,
                st.robot,
                st.cell,
                limits=st.limits,
                dynamics=st.dynamics,
                tcp=st.tcp,
                origin=st.origin,
                name=f"station {k}",
                max_frames=max_frames,
            )
        )
    if not scenes:
        raise InvalidInputError("no station picked anything: nothing moves to show")
    along = [float(np.dot(np.asarray(s.origin), d)) for s in line.stations]
    seen = [float(np.dot(np.asarray(r.part.position), d)) for r in result.parts] or [min(along)]
    start_s, end_s = min(seen) - 0.1, max(along) + 0.5
    z = result.parts[0].part.position[2] if result.parts else -0.8
    first = np.asarray(result.parts[0].part.position if result.parts else line.stations[0].origin)
    across = first - d * float(np.dot(first, d))
    start = across + d * start_s
    belts = [
        BeltItem(
            start=(float(start[0]), float(start[1]), float(z)),
            direction=tuple(d),
            length=end_s - start_s,
            width=0.25,
            speed=belt.speed,
            label="infeed",
        )
    ]
    parts = []
    for r in result.parts:
        p = r.part
        end = (
            r.pick_time
            if r.pick_time is not None
            else p.time + max(0.0, end_s - float(np.dot(np.asarray(p.position), d))) / max(belt.speed, 1e-9)
        )
        end = min(end, result.duration)
        if end > p.time:
            parts.append(PartTrack(times=[p.time, end], positions=[p.at(p.time), p.at(end)], label="missed" if r.picked_by is None else ""))
    scene = Scene.combine(
        scenes, title=title or f"line of {len(line.stations)} station(s): {result.picks_per_minute:.1f} picks/min, {result.missed} missed"
    )
    scene.belts.extend(belts)
    scene.parts.extend(parts)
    for c in result.clearances:
        # Where two stations came closest: between the closest points of the two links named.
        ends = []
        for k, link in zip(c.stations, c.links, strict=True):
            a, b = line.link_segments(result, k, [c.time])
            i = mechanism.LINKS.index(link)
            ends.append((a[0, i], b[0, i]))
        cp, cq = mechanism.closest_points(ends[0][0], ends[0][1], ends[1][0], ends[1][1])
        i, j = c.stations
        text = f"stations {i}-{j} {'collide' if not c.clear else 'closest'}: {1000 * c.distance:.1f} mm"
        detail = f"{text} ({c.links[0]} of {i}, {c.links[1]} of {j}; at least {1000 * c.lower_bound:.1f} mm between samples)"
        scene.markers.append(
            Marker(tuple(0.5 * (cp + cq)), text, COLORS["closest" if c.clear else "collision"], time=c.time, detail=detail)
        )
    return scene


def write_line_html(line: Any, result: Any, path: str | Path, title: str | None = None) -> Path:
    """``scene_of_line`` written as one self-contained page."""
    return write_html(scene_of_line(line, result, title=title), path)
