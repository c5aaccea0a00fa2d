"""The production cycle: a sequence of picks planned as one continuous trajectory.

``plan_cycle`` plans every pick → place move and every return move (place → next pick, a door move
too) with the paper's planner, joins them with dwells at each pick and place into one
``Trajectory`` on one time base (the Rust ``Cycle``: positions, velocities and accelerations
continuous at every join, since the paper's moves start and end at rest with zero acceleration),
and checks it against the cell when one is given.

What counts as a pick: one part moved, i.e. one entry of ``moves``. ``picks_per_minute`` is
``60 × len(moves) / duration``, the duration of the repeating cycle (with ``returning=True`` it ends
back at the first pick, ready to repeat; the return moves and every dwell are inside it). With
``returning=False`` the sequence stops at the last place point and ``picks_per_minute`` is the
throughput of that open sequence.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from deltaph._core import (
    CartesianLimits,
    Cell,
    CycleStep,
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    JointLimits,
    PickPlace,
    Trajectory,
    cycle_of,
    cycle_steps,
    plan,
)
from deltaph.optimize import OptimizeOptions, _check_p1, optimize_p1

__all__ = [
    "CYCLE_METHODS",
    "CycleResult",
    "CycleSegment",
    "CycleStep",
    "cycle_of",
    "cycle_steps",
    "plan_cycle",
    "standard_cycle",
    "step_names",
]

_Point = Sequence[float]


def _paper_move(
    task: PickPlace, robot: DeltaRobot, limits: JointLimits | None, dynamics: DeltaDynamics | None, tcp: CartesianLimits | None
) -> Trajectory:
    """The paper's plan of one move: p1 optimised (bracket) under ``limits`` and ``tcp`` when
    ``limits`` are given, else 0.5."""
    if limits is None:
        return plan(task, 0.5)
    return optimize_p1(task, robot, limits, options=OptimizeOptions(method="bracket"), dynamics=dynamics, tcp=tcp).trajectory


def _time_optimal_move(
    task: PickPlace,
    robot: DeltaRobot,
    limits: JointLimits | None,
    dynamics: DeltaDynamics | None,
    tcp: CartesianLimits | None,
    nodes: int | None = None,
) -> Trajectory:
    """The time-optimal plan of one move under ``limits`` (required: the planner is limit-driven)
    and ``tcp``, on a grid of ``nodes`` (None: the planner's default)."""
    from deltaph.optimize import plan_time_optimal

    if limits is None:
        raise InvalidInputError('method="time-optimal" needs limits (the fastest motion is defined by them)')
    return plan_time_optimal(task, robot, limits, tcp, dynamics=dynamics, nodes=nodes).trajectory


# method name -> planner of one move (task, robot, limits, dynamics, tcp) -> Trajectory.
CYCLE_METHODS: dict[
    str, Callable[[PickPlace, DeltaRobot, JointLimits | None, DeltaDynamics | None, CartesianLimits | None], Trajectory]
] = {
    "paper": _paper_move,
    "time-optimal": _time_optimal_move,
}


@dataclass(frozen=True)
class CycleSegment:
    """One step of a cycle: ``kind`` "move" or "dwell"; ``name`` e.g. "move 1", "return 1",
    "dwell at pick 1"; ``start`` and ``duration`` (s) on the cycle's time base; for a move its
    ``task`` and ``p1`` (None for a dwell)."""

    kind: str
    name: str
    start: float
    duration: float
    task: PickPlace | None
    p1: float | None


@dataclass(frozen=True)
class CycleResult:
    """A planned cycle: ``trajectory`` (a ``deltaph.types.Trajectory`` of kind "cycle": export, plots,
    streaming work as for one move), ``duration`` (s), ``picks_per_minute`` (60 × moves / duration;
    see the module docstring), ``segments`` in time order, ``moves`` (the number of picks) and
    ``returning``."""

    trajectory: Trajectory
    duration: float
    picks_per_minute: float
    segments: list[CycleSegment]
    moves: int
    returning: bool

    def table(self) -> str:
        """The segments as text."""
        lines = [f"{'segment':<18} {'start [s]':>10} {'duration [s]':>12} {'p1':>7}"]
        for s in self.segments:
            p1 = "" if s.p1 is None else f"{s.p1:7.4f}"
            lines.append(f"{s.name:<18} {s.start:10.5f} {s.duration:12.5f} {p1:>7}")
        lines.append(f"cycle time {self.duration:.5f} s, {self.moves} pick(s): {self.picks_per_minute:.1f} picks/min")
        return "\n".join(lines)


def _real(v: object, what: str) -> float:
    """A real-number argument named ``what`` (a bool, a string or None is a ``TypeError``)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{what} must be a real number (int or float), got {type(v).__name__} {v!r}")
    return float(v)


def _moves(moves: object) -> list[tuple[object, object]]:
    """``moves`` as a list of (pick, place) pairs: a sequence (not a string) of pairs."""
    if isinstance(moves, (str, bytes)) or not hasattr(moves, "__iter__"):
        raise TypeError(f"moves must be a sequence of (pick, place) pairs of points (m), got {type(moves).__name__} {moves!r}")
    out = []
    for k, m in enumerate(moves):  # type: ignore[attr-defined]
        if isinstance(m, (str, bytes)) or not hasattr(m, "__iter__"):
            raise TypeError(f"moves[{k}] must be a (pick, place) pair of points (m), got {type(m).__name__} {m!r}")
        pair = list(m)
        if len(pair) != 2:
            raise InvalidInputError(f"moves[{k}] must be a (pick, place) pair of points (m), got {len(pair)} items: {m!r}")
        out.append((pair[0], pair[1]))
    return out


def _show(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in p) + ")"


def _point(v: object, what: str) -> tuple[float, float, float]:
    if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
        raise TypeError(f"{what} must be a point (x, y, z) in m, got {type(v).__name__} {v!r}")
    items = list(v)  # type: ignore[call-overload]
    p = tuple(_real(x, f"{what}[{i}]") for i, x in enumerate(items))
    if len(p) != 3 or not all(math.isfinite(x) for x in p):
        raise InvalidInputError(f"{what} must be three finite numbers (x, y, z) in m, got {v!r}")
    return (p[0], p[1], p[2])


def step_names(traj: Trajectory) -> list[str]:
    """The name of each step of a cycle (``cycle_steps``), the one naming of deltaph's tables,
    JSON, plots and messages, given by the core (``CycleStep.name``): "move k" (the k-th pick →
    place), "return k" (from its place to the next pick), "dwell at pick k", "dwell at place k",
    "wait" (a belt job's wait before its approach).
    ``[]`` for a trajectory that is not a cycle."""
    if not isinstance(traj, Trajectory) or traj.kind != "cycle":
        return []
    return [st.name for st in cycle_steps(traj)]


def _segments(traj: Trajectory) -> list[CycleSegment]:
    """The named steps of a cycle from ``cycle_steps``."""
    segments = []
    for st in cycle_steps(traj):
        if st.motion is not None:
            segments.append(CycleSegment("move", st.name, st.start, st.duration, st.motion.task, st.motion.p1))
        else:
            segments.append(CycleSegment("dwell", st.name, st.start, st.duration, None, None))
    return segments


def _check_fixed_p1(p1: object, p2: object, method: str, limits: object) -> None:
    """A fixed ``p1`` (and ``p2``) times the paper's laws, in place of the limits."""
    if p2 is not None and p1 is None:
        raise InvalidInputError("p2 needs p1 (p2 defaults to p1)")
    if p1 is None:
        return
    for name, v in (("p1", p1), ("p2", p2)):
        if v is not None:
            _real(v, name)
            _check_p1(name, v, auto=False)
    if method != "paper":
        raise InvalidInputError(f'p1 = {p1!r} times the paper\'s laws: it needs method="paper", not {method!r}')
    if limits is not None:
        raise InvalidInputError("give p1 or limits, not both: with limits, p1 is optimised per move under them")


def _check_cycle_args(
    robot: object, cell: object, limits: object, dynamics: object, method: object, returning: object, tcp: object = None
) -> None:
    """``plan_cycle``'s arguments checked at the entry: a ``TypeError`` naming the one of the wrong
    type, an ``InvalidInputError`` for an unknown method."""
    if not isinstance(method, str):
        raise TypeError(f'method must be a string, "paper" or "time-optimal", got {type(method).__name__}')
    if method not in CYCLE_METHODS:
        raise InvalidInputError(f'method must be "paper" or "time-optimal", got {method!r}')
    if not isinstance(robot, DeltaRobot):
        raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(robot).__name__}")
    if cell is not None and not isinstance(cell, Cell):
        raise TypeError(f"cell must be a deltaph.Cell or None, got {type(cell).__name__}")
    if limits is not None and not isinstance(limits, JointLimits):
        raise TypeError(
            f"limits must be a deltaph.JointLimits or None (e.g. JointLimits(position=0.6, velocity=4.0, acceleration=70.0)), "
            f"got {type(limits).__name__}"
        )
    if dynamics is not None and not isinstance(dynamics, DeltaDynamics):
        raise TypeError(f"dynamics must be a deltaph.DeltaDynamics or None, got {type(dynamics).__name__}")
    if not isinstance(returning, (bool, np.bool_)):
        raise TypeError(f"returning must be True or False (a bool), got {type(returning).__name__} {returning!r}")
    if tcp is not None and not isinstance(tcp, CartesianLimits):
        raise TypeError(f"tcp must be a deltaph.CartesianLimits or None (e.g. CartesianLimits(speed=2.0)), got {type(tcp).__name__}")


def plan_cycle(
    robot: DeltaRobot,
    moves: Sequence[tuple[_Point, _Point]],
    cell: Cell | None = None,
    limits: JointLimits | None = None,
    transition: float = 0.02,
    dwell: float = 0.05,
    method: str = "paper",
    returning: bool = True,
    vertical_accel: float = 15.0,
    horizontal_accel: float = 30.0,
    clearance_z: float | None = None,
    dynamics: DeltaDynamics | None = None,
    rate_hz: float = 1000.0,
    tcp: CartesianLimits | None = None,
    p1: float | None = None,
    p2: float | None = None,
    nodes: int | None = None,
) -> CycleResult:
    """Plans ``moves`` = [(pick, place), ...] (m) as one continuous cycle.

    Each pick → place move and each return move (place → next pick; with ``returning`` the last
    returns to the first pick) is a door move with corner legs ``transition`` and accelerations
    ``vertical_accel`` / ``horizontal_accel``; its clearance line is ``cell.task(...)``'s when a
    ``cell`` is given, else ``clearance_z`` (required then). ``method="paper"`` optimises p1 per
    move (bracket) under ``limits`` (and ``dynamics`` for torque limits), or plans every move at
    ``p1`` and ``p2`` (default 0.5; ``p2`` defaults to ``p1``) without limits;
    ``method="time-optimal"`` plans each move with ``plan_time_optimal`` under ``limits``
    (required; torque limits with ``dynamics``, jerk-limited with ``limits.jerk``) on a grid of
    ``nodes`` (default: the planner's, 300; only with this method). Both planners
    also hold the tool point's ``tcp`` limits (a ``CartesianLimits``) when given. A dwell of
    ``dwell`` s holds each pick and place point. The cycle is checked for reachability at
    ``rate_hz`` and, with a cell, for clearance (``CollisionError``). An error of one move names
    it ("move 2 of the cycle, ...").
    """
    _check_cycle_args(robot, cell, limits, dynamics, method, returning, tcp)
    _check_fixed_p1(p1, p2, method, limits)
    for name, v in (
        ("transition", transition),
        ("dwell", dwell),
        ("vertical_accel", vertical_accel),
        ("horizontal_accel", horizontal_accel),
        ("rate_hz", rate_hz),
    ):
        _real(v, name)
    if clearance_z is not None:
        _real(clearance_z, "clearance_z")
    pairs = [(_point(a, f"moves[{k}] pick"), _point(b, f"moves[{k}] place")) for k, (a, b) in enumerate(_moves(moves))]
    if not pairs:
        raise InvalidInputError("moves must hold at least one (pick, place) pair")
    if cell is None and clearance_z is None:
        raise InvalidInputError("give clearance_z (the height of the clearance line, m) or a cell to derive it from")
    if nodes is not None and method != "time-optimal":
        raise InvalidInputError(
            f'nodes is the time-optimal planner\'s grid: give method="time-optimal" with nodes, or leave nodes out (method={method!r})'
        )
    planner = CYCLE_METHODS[method] if p1 is None else (lambda t, *_: plan(t, p1, p2))
    if nodes is not None:
        planner = functools.partial(_time_optimal_move, nodes=nodes)

    def task(a: tuple[float, float, float], b: tuple[float, float, float]) -> PickPlace:
        if cell is not None:
            return cell.task(a, b, transition=transition, vertical_accel=vertical_accel, horizontal_accel=horizontal_accel)
        assert clearance_z is not None
        return PickPlace(
            pick=a,
            place=b,
            clearance_z=clearance_z,
            transition=transition,
            vertical_accel=vertical_accel,
            horizontal_accel=horizontal_accel,
        )

    # Pick → place and return moves alternating, as cycle_of joins (and the core names) them.
    legs: list[PickPlace] = []
    for k, (a, b) in enumerate(pairs):
        legs.append(task(a, b))
        if k + 1 < len(pairs):
            legs.append(task(b, pairs[k + 1][0]))
        elif returning:
            legs.append(task(b, pairs[0][0]))
    trajs = []
    for k, leg in enumerate(legs):
        try:
            trajs.append(planner(leg, robot, limits, dynamics, tcp))
        except DeltaphError as e:
            # Which move of the cycle (its name as the core names it, module docs) failed.
            name = f"{'move' if k % 2 == 0 else 'return'} {k // 2 + 1}"
            e.args = (f"{name} of the cycle, {_show(leg.pick)} → {_show(leg.place)} m: {e}", *e.args[1:])
            raise
    traj = cycle_of(trajs, dwell)
    traj.check_reachable(robot, rate_hz)
    if cell is not None:
        cell.check(traj, rate_hz)
    segments = _segments(traj)
    return CycleResult(traj, traj.duration, 60.0 * len(pairs) / traj.duration, segments, len(pairs), returning)


def standard_cycle(
    robot: DeltaRobot,
    z: float = -0.8,
    center: tuple[float, float] = (0.0, 0.0),
    height: float = 0.025,
    width: float = 0.305,
    transition: float = 0.02,
    dwell: float = 0.0,
    limits: JointLimits | None = None,
    vertical_accel: float = 15.0,
    horizontal_accel: float = 30.0,
    method: str = "paper",
    dynamics: DeltaDynamics | None = None,
) -> CycleResult:
    """The industry-standard 25/305/25 mm benchmark: up ``height``, across ``width`` (along x,
    centred on ``center`` at height ``z``), down, and back the same way, as a returning cycle of
    one pick. The path's top is ``z + height``, so the clearance line is ``z + height − transition``
    (the vertical strokes are ``height − transition``, 5 mm with the defaults). ``dwell`` defaults
    to 0, as datasheets quote the figure without gripper time. Its ``picks_per_minute`` is the
    benchmark figure."""
    for name, v in (("z", z), ("height", height), ("width", width), ("transition", transition), ("dwell", dwell)):
        _real(v, name)
    if isinstance(center, (str, bytes)) or not hasattr(center, "__len__") or len(center) != 2:
        raise TypeError(f"center must be an (x, y) pair of numbers (m), got {center!r}")
    center = (_real(center[0], "center[0]"), _real(center[1], "center[1]"))
    if not (height > transition):
        raise InvalidInputError(
            f"height = {height} m must exceed transition = {transition} m: the door path rises transition on its corner"
        )
    cx, cy = center
    pick = (cx - width / 2, cy, z)
    place = (cx + width / 2, cy, z)
    return plan_cycle(
        robot,
        [(pick, place)],
        limits=limits,
        transition=transition,
        dwell=dwell,
        method=method,
        returning=True,
        vertical_accel=vertical_accel,
        horizontal_accel=horizontal_accel,
        clearance_z=z + height - transition,
        dynamics=dynamics,
    )
