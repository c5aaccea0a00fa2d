"""``deltaph intercept``: plan the picks of a config's [conveyor] parts (each intercepted on its
belt and carried to the [task] place), print them and the misses, check [limits] on the whole run
and write the files like ``deltaph plan``."""

from __future__ import annotations

import argparse

from deltaph._core import CollisionError, plan_intercept_sequence
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.outputs import check_outputs, config_outputs
from deltaph.cli.tables import margin_table
from deltaph.io.config import Config, load_config
from deltaph.limits import broken


def intercept_kwargs(cfg: Config) -> dict[str, object]:
    """The ``plan_intercept`` arguments a config gives (the door of [task], [limits], the
    [conveyor] grip, release and planner, [cell], [dynamics], [tcp_limits], [optimize] nodes)."""
    assert cfg.conveyor is not None and cfg.limits is not None
    t, c = cfg.task, cfg.conveyor
    kw: dict[str, object] = {
        "limits": cfg.limits,
        "clearance_z": t.clearance_z,
        "transition": t.transition,
        "grip": c.grip,
        "release": c.release,
        "method": c.method,
        "cell": cfg.cell,
        "dynamics": cfg.dynamics,
        "tcp": cfg.tcp,
    }
    if c.method == "paper":
        p1 = cfg.optimize.p1
        kw.update(p1=0.5 if p1 == "auto" else p1, vertical_accel=t.vertical_accel, horizontal_accel=t.horizontal_accel)
    elif cfg.optimize.nodes is not None:
        kw["nodes"] = cfg.optimize.nodes
    return kw


def cmd_intercept(args: argparse.Namespace) -> int:
    check_outputs(args.config, [("--csv", args.csv), ("--json", args.json), ("--plot", args.plot)])
    cfg = load_config(args.config)
    if cfg.conveyor is None or not cfg.conveyor.parts:
        raise CliError(
            f"{cfg.path}: `deltaph intercept` needs a [conveyor] table with parts ([[conveyor.parts]] or detections)", EXIT_INVALID
        )
    if cfg.limits is None:
        raise CliError(f"{cfg.path}: `deltaph intercept` needs [limits]: every move is planned to them", EXIT_INVALID)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    try:
        seq = plan_intercept_sequence(cfg.robot, cfg.conveyor.parts, place=cfg.task.place, **intercept_kwargs(cfg))  # type: ignore[arg-type]
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    belt = cfg.conveyor.belt
    d = belt.direction
    print(f"belt {belt.speed:g} m/s along ({d[0]:g}, {d[1]:g}, {d[2]:g}); {len(cfg.conveyor.parts)} part(s)")
    print(f"{'job':>4} {'pick at (s)':>11} {'pick point (m)':>28} {'placed at (s)':>13} {'ends (s)':>9}")
    for k, job in enumerate(seq.picks, start=1):
        x, y, z = job.pick_point
        print(f"{k:>4} {job.pick_time:>11.4f} {f'({x:.4f}, {y:.4f}, {z:.4f})':>28} {job.place_time:>13.4f} {job.end_time:>9.4f}")
    for m in seq.missed:
        print(f"missed part {m.index}: {m.reason}")
    print(f"{len(seq.picks)} picked, {len(seq.missed)} missed, {seq.picks_per_minute:.1f} picks per minute")
    if seq.trajectory is None:
        raise CliError("no part could be picked; nothing written", EXIT_INFEASIBLE)
    ms = cfg.margins(seq.trajectory, rate)
    bad = broken(ms)
    if bad:
        print(margin_table(ms))
        worst = bad[0].describe()
        raise CliError(f"the run breaks {len(bad)} limit(s) of [limits], worst {worst}; nothing written", EXIT_INFEASIBLE)
    if ms:
        print(f"binding: {ms[0].describe()}")
    for line in config_outputs(cfg, args, seq.trajectory, rate):
        print(line)
    return EXIT_OK
