"""``deltaph cycle``: plan a config's [cycle] (every [[cycle.moves]] on one time base), print its
segments and picks per minute, check [limits] and the [cell] clearance, write the files."""

from __future__ import annotations

import argparse

from deltaph._core import CollisionError
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError, drive_of
from deltaph.cli.outputs import check_outputs, outputs
from deltaph.io.config import load_config
from deltaph.limits import broken


def cmd_cycle(args: argparse.Namespace) -> int:
    from deltaph.cycle import describe_margin, plan_cycle

    check_outputs(args.config, [("--csv", args.csv), ("--json", args.json), ("--plot", args.plot)])
    cfg = load_config(args.config)
    if cfg.cycle is None:
        raise CliError(f"{cfg.path}: `deltaph cycle` needs a [cycle] table with [[cycle.moves]] (pick, place)", EXIT_INVALID)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    t, spec = cfg.task, cfg.cycle
    try:
        r = plan_cycle(
            cfg.robot,
            spec.moves,  # type: ignore[arg-type]
            cell=cfg.cell,
            limits=cfg.limits if cfg.optimize.p1 == "auto" else None,
            transition=t.transition,
            dwell=spec.dwell,
            method=spec.method,
            returning=spec.returning,
            vertical_accel=t.vertical_accel,
            horizontal_accel=t.horizontal_accel,
            clearance_z=None if cfg.cell is not None else t.clearance_z,
            dynamics=cfg.dynamics,
            rate_hz=rate,
        )
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    print(r.table())
    bad = broken(cfg.margins(r.trajectory, rate))
    if bad:
        worst = describe_margin(bad[0], r.trajectory)
        raise CliError(f"the cycle breaks {len(bad)} limit(s) of [limits], worst {worst}; nothing written", EXIT_INFEASIBLE)
    drive = drive_of(cfg, args.joint_names)
    for line in outputs(
        r.trajectory, cfg.robot, rate, args.csv, args.json, args.plot, cfg.limits, None, None, cfg.dynamics, drive, cfg.tcp, cfg.path
    ):
        print(line)
    return EXIT_OK
