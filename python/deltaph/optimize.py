"""Cycle-time optimisation of the mid-curve speed ratio p1 under joint limits (Section 3.3).

The paper minimises T_all (eq. 44 / 47) over p1 (with p2 = p1) subject to joint position, velocity
and acceleration limits (eq. 43 / 46) by an interior-point method. T_all falls strictly as p1 grows
— p1 enters eq. (44) and eq. (47) only through the positive terms ``l_PH / ((7 + 8 p1)/15 · V)``,
whose derivative in p1 is ``−8/15 · l_PH / ((7 + 8 p1)/15)² / V < 0`` — so the optimum is the largest
feasible p1. ``method="bracket"`` uses that: it walks down from the upper bound to the first
feasible p1 and brackets the binding limit's margin with a scipy root finder.

Constraint values are the exact extremes of θ, θ̇, θ̈ over the cycle (``Trajectory.joint_extremes``:
every phase sampled at least 64 times and at the controller rate, every sampled local extreme
refined; within 1e-6 relative of the true extreme whatever the phase durations).
"""

from __future__ import annotations

import math
import numbers
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from deltaph._core import (
    DEFAULT_P1_BOUNDS,
    MAX_NODES,
    MAX_P1,
    MIN_NODES,
    P1_GRID,
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    PickPlace,
    TimeOptimalResult,
    Trajectory,
    optimize_p1_bracket,
    plan,
    plan_time_optimal,
)
from deltaph._core import peak_usage_grid as _core_grid
from deltaph.limits import CartesianLimits, JointLimits, Margin, margins

METHODS = ("interior-point", "bracket", "time-optimal")
#: The default p1 search range, ``0 <= lo < hi <= MAX_P1``: the one Python home of the default of
#: ``OptimizeOptions``, ``optimize_p1``, the TOML ``[optimize]`` table and the studies (read from the
#: Rust core's ``DEFAULT_P1_BOUNDS``, the default of its bindings, so the two cannot drift).
P1_BOUNDS: tuple[float, float] = DEFAULT_P1_BOUNDS
__all__ = [
    "MAX_P1",
    "P1_BOUNDS",
    "InfeasibleError",
    "OptimizeOptions",
    "OptimizeResult",
    "SweepResult",
    "TimeOptimalResult",
    "optimize_p1",
    "plan_time_optimal",
    "sweep_p1",
]


@dataclass(frozen=True)
class OptimizeOptions:
    """How ``optimize_p1`` searches, and the one home of its defaults (the TOML ``[optimize]`` table
    and the CLI take theirs from here). Validated on construction.

    ``p1`` is ``"auto"`` (optimise) or a fixed value; ``p2`` a fixed value or None (p2 = p1);
    ``bounds`` the p1 search range, ``0 <= lo < hi <= MAX_P1``; ``method`` ``"interior-point"`` (the
    paper's) or ``"bracket"`` (same p1 to 1e-3, fewer evaluations), or, for the TOML and the CLI,
    ``"time-optimal"`` (``plan_time_optimal`` instead of the paper's speed laws); ``rate_hz`` the controller
    rate of the limit checks; ``solver_options`` passed to scipy's trust-constr over ``IP_OPTIONS``;
    ``nodes`` the time-optimal planner's grid wherever the TOML and the CLI plan with it (an int in
    ``[MIN_NODES, MAX_NODES]``; None: the planner's default, 300; fewer plan faster and a little
    slower motions, see the planners page).

    Raises:
        InvalidInputError: an unknown method, bounds not in ``0 <= lo < hi <= MAX_P1``, a rate outside
            (0, 1e6] Hz, p1 or p2 negative or over MAX_P1, p2 set with p1 = "auto", or nodes not an int
            in ``[MIN_NODES, MAX_NODES]``.

    Examples:
        >>> deltaph.OptimizeOptions(method="bracket").bounds
        (0.05, 2.0)
        >>> deltaph.OptimizeOptions(p1=0.7).p1
        0.7
    """

    p1: str | float = "auto"
    p2: float | None = None
    bounds: tuple[float, float] = P1_BOUNDS
    method: str = "interior-point"
    rate_hz: float = 1000.0
    solver_options: dict | None = None
    nodes: int | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InvalidInputError(f"method must be 'interior-point' or 'bracket', got {self.method!r}")
        object.__setattr__(self, "bounds", _check_bounds(self.bounds))
        r = self.rate_hz
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not (math.isfinite(r) and 0 < r <= 1e6):
            raise InvalidInputError(f"rate_hz must be a number in (0, 1e6] Hz (a controller rate), got {r!r}")
        if self.p1 != "auto":
            _check_p1("p1", self.p1)
        elif self.p2 is not None:
            raise InvalidInputError("p2 cannot be set with p1 = 'auto' (the optimiser uses p2 = p1)")
        if self.p2 is not None:
            _check_p1("p2", self.p2)
        n = self.nodes
        if n is not None:
            if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral) or not MIN_NODES <= n <= MAX_NODES:
                grid = "the time-optimal planner's grid"
                raise InvalidInputError(f"nodes must be an integer in [{MIN_NODES}, {MAX_NODES}] ({grid}), got {n!r}")
            object.__setattr__(self, "nodes", int(n))


def _check_p1(name: str, p: object, auto: bool = True) -> None:
    """A fixed p1 (or p2): a number in [0, MAX_P1]; ``auto``: where "auto" is the other choice."""
    if isinstance(p, bool) or not isinstance(p, (int, float)) or not (math.isfinite(p) and 0 <= p <= MAX_P1):
        choice = '"auto" or ' if auto else ""
        raise InvalidInputError(f"{name} must be {choice}a number in [0, {MAX_P1:g}], got {p!r}")


IP_OPTIONS = {"xtol": 1e-10, "gtol": 1e-10, "maxiter": 500, "initial_barrier_parameter": 1e-4, "initial_barrier_tolerance": 1e-4}


class InfeasibleError(DeltaphError):
    """No p1 within the bounds meets every joint limit.

    ``margin`` is the limit broken at the least-violating p1 ``p1``; ``parameter`` names the task
    parameter that would make the task feasible and ``suggested`` its value (None when no speed
    setting helps, e.g. a joint position limit); ``time_optimal`` the cycle time (s) of
    ``plan_time_optimal`` on the same task and limits when it plans the task, else None.
    """

    def __init__(
        self,
        message: str,
        margin: Margin | None = None,
        parameter: str | None = None,
        suggested: float | None = None,
        p1: float | None = None,
        time_optimal: float | None = None,
    ):
        super().__init__(message)
        self.margin = margin
        self.parameter = parameter
        self.suggested = suggested
        self.p1 = p1
        self.time_optimal = time_optimal


@dataclass
class OptimizeResult:
    """The optimum of ``optimize_p1``.

    ``binding`` is the most-used joint limit at the optimum (the one that binds unless
    ``limited_by == "bound"``, when p1 sits at its upper bound with every limit met).
    """

    p1: float
    duration: float
    trajectory: Trajectory
    binding: Margin
    margins: list[Margin]
    evaluations: int
    wall_time: float
    method: str
    limited_by: str
    details: dict = field(default_factory=dict)


class _Problem:
    """One optimisation problem: plans per p1, evaluates its limit usage in Rust (exact extremes),
    counts the cycle evaluations (each a pass over the whole cycle), caches by p1."""

    def __init__(
        self,
        task: PickPlace,
        robot: DeltaRobot,
        limits: JointLimits,
        rate_hz: float,
        dynamics: DeltaDynamics | None = None,
        tcp: CartesianLimits | None = None,
    ):
        self.task, self.robot, self.limits, self.rate_hz, self.dynamics, self.tcp = task, robot, limits, rate_hz, dynamics, tcp
        self.evaluations = 0
        self._plans: dict[float, Trajectory] = {}
        self._worst: dict[float, float] = {}
        self._vectors: dict[float, np.ndarray] = {}

    def trajectory(self, p1: float) -> Trajectory:
        p1 = float(p1)
        if p1 not in self._plans:
            self._plans[p1] = plan(self.task, p1)
        return self._plans[p1]

    def worst(self, p1: float) -> float:
        """The most-used fraction of any limit."""
        key = float(p1)
        if key not in self._worst:
            self.evaluations += 1
            self._worst[key] = self.trajectory(key).peak_usage(self.robot, self.limits, self.rate_hz, self.dynamics, self.tcp).used
        return self._worst[key]

    def grid(self, p1s: Sequence[float] | np.ndarray) -> np.ndarray:
        """``worst`` at many p1 in one call: planned and evaluated in Rust on every core."""
        self.evaluations += len(p1s)
        used = _core_grid(self.task, self.robot, np.asarray(p1s, dtype=np.float64), self.limits, self.rate_hz, self.dynamics, tcp=self.tcp)
        for p, u in zip(p1s, used, strict=False):
            self._worst[float(p)] = float(u)
        return used

    def used_vector(self, p1: float) -> np.ndarray:
        """Every limit's used fraction, in the core's fixed order."""
        p1 = float(p1)
        if p1 not in self._vectors:
            self.evaluations += 1
            ms = self.trajectory(p1).margins(self.robot, self.limits, self.rate_hz, self.dynamics, self.tcp)
            self._vectors[p1] = np.array([m.used for m in ms])
        return self._vectors[p1]


def _check_bounds(bounds: tuple[float, float]) -> tuple[float, float]:
    if isinstance(bounds, (str, bytes)) or not hasattr(bounds, "__iter__"):
        raise TypeError(f"bounds must be a (lo, hi) pair of numbers, got {type(bounds).__name__} {bounds!r}")
    items = list(bounds)
    if any(isinstance(b, (bool, np.bool_)) or not isinstance(b, (int, float, np.integer, np.floating)) for b in items):
        raise TypeError(f"bounds must be a (lo, hi) pair of numbers, got {bounds!r}")
    try:
        lo, hi = (float(b) for b in items)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"bounds must be a (lo, hi) pair of finite numbers, got {bounds!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise InvalidInputError(f"bounds must satisfy 0 <= lo < hi (p1 < 0 makes the PH speed negative), got ({lo}, {hi})")
    if hi > MAX_P1:
        raise InvalidInputError(
            f"bounds: the upper p1 bound {hi:g} is above {MAX_P1:g}: the PH phases would last about 1/p1 of their p1 = 1 duration "
            f"and accelerate p1² times harder; the paper's optima lie near 0.5, bounds={P1_BOUNDS} is the default"
        )
    return lo, hi


def _check_args(task: object, robot: object, limits: object, required: bool = False) -> None:
    """``TypeError`` naming ``task``, ``robot`` or ``limits`` when one is of the wrong type
    (``limits`` may be None unless ``required``)."""
    if not isinstance(task, PickPlace):
        raise TypeError(f"task must be a deltaph.PickPlace, got {type(task).__name__} {task!r}")
    if not isinstance(robot, DeltaRobot):
        raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(robot).__name__}")
    if not (isinstance(limits, JointLimits) or (limits is None and not required)):
        raise TypeError(
            f"limits must be a deltaph.JointLimits{'' if required else ' or None'} "
            f"(e.g. JointLimits(position=0.6, velocity=4.0, acceleration=70.0)), got {type(limits).__name__}"
        )


def _speed_parameter(m: Margin) -> str | None:
    """The task parameter that scales the speeds in the phase of margin ``m``."""
    if m.quantity == "position":
        return None
    return "horizontal_accel" if m.phase.startswith(("3", "4")) else "vertical_accel"


def _pose_outside_position_range(prob: _Problem) -> str | None:
    """A message when the pick or place pose itself is outside the joint position limits (no p1 can
    help then), else None."""
    ranges = prob.limits.position
    for name, point in (("pick", prob.task.pick), ("place", prob.task.place)):
        theta = prob.robot.inverse(point)
        for j, (th, (lo, hi)) in enumerate(zip(theta, ranges, strict=True)):
            if not lo <= th <= hi:
                return (
                    f"the {name} pose is outside the joint position range: joint {j + 1} is at {th:.4f} rad there, "
                    f"the limit is [{lo:g}, {hi:g}] rad; no speed setting helps: "
                    "widen limits.position, or move the pick, place or clearance_z"
                )
    return None


def _time_optimal_hint(prob: _Problem) -> tuple[str, float | None]:
    """When ``plan_time_optimal`` plans the task under the same limits: the sentence that says so
    and how to use it, and its cycle time (s); else ("", None)."""
    try:
        opt = plan_time_optimal(prob.task, prob.robot, prob.limits, prob.tcp, prob.dynamics)
    except DeltaphError:
        return "", None
    if any(m.used > 1.0 + 1e-9 for m in opt.margins):
        return "", None
    return (
        f'; the time-optimal planner plans this task in {opt.duration:.4g} s: set method = "time-optimal" in [optimize] '
        "(or in [cycle]) or use deltaph.plan_time_optimal",
        opt.duration,
    )


def _diagnose(prob: _Problem, lo: float, hi: float) -> InfeasibleError:
    """Builds the InfeasibleError: the limit broken at the least-violating p1, the fix, and the
    time-optimal planner when it plans the task."""
    err = _diagnose_paper(prob, lo, hi)
    hint, duration = _time_optimal_hint(prob)
    if not hint:
        return err
    return InfeasibleError(str(err) + hint, err.margin, err.parameter, err.suggested, err.p1, duration)


def _diagnose_paper(prob: _Problem, lo: float, hi: float) -> InfeasibleError:
    """The InfeasibleError of the paper's planner: the limit broken at the least-violating p1 and
    the task change that fixes it."""
    outside = _pose_outside_position_range(prob)
    if outside is not None:
        worst = next(
            m
            for m in margins(prob.trajectory(lo), prob.robot, prob.limits, prob.rate_hz, prob.dynamics, prob.tcp)
            if m.quantity == "position"
        )
        return InfeasibleError(outside, worst, p1=lo)
    grid = np.linspace(lo, hi, P1_GRID)
    best = float(grid[int(np.argmin(prob.grid(grid)))])
    m = margins(prob.trajectory(best), prob.robot, prob.limits, prob.rate_hz, prob.dynamics, prob.tcp)[0]
    head = f"no p1 in [{lo:g}, {hi:g}] meets every joint limit: at the least-violating p1 = {best:.4g}, {m.describe()}"
    if m.quantity == "torque" and prob.dynamics is not None:
        head += f" (a lighter payload than {prob.dynamics.payload:g} kg lowers every torque; a lower speed lowers the inertial part)"
    primary = _speed_parameter(m)
    if primary is None:
        return InfeasibleError(
            head + "; no speed setting changes the joint positions: move the pick, place or clearance_z, or mount the robot "
            "differently (arm_angles), so that the path stays inside the joint range",
            m,
            p1=best,
        )
    coarse = np.linspace(lo, hi, 9)[::-1]
    tried = []
    for lever in (primary, "vertical_accel" if primary == "horizontal_accel" else "horizontal_accel"):
        value = _lowest_feasible(prob, lever, coarse)
        if value is not None:
            current = getattr(prob.task, lever)
            return InfeasibleError(
                head + f"; lower {lever} from {current:g} to {value:g} m/s² (or below) to make the task feasible", m, lever, value, best
            )
        tried.append(lever)
    return InfeasibleError(head + f"; lowering {' or '.join(tried)} alone does not make it feasible", m, primary, None, best)


def _lowest_feasible(prob: _Problem, lever: str, p_grid: Sequence[float] | np.ndarray) -> float | None:
    """The largest value of the acceleration ``lever`` (3 significant digits, rounded down) at
    which some p1 of ``p_grid`` meets every limit, searching down to 1/1000 of the current value;
    None when none does."""
    current = getattr(prob.task, lever)

    def feasible(value: float) -> bool | None:
        """True/False, or None when the task itself is invalid at that value."""
        try:
            args: dict[str, Any] = {**prob.task.to_dict(), lever: value}
            task = PickPlace(**args)
            sub = _Problem(task, prob.robot, prob.limits, prob.rate_hz, prob.dynamics, prob.tcp)
            return bool((sub.grid(p_grid) <= 1.0).any())
        except DeltaphError:
            return None

    # Lower accelerations slow every phase down, so feasibility is gained going down; the task may
    # become invalid first (a Case 1 top too short for the speed change), which bounds the search.
    a, b = math.log(current * 1e-3), math.log(current)
    while feasible(math.exp(a)) is None and b - a > 1e-3:
        a = 0.5 * (a + b)
    if not feasible(math.exp(a)):
        return None
    for _ in range(16):
        c = 0.5 * (a + b)
        a, b = (c, b) if feasible(math.exp(c)) else (a, c)
    value = float(f"{math.exp(a):.3g}")
    if value > math.exp(a):  # rounded up: step down to stay on the feasible side
        value = float(f"{math.exp(a) * 0.995:.3g}")
    return value


def optimize_p1(
    task: PickPlace,
    robot: DeltaRobot,
    limits: JointLimits,
    bounds: tuple[float, float] | None = None,
    method: str | None = None,
    rate_hz: float | None = None,
    options: OptimizeOptions | dict | None = None,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
) -> OptimizeResult:
    """Minimises T_all over p1 (p2 = p1) under ``limits`` (and ``tcp``); see the module docstring.

    How it searches is ``options``, an ``OptimizeOptions`` (the TOML ``[optimize]`` table's type), or
    ``bounds``, ``method`` and ``rate_hz`` one by one (not both): by default ``P1_BOUNDS`` (0.05, 2.0),
    ``"interior-point"`` (scipy ``minimize(method="trust-constr")``, as the paper) and 1000 Hz;
    ``method="bracket"`` finds the largest feasible p1 by root bracketing (same answer to 1e-3,
    fewer evaluations, no scipy). ``OptimizeOptions.solver_options`` are passed to trust-constr over
    deltaph's ``IP_OPTIONS`` (a plain dict as ``options`` is taken as those, as before). The options'
    ``p1`` and ``p2`` are ignored: p1 is what is optimised, with p2 = p1.
    With ``dynamics`` (a ``DeltaDynamics``) the motor torques are limited too (``limits.torque``).
    Raises ``InfeasibleError`` when no p1 in ``bounds`` meets every limit. ``wall_time`` is the
    time the call took, from its start to its return: the first ``"interior-point"`` call of a
    process includes the one-off import of scipy (``"bracket"`` does not need scipy).

    Args:
        task: the ``PickPlace``.
        robot: the ``DeltaRobot``.
        limits: the ``JointLimits`` (rad, rad/s, rad/s², optionally rad/s³ and N·m).
        bounds: the p1 search range (lo, hi), ``0 <= lo < hi <= MAX_P1``.
        method: ``"interior-point"`` or ``"bracket"``.
        rate_hz: the controller rate of the limit checks (Hz).
        options: an ``OptimizeOptions`` (instead of ``bounds``, ``method``, ``rate_hz``), or a dict
            of extra scipy trust-constr options.
        dynamics: a ``DeltaDynamics`` (needed for ``limits.torque``).
        tcp: a ``CartesianLimits`` for the TCP, or None.

    Returns:
        An ``OptimizeResult``: ``p1``, ``duration`` (s), ``trajectory``, ``binding``, ``margins``,
        ``evaluations``, ``wall_time`` (s), ``method``, ``limited_by`` ("joint limit" or "bound").

    Raises:
        InfeasibleError: no p1 in ``bounds`` meets every limit; names the limit, joint, amount, phase
            and the task change that fixes it (``parameter``, ``suggested``).
        TypeError: an argument of the wrong type (e.g. ``limits`` as a dict).
        InvalidInputError: bad bounds, method or rate; ``options`` with ``method="time-optimal"``
            (that is ``plan_time_optimal``); ``options`` together with ``bounds``, ``method`` or ``rate_hz``.

    Examples:
        >>> import deltaph.paper
        >>> cfg = deltaph.paper.cell("case2")
        >>> res = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, method="bracket")
        >>> round(res.p1, 3), res.binding.quantity, res.binding.joint
        (0.445, 'acceleration', 1)
        >>> same = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, options=deltaph.OptimizeOptions(method="bracket"))
        >>> same.p1 == res.p1
        True
    """
    start = time.perf_counter()  # wall_time: the time the caller waits, imports included
    if not isinstance(task, PickPlace):
        raise TypeError(f"task must be a deltaph.PickPlace, got {type(task).__name__}")
    if not isinstance(robot, DeltaRobot):
        raise TypeError(f"robot must be a deltaph.DeltaRobot, got {type(robot).__name__}")
    if not isinstance(limits, JointLimits):
        raise TypeError(
            "limits must be a deltaph.JointLimits (e.g. JointLimits(position=0.6, velocity=4.0, acceleration=70.0)), "
            f"got {type(limits).__name__}"
        )
    if isinstance(options, OptimizeOptions):
        given = [name for name, v in (("bounds", bounds), ("method", method), ("rate_hz", rate_hz)) if v is not None]
        if given:
            raise InvalidInputError(
                f"{', '.join(given)} given both as arguments and in options: set them once, in options=OptimizeOptions(...)"
            )
        opt = options
    elif options is None or isinstance(options, dict):
        d = OptimizeOptions()
        opt = OptimizeOptions(
            bounds=d.bounds if bounds is None else bounds,
            method=d.method if method is None else method,
            rate_hz=d.rate_hz if rate_hz is None else rate_hz,
            solver_options=options,
        )
    else:
        raise TypeError(f"options must be a deltaph.OptimizeOptions (or a dict of trust-constr options), got {type(options).__name__}")
    check_options(opt)
    return _optimize(task, robot, limits, opt, dynamics, tcp, start)


def check_options(opt: OptimizeOptions) -> None:
    """Refuses what ``optimize_p1`` refuses among valid ``OptimizeOptions``: ``method="time-optimal"``
    (valid for the TOML and the CLI, where it selects ``plan_time_optimal`` instead of the paper's
    optimum), with an ``InvalidInputError`` naming the value.

    Raises:
        TypeError: ``opt`` is not an ``OptimizeOptions``.
        InvalidInputError: ``opt.method`` is ``"time-optimal"``.
    """
    if not isinstance(opt, OptimizeOptions):
        raise TypeError(f"options must be a deltaph.OptimizeOptions, got {type(opt).__name__}")
    if opt.method == "time-optimal":
        raise InvalidInputError(
            f"options.method {opt.method!r}: optimize_p1 optimises the paper's p1 ('interior-point' or 'bracket'); "
            "for method 'time-optimal' call plan_time_optimal"
        )


def _optimize(
    task: PickPlace,
    robot: DeltaRobot,
    limits: JointLimits,
    opt: OptimizeOptions,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
    start: float | None = None,
) -> OptimizeResult:
    """The optimisation of ``optimize_p1``; ``start`` the ``time.perf_counter()`` its caller was
    called at (now when None), from which ``wall_time`` is counted."""
    if start is None:
        start = time.perf_counter()
    lo, hi = opt.bounds
    check_options(opt)
    if limits.torque is not None and dynamics is None:
        raise InvalidInputError("limits.torque is set: pass dynamics=DeltaDynamics(...) so that the torques can be computed")
    prob = _Problem(task, robot, limits, opt.rate_hz, dynamics, tcp)
    details: dict = {}
    if opt.method == "bracket":
        p1, limited_by = _bracket(prob, lo, hi)
    else:
        p1, limited_by, details = _interior_point(prob, lo, hi, {**IP_OPTIONS, **(opt.solver_options or {})})
    if p1 is None:
        raise _diagnose(prob, lo, hi)
    traj = prob.trajectory(p1)
    ms = margins(traj, robot, limits, opt.rate_hz, dynamics, tcp)
    return OptimizeResult(
        p1=float(p1),
        duration=traj.duration,
        trajectory=traj,
        binding=ms[0],
        margins=ms,
        evaluations=prob.evaluations,
        wall_time=time.perf_counter() - start,
        method=opt.method,
        limited_by=limited_by,
        details=details,
    )


def _bracket(prob: _Problem, lo: float, hi: float) -> tuple[float | None, str]:
    """The largest feasible p1 by the core's bracket search (``deltaph._core.optimize_p1_bracket``,
    the one the batch and the time-optimal planner's fallback run): the upper bound if it is
    feasible, else a walk down the ``P1_GRID``-point grid, Brent's root of the usage − 1, and a
    minimisation at every local minimum of the grid usage, so that a feasible window narrower than
    the grid is found."""
    res = optimize_p1_bracket(prob.task, prob.robot, prob.limits, (lo, hi), prob.rate_hz, prob.dynamics, prob.tcp)
    prob.evaluations += res.evaluations
    return res.p1, res.limited_by


def _interior_point(prob: _Problem, lo: float, hi: float, options: dict) -> tuple[float | None, str, dict]:
    """scipy's trust-constr (its interior-point algorithm for inequality constraints) on
    T_all(p1) / T_all(lo) subject to every used fraction ≤ 1, with the objective scaled to O(1) and
    the initial barrier lowered (``IP_OPTIONS``; why, with the figures: benches/changes.md)."""
    from scipy.optimize import Bounds, NonlinearConstraint, minimize

    scale = 1.0 / prob.trajectory(lo).duration
    # trust-constr treats the bounds as inequality constraints that its iterates may violate: on a
    # task no p1 makes feasible its step can leave [lo, hi], down to p1 < 0, where no plan exists
    # (an InvalidTaskError instead of the diagnosis). Outside the bounds the problem is extended
    # from the nearest bound: the objective linearly (still falling with p1, at its mean slope over
    # the bounds), every used fraction by the distance, so no point outside is better or feasible.
    # Inside the bounds nothing changes.
    slope = (prob.trajectory(lo).duration - prob.trajectory(hi).duration) * scale / (hi - lo)

    def objective(x: np.ndarray) -> float:
        p = float(x[0])
        inside = min(max(p, lo), hi)
        return prob.trajectory(inside).duration * scale - slope * (p - inside)

    def used(x: np.ndarray) -> np.ndarray:
        p = float(x[0])
        inside = min(max(p, lo), hi)
        return prob.used_vector(inside) + abs(p - inside)

    constraint = NonlinearConstraint(used, -np.inf, 1.0)
    x0 = np.array([lo + 0.25 * (hi - lo)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # quasi-Newton update on a 1-D problem
        res = minimize(
            objective,
            x0,
            method="trust-constr",
            bounds=Bounds([lo], [hi]),
            constraints=[constraint],
            options=options,
        )
    p1 = float(np.clip(res.x[0], lo, hi))
    details = {"status": int(res.status), "message": str(res.message), "nit": int(res.nit)}
    if prob.worst(p1) > 1.0 + 1e-6:
        return None, "", details
    return p1, ("bound" if hi - p1 < 1e-6 else "joint limit"), details


@dataclass
class SweepRow:
    """One p1 of a sweep: T_all (s), F_joint (rad), per-joint peak |θ̇| (rad/s) and |θ̈| (rad/s²), broken limits."""

    p1: float
    duration: float
    joint_travel: float
    peak_velocity: tuple[float, float, float]
    peak_acceleration: tuple[float, float, float]
    violations: list[Margin]

    @property
    def feasible(self) -> bool:
        """True when the row breaks none of the sweep's limits."""
        return not self.violations


@dataclass
class SweepResult:
    """One row per p1: T_all, F_joint and each joint's peak |θ̇| and |θ̈| (the paper's Tables I/II)."""

    rows: list[SweepRow]
    limits: JointLimits | None

    def to_text(self) -> str:
        """The table as fixed-width text, one row per p1 (``deltaph sweep`` prints it)."""
        head = (
            f"{'p1':>6} {'T_all [s]':>10} {'F_joint [rad]':>13} "
            + " ".join(f"{'|w' + str(j) + '| [rad/s]':>13}" for j in (1, 2, 3))
            + " "
            + " ".join(f"{'|a' + str(j) + '| [rad/s2]':>14}" for j in (1, 2, 3))
        )
        lines = [head]
        for r in self.rows:
            mark = (
                ""
                if self.limits is None
                else ("  ok" if r.feasible else "  BREAKS " + ", ".join(dict.fromkeys(f"j{m.joint} {m.quantity}" for m in r.violations)))
            )
            lines.append(
                f"{r.p1:6.3f} {r.duration:10.5f} {r.joint_travel:13.5f} "
                + " ".join(f"{v:13.4f}" for v in r.peak_velocity)
                + " "
                + " ".join(f"{v:14.3f}" for v in r.peak_acceleration)
                + mark
            )
        return "\n".join(lines)

    def as_array(self) -> np.ndarray:
        """(rows, 9): p1, T_all, F_joint, |θ̇|1-3, |θ̈|1-3."""
        return np.array([[r.p1, r.duration, r.joint_travel, *r.peak_velocity, *r.peak_acceleration] for r in self.rows])


def sweep_p1(
    task: PickPlace,
    robot: DeltaRobot,
    p1_values: Sequence[float] | np.ndarray,
    limits: JointLimits | None = None,
    rate_hz: float = 1000.0,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
) -> SweepResult:
    """Plans the task at each p1 (p2 = p1) and tabulates it; marks rows that break ``limits``
    (the torque limit with ``dynamics``, the TCP limits with ``tcp``).

    Args:
        task: the ``PickPlace``.
        robot: the ``DeltaRobot``.
        p1_values: the p1 values, each in [0, MAX_P1].
        limits: ``JointLimits`` to mark violations against, or None.
        rate_hz: the controller rate (Hz) of F_joint and the extremes.
        dynamics: a ``DeltaDynamics``, needed when ``limits.torque`` is set.
        tcp: a ``CartesianLimits`` for the TCP, or None.

    Returns:
        A ``SweepResult`` (``rows``, ``to_text()``, ``as_array()``).

    Raises:
        InvalidTaskError: a p1 out of range or a task the paper's plan refuses.
        InvalidInputError: ``limits.torque`` set without ``dynamics``.

    Examples:
        >>> import deltaph.paper
        >>> cfg = deltaph.paper.cell("case2")
        >>> table = deltaph.sweep_p1(cfg.task, cfg.robot, [0.5, 0.9], cfg.limits)
        >>> [round(r.duration, 5) for r in table.rows]
        [0.30282, 0.26959]
    """
    from deltaph.analysis import joint_travel, peak_joint_rates

    _check_args(task, robot, limits)
    if limits is not None and limits.torque is not None and dynamics is None:
        raise InvalidInputError("limits.torque is set: pass dynamics=DeltaDynamics(...) so that the torques can be computed")
    if isinstance(p1_values, (str, bytes)) or not hasattr(p1_values, "__iter__"):
        raise TypeError(f"p1_values must be a sequence of numbers, got {type(p1_values).__name__} {p1_values!r}")
    values = list(p1_values)
    for i, p in enumerate(values):
        if isinstance(p, (bool, np.bool_)) or not isinstance(p, (int, float, np.integer, np.floating)):
            raise TypeError(f"p1_values[{i}] must be a number, got {type(p).__name__} {p!r}")
    rows = []
    for p in values:
        traj = plan(task, float(p))
        js = traj.joint_trajectory(robot, rate_hz)
        peak_w, peak_a = peak_joint_rates(traj, robot, rate_hz)
        viol = [m for m in margins(traj, robot, limits, rate_hz, dynamics, tcp) if m.used > 1.0] if limits is not None else []
        rows.append(SweepRow(float(p), traj.duration, joint_travel(js.theta), tuple(peak_w), tuple(peak_a), viol))  # type: ignore[arg-type]
    return SweepResult(rows, limits)
