"""``deltaph cycle``: plan a config's [cycle] (every [[cycle.moves]] on one time base), print its
segments and picks per minute, check [limits] and the [cell] clearance, write the files."""

from __future__ import annotations

import argparse

from deltaph._core import CollisionError
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError, clearance
from deltaph.cli.outputs import check_outputs, config_outputs
from deltaph.io.config import load_config
from deltaph.limits import broken


def cmd_cycle(args: argparse.Namespace) -> int:
    check_outputs(args.config, [("--csv", args.csv), ("--json", args.json), ("--plot", args.plot)])
    cfg = load_config(args.config)
    if cfg.cycle is None:
        raise CliError(f"{cfg.path}: `deltaph cycle` needs a [cycle] table with [[cycle.moves]] (pick, place)", EXIT_INVALID)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    try:
        r = cfg.plan_cycle(rate)
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    print(r.table())
    ms = cfg.margins(r.trajectory, rate)
    bad = broken(ms)
    if bad:
        raise CliError(f"the cycle breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}; nothing written", EXIT_INFEASIBLE)
    if ms:
        print(f"limits: all {len(ms)} held on the exact extremes; most used: {ms[0].describe()}")
    clearance(cfg, r.trajectory, rate)
    for line in config_outputs(cfg, args, r.trajectory, rate):
        print(line)
    return EXIT_OK
