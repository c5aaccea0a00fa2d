"""``deltaph payload``: cycle time and picks per minute against payload, both planners."""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

import numpy as np

from deltaph._core import DeltaDynamics, DeltaRobot, InvalidTaskError, JointLimits, Margin, PickPlace
from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
from deltaph.io.config import load_config
from deltaph.optimize import InfeasibleError, OptimizeOptions

#: Most payload steps of ``deltaph payload``: each step plans both planners (tens of ms each).
MAX_PAYLOAD_STEPS = 1000


@dataclass(frozen=True)
class PayloadPlan:
    """One planner at one payload, as ``deltaph payload`` prints it: the move time, the paper
    planner's p1, every limit's margin (to name the binding ones) and ``limited_by`` ("bound" when
    the paper planner's p1 sits at its upper bound with every limit met), or the error that made
    the payload infeasible."""

    payload: float
    planner: str
    duration: float | None = None
    p1: float | None = None
    margins: list[Margin] = dataclasses.field(default_factory=list)
    limited_by: str | None = None
    error: Exception | None = None


def plan_payloads(
    task: PickPlace,
    robot: DeltaRobot,
    dynamics: DeltaDynamics,
    limits: JointLimits,
    payloads: np.ndarray | list[float],
    options: OptimizeOptions | None,
    planners: tuple[str, ...] | list[str],
) -> list[list[PayloadPlan]]:
    """Each planner's fastest move at each payload, planned as ``deltaph.study.payload_table`` plans
    them (the same planners, options and errors), keeping the margins to name the binding limits."""
    from deltaph.optimize import optimize_p1, plan_time_optimal

    opt = options or OptimizeOptions(method="bracket")
    if opt.method == "time-optimal":
        # The config's choice of planner; the paper entry still needs one of the paper's optimisers.
        opt = dataclasses.replace(opt, method="bracket")
    rows = []
    for m in payloads:
        dyn = dynamics.with_payload(float(m))
        row = []
        for planner in planners:
            try:
                if planner == "paper":
                    res = optimize_p1(task, robot, limits, options=opt, dynamics=dyn)
                    row.append(PayloadPlan(float(m), planner, res.duration, res.p1, list(res.margins), res.limited_by))
                else:
                    top = plan_time_optimal(task, robot, limits, dynamics=dyn)
                    row.append(PayloadPlan(float(m), planner, top.duration, None, list(top.margins), "limit"))
            except (InfeasibleError, InvalidTaskError) as e:
                row.append(PayloadPlan(float(m), planner, error=e))
        rows.append(row)
    return rows


def cmd_payload(args: argparse.Namespace) -> int:
    from deltaph.cli.tables import payload_report
    from deltaph.study import PAYLOAD_PLANNERS

    cfg = load_config(args.config)
    if cfg.dynamics is None or cfg.limits is None:
        raise CliError(
            f"{cfg.path}: the payload study needs a [dynamics] table and a [limits] table with limits.torque; add them (see deltaph init)",
            EXIT_INVALID,
        )
    top = args.max if args.max is not None else max(cfg.dynamics.payload, 1.0)
    if not (np.isfinite(top) and top >= 0 and 1 <= args.steps <= MAX_PAYLOAD_STEPS):
        raise CliError(
            f"--max must be a finite number >= 0 (kg) and --steps an integer in [1, {MAX_PAYLOAD_STEPS}], "
            f"got --max {top} --steps {args.steps}",
            EXIT_INVALID,
        )
    payloads = np.linspace(0.0, top, args.steps + 1)
    planners = PAYLOAD_PLANNERS if args.planner == "both" else (args.planner,)
    rows = plan_payloads(cfg.task, cfg.robot, cfg.dynamics, cfg.limits, payloads, cfg.optimize, planners)
    print(payload_report(rows))
    return EXIT_OK
