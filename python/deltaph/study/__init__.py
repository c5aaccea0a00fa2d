"""Studies over many plans: the payload table (cycle time against payload, as datasheets quote it),
the 25/305/25 mm benchmark cycle (``standard_cycle``, from :mod:`deltaph.cycle`), cycle-time maps
over a workspace (every pick against every place) and design sweeps over robot dimensions, planned
in batches in Rust (``deltaph._core.plan_batch``) and, with a Dask client, on a cluster.

Picks per minute count one pick as the move from pick to place plus the return move of the same
duration (the 25/305/25 mm cycle goes there and back), with no dwell: ``60 / (2·T_move)``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from deltaph._core import (
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    InvalidTaskError,
    JointLimits,
    Margin,
    PickPlace,
    plan_batch,
)
from deltaph._resources import allocating, check_memory
from deltaph.analysis import picks_per_minute
from deltaph.cycle import standard_cycle
from deltaph.optimize import P1_BOUNDS, InfeasibleError, OptimizeOptions, optimize_p1, plan_time_optimal
from deltaph.study.planners import PlannerRow, planner_row, planner_rows

__all__ = [
    "BINDING_TOLERANCE",
    "CycleTimeMap",
    "DesignRow",
    "DesignSweep",
    "LineSweep",
    "PAYLOAD_PLANNERS",
    "PayloadEntry",
    "PayloadRow",
    "PayloadTable",
    "PlannerRow",
    "binding_margins",
    "cycle_time_map",
    "design_sweep",
    "line_sweep",
    "payload_table",
    "picks_per_minute",
    "plan_partition",
    "planner_row",
    "planner_rows",
    "run_moves",
    "short_margin",
    "standard_cycle",
]


PAYLOAD_PLANNERS = ("paper", "time-optimal")
#: Most payloads one table takes: each costs both planners' optimisation (tens of ms).
MAX_PAYLOADS = 1001


def _payloads(payloads: Any) -> list[float]:
    """The payloads (kg) as floats: finite numbers >= 0, at most ``MAX_PAYLOADS`` of them."""
    if isinstance(payloads, (str, bytes)) or not hasattr(payloads, "__iter__"):
        raise TypeError(f"payloads must be a sequence of numbers (kg), got {type(payloads).__name__}")
    if hasattr(payloads, "__len__") and len(payloads) > MAX_PAYLOADS:
        raise InvalidInputError(f"payloads: {len(payloads)} values; a payload table takes at most {MAX_PAYLOADS}: use fewer steps")
    out: list[float] = []
    for i, m in enumerate(payloads):
        if isinstance(m, (bool, np.bool_)) or not isinstance(m, (int, float, np.integer, np.floating)):
            raise TypeError(f"payloads[{i}] must be a number (kg), got {type(m).__name__} {m!r}")
        if not (np.isfinite(m) and m >= 0):
            raise InvalidInputError(f"payloads[{i}] must be a finite number >= 0 (kg), got {m!r}")
        if len(out) >= MAX_PAYLOADS:
            raise InvalidInputError(f"payloads: more than {MAX_PAYLOADS} values; a payload table takes at most {MAX_PAYLOADS}")
        out.append(float(m))
    return out


#: Limits used within this much of the most used one are all named binding (``binding_margins``).
BINDING_TOLERANCE = 1e-3
#: The width the notes under the payload table are wrapped to.
NOTE_WIDTH = 120
#: The widest row of the payload table: a row naming more binding limits than fit goes on under
#: its binding column.
ROW_WIDTH = 140


def binding_margins(ms: Sequence[Margin], tol: float = BINDING_TOLERANCE) -> list[Margin]:
    """The limits that set a plan's duration: per quantity the most used margin, for every quantity
    used within ``tol`` of the most used margin of all, most used first. Planners stop at the first
    limit they reach, but a jerk-limited plan usually rides two (e.g. the jerk and the torque)
    within rounding of 100 %: naming only the top one names whichever won by 1e-4."""
    if not ms:
        return []
    top = max(m.used for m in ms)
    best: dict[str, Margin] = {}
    for m in sorted(ms, key=lambda m: -m.used):
        if m.used >= top - tol and m.quantity not in best:
            best[m.quantity] = m
    return list(best.values())


def short_margin(m: Margin) -> str:
    """A margin in a few words: ``joint 1 torque 99.7 % (E-F)`` (``m.describe()`` is the long form)."""
    who = f"joint {m.joint} {m.quantity}" if m.joint is not None else m.quantity
    where = f" ({m.segment})" if m.segment else ""
    return f"{who} {100 * max(m.used, 0.0):.1f} %{where}"


@dataclass(frozen=True)
class PayloadEntry:
    """One planner at one payload: its move time and picks per minute under the limits (torque
    included), the paper planner's p1 (None for the time-optimal one), the binding limit, or why
    the payload is infeasible.

    ``binding`` is the most used limit in words (``Margin.describe()``), or the error's message of
    an infeasible entry; ``margins`` every limit's margin of a feasible plan, most used first, and
    ``binding_margins`` the ones that set its move time (``binding_margins()``: every quantity used
    within ``BINDING_TOLERANCE`` of the most used); ``limited_by`` the paper planner's
    ``OptimizeResult.limited_by`` ("bound" when p1 sits at its upper bound with every limit met,
    "limit" for the time-optimal planner); ``error`` the ``InfeasibleError`` (its ``margin``,
    ``parameter``, ``suggested``, ``p1``) or ``InvalidTaskError`` of an infeasible entry."""

    planner: str
    duration: float | None
    picks_per_minute: float | None
    p1: float | None
    binding: str
    feasible: bool
    margins: tuple[Margin, ...] = dataclasses.field(default=(), compare=False)
    limited_by: str | None = None
    error: Exception | None = dataclasses.field(default=None, compare=False)

    @property
    def binding_margins(self) -> list[Margin]:
        """The limits that set the move time, most used first (empty for an infeasible entry)."""
        return binding_margins(self.margins)


@dataclass(frozen=True)
class PayloadRow:
    """One payload (kg) and each planner's result there (``entries``, in the order asked for)."""

    payload: float
    entries: list[PayloadEntry]

    def entry(self, planner: str) -> PayloadEntry:
        """The entry of ``planner`` (``"paper"`` or ``"time-optimal"``)."""
        for e in self.entries:
            if e.planner == planner:
                return e
        raise KeyError(f"no {planner!r} entry in this row; planners: {', '.join(e.planner for e in self.entries)}")


_FRACTION = re.compile(r"\((-?[0-9.]+)% used: the fraction of the way from [^)]*\)")


def _short_error(e: Exception) -> str:
    """An infeasible entry in a few words: the broken limit at the least-violating p1 and the fix."""
    margin, p1 = getattr(e, "margin", None), getattr(e, "p1", None)
    if margin is None:
        text = str(e)
        return text.split(": ", 1)[0] if ": " in text[:80] else text[:60].rstrip() + "…"
    at = f" at p1 {p1:.4g}" if p1 is not None else ""
    parameter, suggested = getattr(e, "parameter", None), getattr(e, "suggested", None)
    fix = f"; try {parameter} ≤ {suggested:.3g}" if parameter is not None and suggested is not None else ""
    return f"{short_margin(margin)}{at}{fix}"


@dataclass(frozen=True)
class PayloadTable:
    """Cycle time and picks per minute against payload, per planner."""

    rows: list[PayloadRow]

    def to_text(self) -> str:
        """The table as ``deltaph payload`` prints it: per payload and planner the move time, picks
        per minute, p1 and the binding limit(s) in a few words (``joint 1 torque 99.7 % (E-F)``; rows
        of at most ``ROW_WIDTH`` characters, more limits than fit on lines of their own under the
        column), then the notes once: what the percentages mean, how the binding
        limits are chosen and, for infeasible entries, what the short form says and one full
        diagnosis (an error without a broken limit, each distinct one once)."""
        lines = [f"{'payload [kg]':>12} {'planner':>12} {'T_move [s]':>10} {'picks/min':>9} {'p1':>7}  binding limit(s)"]
        diagnosed: list[tuple[float, PayloadEntry, Exception]] = []
        errors: list[str] = []
        any_tie = any_bound = False
        for r in self.rows:
            for k, e in enumerate(r.entries):
                head = f"{r.payload:12.3f}" if k == 0 else " " * 12
                if e.feasible and e.duration is not None and e.picks_per_minute is not None:
                    p1 = f"{e.p1:7.4f}" if e.p1 is not None else f"{'—':>7}"
                    named = e.binding_margins
                    any_tie |= len(named) > 1
                    row = f"{head} {e.planner:>12} {e.duration:10.5f} {e.picks_per_minute:9.1f} {p1}  "
                    if e.limited_by == "bound":
                        any_bound = True
                        lines.append(row + "none: p1 at its upper bound (most used " + (short_margin(named[0]) if named else "—") + ")")
                        continue
                    indent = " " * len(row)
                    parts = [short_margin(m) for m in named] or ["—"]
                    for k, part in enumerate(parts):
                        piece = part + ("," if k + 1 < len(parts) else "")
                        if k > 0 and len(row) + 1 + len(piece) > ROW_WIDTH:
                            lines.append(row.rstrip())
                            row = indent
                        row += piece if row == indent or k == 0 else " " + piece
                    lines.append(row)
                    continue
                err = e.error if e.error is not None else InfeasibleError(e.binding)
                if getattr(err, "margin", None) is not None:
                    diagnosed.append((r.payload, e, err))
                    ref = "[1]"
                else:
                    full = str(err)
                    if full not in errors:
                        errors.append(full)
                    ref = f"[{errors.index(full) + 2}]"
                lines.append(f"{head} {e.planner:>12} {'—':>10} {'—':>9} {'—':>7}  infeasible {ref}: {_short_error(err)}")
        notes = [
            "% used: the fraction of the way from 0 to the limit (100 % = at the limit).",
            f"binding limit(s): the most used limit and every other quantity within {100 * BINDING_TOLERANCE:g} % of it; each of "
            "them sets the move time (relaxing any one of them shortens the move, relaxing any other limit does not).",
        ]
        if any_tie:
            notes.append(
                "Several names on a row: with a jerk limit the time-optimal plan runs against the jerk limit and against the "
                "limits it reaches without jerk (e.g. the torque, which grows with the payload) at once, to rounding."
            )
        if any_bound:
            notes.append("p1 at its upper bound: the paper planner's optimum is the bound on p1 ([optimize] bounds); no limit binds.")
        if diagnosed:
            payload, e, err = diagnosed[0]
            notes.append(
                "[1] infeasible: no p1 within the bounds meets every limit. The row names the limit broken most at the "
                "least-violating p1 and, when lowering one of the task's accelerations (m/s²) helps, the value that does. "
                f"In full, at {payload:g} kg ({e.planner}): " + _FRACTION.sub(r"(\1% used)", str(err))
            )
        for i, text in enumerate(errors, 2):
            notes.append(f"[{i}] " + _FRACTION.sub(r"(\1% used)", text))
        return "\n".join(lines + [""] + [textwrap.fill(n, NOTE_WIDTH, subsequent_indent="    ") for n in notes])


def payload_table(
    task: PickPlace,
    robot: DeltaRobot,
    dynamics: DeltaDynamics,
    limits: JointLimits,
    payloads: Sequence[float] | np.ndarray,
    options: OptimizeOptions | None = None,
    planners: Sequence[str] = PAYLOAD_PLANNERS,
) -> PayloadTable:
    """Each planner's fastest move at each payload (kg), under ``limits`` with the motor torques of
    ``dynamics`` at that payload: the heavier the part, the sooner the torque binds and the slower
    the cycle.

    ``"paper"`` is the paper's optimum (``optimize_p1`` with ``options``, bracket by default; the
    task's accelerations are fixed, so it becomes infeasible once they need more torque than the
    limit); ``"time-optimal"`` is ``plan_time_optimal`` with the torque rows (jerk-limited when
    ``limits.jerk`` is set), which slows down instead.

    Raises:
        InvalidInputError: an unknown planner name, a payload that is not a finite number >= 0, or
            more than ``MAX_PAYLOADS`` payloads.
        TypeError: a task, robot, dynamics or limits of the wrong type, or a payload that is not a number.
    """
    if not isinstance(task, PickPlace):
        raise TypeError(f"task must be a deltaph.PickPlace, got {type(task).__name__}")
    _check_types(robot, limits, dynamics, robot_optional=False)
    if not isinstance(dynamics, DeltaDynamics):
        raise TypeError(f"dynamics must be a deltaph.DeltaDynamics (the masses the torques come from), got {type(dynamics).__name__}")
    if not isinstance(limits, JointLimits):
        raise TypeError(f"limits must be a deltaph.JointLimits, got {type(limits).__name__}")
    if options is not None and not isinstance(options, OptimizeOptions):
        raise TypeError(f"options must be a deltaph.OptimizeOptions or None, got {type(options).__name__}")
    if isinstance(planners, str):
        planners = (planners,)
    unknown = [p for p in planners if p not in PAYLOAD_PLANNERS]
    if unknown or not planners:
        raise InvalidInputError(
            f"planners must be a non-empty selection of {', '.join(map(repr, PAYLOAD_PLANNERS))}, got {list(planners)!r}"
        )
    payloads = _payloads(payloads)
    opt = options or OptimizeOptions(method="bracket")
    if opt.method == "time-optimal":
        # The config's choice of planner; the paper entry still needs one of the paper's optimisers.
        opt = dataclasses.replace(opt, method="bracket")
    rows = []
    for m in payloads:
        dyn = dynamics.with_payload(m)
        entries = []
        for planner in planners:
            try:
                if planner == "paper":
                    res = optimize_p1(task, robot, limits, options=opt, dynamics=dyn)
                    duration, p1, ms, binding, limited_by = res.duration, res.p1, res.margins, res.binding, res.limited_by
                else:
                    top = plan_time_optimal(task, robot, limits, dynamics=dyn)
                    duration, p1, ms, binding, limited_by = top.duration, None, top.margins, top.binding, "limit"
                entries.append(
                    PayloadEntry(planner, duration, picks_per_minute(duration), p1, binding.describe(), True, tuple(ms), limited_by)
                )
            except (InfeasibleError, InvalidTaskError) as e:
                entries.append(PayloadEntry(planner, None, None, None, str(e), False, error=e))
        rows.append(PayloadRow(float(m), entries))
    return PayloadTable(rows)


# --- studies at scale: cycle-time maps and design sweeps ------------------------------

METHODS = ("paper", "optimize", "time-optimal")
#: Moves per Rust call of a local study run that reports progress (a few thousand: a chunk is well
#: under a second of planning, and large enough to keep every core busy).
PROGRESS_CHUNK = 4096
DEFAULT_PARTITION = 50_000  # moves per Dask partition: ~0.02 s of planning (paper, no robot), ~5-20 s optimising
#: Bytes a study holds per move at once (an estimate, checked against the memory available before
#: any array is made): the pick and place rows, the batch's results and output arrays, the reason
#: message and its Python string.
BYTES_PER_MOVE = 512
_FEWER = "plan fewer moves: a coarser grid, or the picks in chunks (one call per chunk)"


def _check_method(method: str) -> None:
    if not isinstance(method, str):
        raise TypeError(f"method must be a string, one of {', '.join(repr(m) for m in METHODS)}; got {type(method).__name__}")
    if method not in METHODS:
        raise InvalidInputError(f"method must be one of {', '.join(repr(m) for m in METHODS)}, got {method!r}")


def _nodes(nodes: int | None) -> dict[str, int]:
    """The batch's ``nodes`` keyword when one is given (``plan_batch`` checks it, and refuses it
    with a method other than "time-optimal")."""
    return {} if nodes is None else {"nodes": nodes}


def _check_types(robot: Any, limits: Any, dynamics: Any, robot_optional: bool = True) -> None:
    """``TypeError`` naming the argument for a robot, limits or dynamics of the wrong type."""
    if not (isinstance(robot, DeltaRobot) or (robot_optional and robot is None)):
        raise TypeError(f"robot must be a deltaph.DeltaRobot{' or None' if robot_optional else ''}, got {type(robot).__name__}")
    if limits is not None and not isinstance(limits, JointLimits):
        raise TypeError(f"limits must be a deltaph.JointLimits or None, got {type(limits).__name__}")
    if dynamics is not None and not isinstance(dynamics, DeltaDynamics):
        raise TypeError(f"dynamics must be a deltaph.DeltaDynamics or None, got {type(dynamics).__name__}")


def _points(x: Any, what: str) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{what} must be points (N, 3) in metres, got a string")
    try:
        raw = allocating(lambda: np.asarray(x), f"{what} as an array", _FEWER)
        if raw.dtype.kind == "b":
            raise TypeError(f"{what} must be points (N, 3) in metres, got an array of bools")
        a = allocating(lambda: raw.astype(np.float64, copy=False), f"{what} as a float64 array", _FEWER)
    except (DeltaphError, TypeError):
        raise
    except ValueError as e:  # ragged rows, or text that is not a number
        if "convert" in str(e):
            raise TypeError(f"{what} must be points (N, 3) in metres (numbers): {e}") from None
        raise InvalidInputError(f"{what} must be points of shape (N, 3) in metres: {e}") from None
    if a.ndim == 1 and a.shape == (3,):
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise InvalidInputError(f"{what} must have shape (N, 3) (points in metres), got {a.shape}")
    return np.ascontiguousarray(a)


def plan_partition(
    robot: DeltaRobot | None,
    limits: JointLimits | None,
    dynamics: DeltaDynamics | None,
    picks: np.ndarray,
    places: np.ndarray,
    params: dict[str, Any],
) -> dict[str, Any]:
    """One Rust batch call (``deltaph._core.plan_batch``) on the moves ``picks[i] → places[i]``,
    its results as plain numpy arrays and a list (picklable: this is what a Dask worker runs).
    ``params`` holds the per-move arrays or scalars (clearance_z, transition, vertical_accel,
    horizontal_accel, p1) and the keyword options (method, bounds, rate_hz, check_reachable, nodes)."""
    p = dict(params)
    res = plan_batch(
        robot,
        picks,
        places,
        p.pop("clearance_z"),
        p.pop("transition"),
        p.pop("vertical_accel"),
        p.pop("horizontal_accel"),
        limits=limits,
        dynamics=dynamics,
        **p,
    )
    out: dict[str, Any] = {k: np.asarray(getattr(res, k)) for k in _FIELDS}
    out["reason"] = res.reason
    out["reason_names"] = res.reason_names
    out["quantity_names"] = res.quantity_names
    return out


def _run_part(
    robot: DeltaRobot | None,
    limits: JointLimits | None,
    dynamics: DeltaDynamics | None,
    part: tuple[np.ndarray, np.ndarray, dict[str, Any]],
) -> dict[str, Any]:
    """``plan_partition`` on one scattered partition (picks, places, params)."""
    return plan_partition(robot, limits, dynamics, *part)


_FIELDS = ("duration", "picks_per_minute", "p1", "feasible", "used", "quantity", "joint", "reason_code")


def _slice(v: Any, a: int, b: int) -> Any:
    return v[a:b] if isinstance(v, np.ndarray) and v.ndim == 1 else v


def run_moves(
    robot: DeltaRobot | None,
    limits: JointLimits | None,
    dynamics: DeltaDynamics | None,
    picks: np.ndarray,
    places: np.ndarray,
    params: dict[str, Any],
    client: Any = None,
    partition_size: int = DEFAULT_PARTITION,
    progress: Callable[[int], object] | None = None,
) -> dict[str, Any]:
    """Plans the moves locally (one Rust call on every core) or, with ``client`` (a
    ``dask.distributed.Client``), cut into partitions of ``partition_size`` moves, one Rust call
    each on a worker, gathered in order. The results are the same either way. With ``progress``
    (a local run) the moves are planned in chunks of ``PROGRESS_CHUNK``, and ``progress(k)`` is
    called with the number of moves of each chunk once it is planned (e.g. a ``tqdm``'s ``update``)."""
    n = len(picks)
    if client is None and progress is None:
        return plan_partition(robot, limits, dynamics, picks, places, params)
    if client is None:
        assert progress is not None
        parts = []
        for a in range(0, n, PROGRESS_CHUNK) if n else [0]:
            b = a + PROGRESS_CHUNK
            parts.append(plan_partition(robot, limits, dynamics, picks[a:b], places[a:b], {k: _slice(v, a, b) for k, v in params.items()}))
            progress(len(picks[a:b]))
        return _merge(parts)
    if isinstance(partition_size, bool) or not (isinstance(partition_size, int) and partition_size >= 1):
        raise InvalidInputError(f"partition_size must be an int >= 1 (moves per Dask task), got {partition_size!r}")
    cuts = list(range(0, n, partition_size)) or [0]
    # Unique keys (hash=False): the same robot scattered by two calls must not share a key that the
    # first call's release deletes; None is passed as is.
    shared = [
        client.scatter(x, broadcast=True, hash=False) if x is not None and n > partition_size else x for x in (robot, limits, dynamics)
    ]
    # The partitions' arrays go to the workers as data (scatter), not inside the task graph.
    data = client.scatter(
        hash=False,
        data=[
            (
                picks[a : a + partition_size],
                places[a : a + partition_size],
                {k: _slice(v, a, a + partition_size) for k, v in params.items()},
            )
            for a in cuts
        ],
    )
    futures = [client.submit(_run_part, *shared, part, pure=False) for part in data]
    return _merge(client.gather(futures))


def _merge(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """The results of consecutive partitions as one."""
    out: dict[str, Any] = {k: np.concatenate([p[k] for p in parts]) for k in _FIELDS}
    out["reason"] = [r for p in parts for r in p["reason"]]
    out["reason_names"] = parts[0]["reason_names"]
    out["quantity_names"] = parts[0]["quantity_names"]
    return out


@dataclass(frozen=True)
class CycleTimeMap:
    """Every pick against every place: arrays of shape (len(picks), len(places)).

    ``duration`` (s) and ``picks_per_minute`` (there and back, no dwell) are NaN where the move is
    not feasible; ``feasible`` (bool); ``p1`` the planned (or optimised) p1; ``used`` the binding
    limit's used fraction (NaN without limits); ``reason_code`` (int8, an index into
    ``reason_names``, 0 = "ok") and ``reason`` (str, "" where feasible).
    """

    picks: np.ndarray
    places: np.ndarray
    duration: np.ndarray
    picks_per_minute: np.ndarray
    feasible: np.ndarray
    p1: np.ndarray
    used: np.ndarray
    reason_code: np.ndarray
    reason: np.ndarray
    reason_names: tuple[str, ...]
    method: str

    @property
    def shape(self) -> tuple[int, int]:
        """(len(picks), len(places))."""
        return (len(self.picks), len(self.places))

    @property
    def feasible_fraction(self) -> float:
        """The fraction of the moves that are feasible."""
        return float(self.feasible.mean()) if self.feasible.size else 0.0

    def save(self, path: str | Path) -> Path:
        """Writes the map: ``.npz`` (every array) or ``.csv`` (one row per move: pick and place
        coordinates, duration, picks per minute, feasible, p1, used, reason)."""
        path = Path(path)
        if path.suffix == ".npz":
            np.savez_compressed(
                path,
                picks=self.picks,
                places=self.places,
                duration=self.duration,
                picks_per_minute=self.picks_per_minute,
                feasible=self.feasible,
                p1=self.p1,
                used=self.used,
                reason_code=self.reason_code,
                reason=self.reason.astype(str),
                reason_names=np.array(self.reason_names),
            )
        elif path.suffix == ".csv":
            import csv

            with path.open("w", newline="") as f:
                w = csv.writer(f)
                head = ["pick_x", "pick_y", "pick_z", "place_x", "place_y", "place_z"]
                w.writerow([*head, "duration", "picks_per_minute", "feasible", "p1", "used", "reason"])
                for i, a in enumerate(self.picks):
                    for j, g in enumerate(self.places):
                        w.writerow(
                            [*(f"{x:.9g}" for x in a), *(f"{x:.9g}" for x in g)]
                            + [f"{self.duration[i, j]:.9g}", f"{self.picks_per_minute[i, j]:.9g}", int(self.feasible[i, j])]
                            + [f"{self.p1[i, j]:.9g}", f"{self.used[i, j]:.9g}", self.reason[i, j]]
                        )
        else:
            raise InvalidInputError(f"{path}: the map is written as .npz or .csv, got the suffix {path.suffix!r}")
        return path


def _cell_clearance(cell: Any, picks: np.ndarray, places: np.ndarray, params: dict[str, Any]) -> tuple[np.ndarray, dict[int, str]]:
    """The clearance height of every move from ``cell`` (its swept-part clearance line); moves the
    cell refuses get NaN and their message."""
    cz = np.empty(len(picks))
    failed: dict[int, str] = {}
    for k, (a, g) in enumerate(zip(picks, places, strict=True)):
        try:
            cz[k] = cell.clearance_line(tuple(a), tuple(g)).clearance_z
        except DeltaphError as e:
            cz[k], failed[k] = np.nan, f"cell: {e}"
    return cz, failed


def cycle_time_map(
    robot: DeltaRobot | None,
    limits: JointLimits | None,
    picks: Any,
    places: Any,
    clearance_z: float = -0.75,
    transition: float = 0.02,
    method: str = "paper",
    cell: Any = None,
    dynamics: DeltaDynamics | None = None,
    client: Any = None,
    partition_size: int = DEFAULT_PARTITION,
    *,
    vertical_accel: float = 15.0,
    horizontal_accel: float = 30.0,
    p1: float = 0.5,
    bounds: tuple[float, float] = P1_BOUNDS,
    rate_hz: float = 1000.0,
    check_reachable: bool = True,
    progress: Callable[[int], object] | None = None,
    nodes: int | None = None,
) -> CycleTimeMap:
    """The cycle time of every pick (P, 3) against every place (Q, 3) as (P, Q) arrays.

    ``method="paper"``: the paper's plan at ``p1`` (with ``limits``, moves that break them are not
    feasible; with ``robot`` and ``check_reachable``, moves with an unreachable tick are not);
    ``"optimize"``: the largest feasible p1 within ``bounds`` per move (needs robot and limits, as
    ``optimize_p1(method="bracket")``); ``"time-optimal"``: the time-optimal planner per move under
    ``limits`` (needs robot and limits) on a grid of ``nodes`` (default 300; fewer plan faster and
    a little slower motions: with a jerk limit, 100 nodes about 2.4 times as fast, moves 0.7 %
    longer on average, BENCHMARKS.md). ``cell`` (a ``deltaph.Cell``) gives each move its own
    clearance height instead of ``clearance_z``. With ``client`` (a
    ``dask.distributed.Client``) the P·Q moves run in partitions of ``partition_size`` on the
    cluster; the results are identical to the local run. ``progress`` (local runs) is called with
    the number of moves planned as each chunk of ``PROGRESS_CHUNK`` moves finishes, e.g.
    ``progress=tqdm(total=P * Q).update``.
    """
    _check_method(method)
    _check_types(robot, limits, dynamics)
    a, g = _points(picks, "picks"), _points(places, "places")
    nq = len(g)
    n = len(a) * nq
    # Sized before anything is made: a map too large for memory is a ResourceError, not an abort.
    check_memory(n * BYTES_PER_MOVE, f"cycle_time_map: {len(a)} picks × {nq} places = {n} moves", _FEWER)
    pa = allocating(lambda: np.repeat(a, nq, axis=0), f"cycle_time_map: the {n} pick rows", _FEWER)
    pg = allocating(lambda: np.tile(g, (len(a), 1)), f"cycle_time_map: the {n} place rows", _FEWER)
    params: dict[str, Any] = {
        "clearance_z": clearance_z,
        "transition": transition,
        "vertical_accel": vertical_accel,
        "horizontal_accel": horizontal_accel,
        "method": method,
        "p1": p1,
        "bounds": tuple(bounds),
        "rate_hz": rate_hz,
        "check_reachable": check_reachable,
        **_nodes(nodes),
    }
    failed: dict[int, str] = {}
    if cell is not None:
        params["clearance_z"], failed = _cell_clearance(cell, pa, pg, params)
    out = run_moves(robot, limits, dynamics, pa, pg, params, client, partition_size, None if client is not None else progress)
    reason = np.array(out["reason"], dtype=object)
    for k, msg in failed.items():
        reason[k] = msg
    shape = (len(a), nq)
    return CycleTimeMap(
        picks=a,
        places=g,
        duration=out["duration"].reshape(shape),
        picks_per_minute=out["picks_per_minute"].reshape(shape),
        feasible=out["feasible"].reshape(shape),
        p1=out["p1"].reshape(shape),
        used=out["used"].reshape(shape),
        reason_code=out["reason_code"].reshape(shape),
        reason=reason.reshape(shape),
        reason_names=tuple(out["reason_names"]),
        method=method,
    )


@dataclass(frozen=True)
class DesignRow:
    """One robot of a design sweep over the fixed moves."""

    robot: DeltaRobot
    feasible_fraction: float
    mean_duration: float
    picks_per_minute: float
    reachable_fraction: float  # moves whose every tick the robot reaches (feasible or not within the limits)


@dataclass(frozen=True)
class DesignSweep:
    """A design sweep: one row per robot; ``best`` the robot with the most picks per minute among
    those that make at least ``required_fraction`` of the moves (None if none does)."""

    rows: list[DesignRow]
    required_fraction: float

    @property
    def best(self) -> DesignRow | None:
        ok = [r for r in self.rows if r.feasible_fraction >= self.required_fraction and np.isfinite(r.picks_per_minute)]
        return max(ok, key=lambda r: r.picks_per_minute) if ok else None

    def to_text(self) -> str:
        """The sweep as a table."""
        lines = [
            f"{'R [m]':>7} {'r [m]':>7} {'r_f [m]':>7} {'r_e [m]':>7} {'reachable':>9} {'feasible':>8} {'T_mean [s]':>10} {'picks/min':>9}"
        ]
        for r in self.rows:
            b = r.robot
            lines.append(
                f"{b.base_radius:7.3f} {b.platform_radius:7.3f} {b.upper_arm:7.3f} {b.lower_arm:7.3f} "
                f"{100 * r.reachable_fraction:8.1f}% {100 * r.feasible_fraction:7.1f}% {r.mean_duration:10.5f} {r.picks_per_minute:9.1f}"
            )
        return "\n".join(lines)


def _fraction(mask: np.ndarray) -> float:
    return float(mask.mean()) if mask.size else 0.0


def _seq(x: float | Sequence[float], what: str) -> list[float]:
    """A number or a sequence of numbers named ``what`` as a list (bools and strings refused)."""
    items: list[Any] = list(np.ravel(x)) if isinstance(x, (list, tuple, np.ndarray)) else [x]
    for i, v in enumerate(items):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{what}[{i}] must be a number (m), got {type(v).__name__} {v!r}")
    if not items:
        raise InvalidInputError(f"{what} must hold at least one value (m)")
    return [float(v) for v in items]


def design_sweep(
    limits: JointLimits | None,
    picks: Any,
    places: Any,
    *,
    base_radius: float | Sequence[float],
    platform_radius: float | Sequence[float],
    upper_arm: float | Sequence[float],
    lower_arm: float | Sequence[float],
    arm_angles: Sequence[float] | None = None,
    clearance_z: float = -0.75,
    transition: float = 0.02,
    vertical_accel: float = 15.0,
    horizontal_accel: float = 30.0,
    method: str = "paper",
    p1: float = 0.5,
    bounds: tuple[float, float] = P1_BOUNDS,
    dynamics: DeltaDynamics | None = None,
    rate_hz: float = 1000.0,
    required_fraction: float = 1.0,
    client: Any = None,
    partition_size: int = DEFAULT_PARTITION,
    nodes: int | None = None,
) -> DesignSweep:
    """The fixed moves ``picks[i] → places[i]`` on every robot of the grid of dimensions (each a
    number or a sequence; the sweep is their product). Per robot: the feasible fraction of the
    moves, the reachable fraction (every tick reached, within the limits or not) and the picks per
    minute of the feasible ones (60 / (2·mean duration)); ``best`` is the
    fastest robot that makes at least ``required_fraction`` of them. ``nodes``: the time-optimal
    planner's grid (``method="time-optimal"``), as in :func:`cycle_time_map`."""
    _check_method(method)
    _check_types(None, limits, dynamics)
    if isinstance(required_fraction, bool) or not isinstance(required_fraction, (int, float)) or not 0 <= required_fraction <= 1:
        raise InvalidInputError(f"required_fraction must be a number in [0, 1], got {required_fraction!r}")
    a, g = _points(picks, "picks"), _points(places, "places")
    if len(a) != len(g):
        raise InvalidInputError(f"picks has {len(a)} rows and places {len(g)}: a design sweep takes one place per pick")
    dims = [
        _seq(base_radius, "base_radius"),
        _seq(platform_radius, "platform_radius"),
        _seq(upper_arm, "upper_arm"),
        _seq(lower_arm, "lower_arm"),
    ]
    robots = math.prod(len(d) for d in dims)
    # One robot's batch at a time, and one row per robot.
    check_memory(
        len(a) * BYTES_PER_MOVE + robots * 1024, f"design_sweep: {robots} robots × {len(a)} moves", "sweep fewer dimensions or moves"
    )
    params: dict[str, Any] = {
        "clearance_z": clearance_z,
        "transition": transition,
        "vertical_accel": vertical_accel,
        "horizontal_accel": horizontal_accel,
        "method": method,
        "p1": p1,
        "bounds": tuple(bounds),
        "rate_hz": rate_hz,
        "check_reachable": True,
        **_nodes(nodes),
    }
    rows = []
    for dim in itertools.product(*dims):
        base, platform, upper, lower = dim
        robot = DeltaRobot(base, platform, upper, lower, arm_angles=arm_angles)
        out = run_moves(robot, limits, dynamics, a, g, params, client, partition_size)
        ok = out["feasible"]
        mean = float(out["duration"][ok].mean()) if ok.any() else float("nan")
        names = list(out["reason_names"])
        codes = out["reason_code"]
        reach = ~np.isin(codes, [names.index("unreachable"), names.index("singular"), names.index("invalid_task")])
        rows.append(DesignRow(robot, _fraction(ok), mean, picks_per_minute(mean) if ok.any() else float("nan"), _fraction(reach)))
    return DesignSweep(rows, required_fraction)


@dataclass(frozen=True)
class LineSweep:
    """A line simulated over a grid of belt speeds (m/s) and arrival rates (parts a minute), the
    same arrivals' seed at every point: ``missed``, ``parts``, ``picks_per_minute`` and
    ``closest`` (the least ``lower_bound`` of the line's ``StationClearance`` there, m; +inf when no
    two stations can reach each other) are arrays of shape (len(belt_speed), len(rate_per_min))."""

    belt_speed: np.ndarray
    rate_per_min: np.ndarray
    missed: np.ndarray
    parts: np.ndarray
    picks_per_minute: np.ndarray
    closest: np.ndarray

    @property
    def miss_rate(self) -> np.ndarray:
        """Missed over all parts at each point (0 where there were none)."""
        return np.divide(self.missed, self.parts, out=np.zeros_like(self.missed, dtype=float), where=self.parts > 0)


def _line_point(
    line: Any, speed: float, rate: float, duration: float, start: Any, lateral: Any, seed: int
) -> tuple[int, int, float, float]:
    """One point of :func:`line_sweep`: (missed, parts, picks per minute, closest)."""
    from deltaph._core import Conveyor
    from deltaph.line import arrivals

    belt = Conveyor(direction=line.infeed.direction, speed=speed)
    moved = line.with_infeed(belt)
    parts = arrivals(rate_per_min=rate, start=start, duration=duration, conveyor=belt, lateral=lateral, seed=seed)
    res = moved.simulate(parts, duration=duration)
    closest = min((c.lower_bound for c in res.clearances), default=math.inf)
    return res.missed, len(res.parts), res.picks_per_minute, closest


def line_sweep(
    line: Any,
    *,
    belt_speed: Sequence[float],
    rate_per_min: Sequence[float],
    duration: float,
    start: Sequence[float],
    lateral: tuple[float, float] = (0.0, 0.0),
    seed: int = 0,
    client: Any = None,
) -> LineSweep:
    """Simulates ``line`` (a ``deltaph.Line``) at every belt speed and arrival rate: Poisson
    arrivals (``deltaph.arrivals`` from ``start`` with ``lateral`` spread and ``seed``) over
    ``duration`` s. With ``client`` (a ``dask.distributed.Client``) each point is one task on a
    worker; the results are the same as without.

    Raises:
        InvalidInputError: an empty grid, a speed the belt refuses, a rate that is not positive.
        TypeError: a line whose objects cannot be sent to Dask workers (a ``Cell`` does not pickle).
    """
    speeds = np.asarray(belt_speed, dtype=float).ravel()
    rates = np.asarray(rate_per_min, dtype=float).ravel()
    if speeds.size == 0 or rates.size == 0:
        raise InvalidInputError("belt_speed and rate_per_min must each have at least one value")
    points = [(float(v), float(r)) for v in speeds for r in rates]
    args = (duration, tuple(start), tuple(lateral), int(seed))
    if client is None:
        out = [_line_point(line, v, r, *args) for v, r in points]
    else:
        futures = [client.submit(_line_point, line, v, r, *args, pure=False) for v, r in points]
        out = client.gather(futures)
    shape = (speeds.size, rates.size)
    return LineSweep(
        belt_speed=speeds,
        rate_per_min=rates,
        missed=np.array([o[0] for o in out], dtype=int).reshape(shape),
        parts=np.array([o[1] for o in out], dtype=int).reshape(shape),
        picks_per_minute=np.array([o[2] for o in out], dtype=float).reshape(shape),
        closest=np.array([o[3] for o in out], dtype=float).reshape(shape),
    )
