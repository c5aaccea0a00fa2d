"""``deltaph payload``: cycle time and picks per minute against payload, both planners."""

from __future__ import annotations

import argparse

import numpy as np

from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
from deltaph.io.config import load_config

#: Most payload steps of ``deltaph payload``: each step plans both planners (tens of ms each).
MAX_PAYLOAD_STEPS = 1000


def cmd_payload(args: argparse.Namespace) -> int:
    from deltaph.study import PAYLOAD_PLANNERS, payload_table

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
    print(payload_table(cfg.task, cfg.robot, cfg.dynamics, cfg.limits, payloads, cfg.optimize, planners).to_text())
    return EXIT_OK
