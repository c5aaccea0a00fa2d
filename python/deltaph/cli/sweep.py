"""``deltaph sweep``: the paper's Tables I/II (T_all, F_joint, joint peaks per p1) for any cell."""

from __future__ import annotations

import argparse

import numpy as np

from deltaph import _core
from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
from deltaph.io.config import load_config
from deltaph.optimize import sweep_p1

#: Most rows of a ``deltaph sweep``.
MAX_SWEEP_ROWS = 10_000


def p1_range(spec: str) -> np.ndarray:
    """The p1 values of ``START:STOP:STEP`` (STOP included when on the grid)."""
    try:
        start, stop, step = (float(x) for x in spec.split(":"))
    except ValueError:
        raise CliError(f"--p1 must be START:STOP:STEP, got {spec!r}", EXIT_INVALID) from None
    if not all(np.isfinite((start, stop, step))):
        raise CliError(f"--p1 {spec}: START, STOP and STEP must be finite numbers", EXIT_INVALID)
    if not step > 0 or stop < start or start < 0:
        raise CliError(f"--p1 {spec}: need 0 <= START <= STOP and STEP > 0", EXIT_INVALID)
    if stop > _core.MAX_P1:
        raise CliError(f"--p1 {spec}: STOP must be <= {_core.MAX_P1:g}", EXIT_INVALID)
    rows = np.floor((stop - start) / step + 1e-9) + 1  # a float: a tiny STEP gives inf, not an OverflowError
    if not rows <= MAX_SWEEP_ROWS:
        raise CliError(f"--p1 {spec}: {rows:.3g} rows; a sweep takes at most {MAX_SWEEP_ROWS}: raise STEP", EXIT_INVALID)
    return start + step * np.arange(int(rows))


def cmd_sweep(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    values = p1_range(args.p1)
    result = sweep_p1(cfg.task, cfg.robot, values, cfg.limits, cfg.optimize.rate_hz, cfg.dynamics, cfg.tcp)
    print(result.to_text())
    return EXIT_OK
