"""``deltaph plan``: plan a config's cell (optimising p1 when it is "auto"), print it and write
the requested files; a plan that breaks [limits] is refused unless ``--allow-violations``."""

from __future__ import annotations

import argparse
import sys

from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_OK, CliError, clearance, planned
from deltaph.cli.outputs import check_outputs, config_outputs
from deltaph.cli.tables import describe_result, margin_table, report
from deltaph.io.config import load_config
from deltaph.limits import broken


def cmd_plan(args: argparse.Namespace) -> int:
    check_outputs(args.config, [("--csv", args.csv), ("--json", args.json), ("--plot", args.plot)])
    cfg = load_config(args.config)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    traj, res = planned(cfg, args.p1)
    if res is not None:
        print(describe_result(res))
    print(report(traj, cfg.robot, rate))
    ms = cfg.margins(traj, rate)
    bad = broken(ms)
    if bad and not args.allow_violations:
        print(margin_table(ms))
        wanted = [f for f in (args.csv, args.json, args.plot) if f is not None]
        note = f"; nothing written ({', '.join(map(str, wanted))})" if wanted else ""
        raise CliError(
            f"the plan breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}{note}; pass --allow-violations to write it anyway",
            EXIT_INFEASIBLE,
        )
    clearance(cfg, traj, rate)
    for line in config_outputs(cfg, args, traj, rate, res, bad or None):
        print(line)
    if bad:
        print(f"warning: written with --allow-violations: the plan breaks {len(bad)} limit(s), worst {bad[0].describe()}", file=sys.stderr)
    return EXIT_OK
