"""``deltaph sim``: the physics check, the plan played on a MuJoCo rod model with feed-forward + PD
and with PD only (needs [dynamics] and mujoco)."""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path

import numpy as np

from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError, planned
from deltaph.cli.outputs import Outputs, check_outputs
from deltaph.cli.tables import describe_result, sim_table
from deltaph.dynamics import pd_gains
from deltaph.io.config import load_config
from deltaph.limits import broken

SIM_MISSING = (
    "the physics check needs mujoco, which is not installed: "
    'pip install mujoco (the [sim] extra: pip install ".[sim]" in a deltaph checkout)'
)


def cmd_sim(args: argparse.Namespace) -> int:
    pd_path = None if args.plot is None else args.plot.with_name(f"{args.plot.stem}_pd{args.plot.suffix or '.png'}")
    sim_outputs = [("--json", args.json), ("--plot", args.plot), ("--plot (its PD-only plot)", pd_path)]
    check_outputs(args.config, sim_outputs)
    cfg = load_config(args.config)
    if cfg.dynamics is None:
        raise CliError(
            f"{cfg.path}: the physics check needs a [dynamics] table (the robot's masses); add one, see deltaph init", EXIT_INVALID
        )
    try:
        from deltaph import sim
    except ImportError:
        raise CliError(SIM_MISSING, EXIT_INVALID) from None
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    if not (np.isfinite(args.bandwidth) and args.bandwidth > 0):
        raise CliError(f"--bandwidth must be a finite number > 0 (Hz), got {args.bandwidth}", EXIT_INVALID)
    kp0, kd0 = pd_gains(cfg.robot, cfg.dynamics, args.bandwidth)
    kp = args.kp if args.kp is not None else kp0
    kd = args.kd if args.kd is not None else kd0
    if not (np.isfinite(kp) and np.isfinite(kd) and kp >= 0 and kd >= 0):
        raise CliError(f"--kp and --kd must be finite numbers >= 0, got kp = {kp}, kd = {kd}", EXIT_INVALID)
    traj, res = planned(cfg, args.p1)
    if res is not None:
        print(describe_result(res))
    bad = broken(cfg.margins(traj, rate))
    if bad:
        print(f"warning: the plan breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}; simulating it anyway", file=sys.stderr)
    try:
        ff = sim.track(traj, cfg.robot, cfg.dynamics, kp, kd, rate)
        pd = sim.track(traj, cfg.robot, cfg.dynamics, kp, kd, rate, feedforward=False)
    except ValueError as e:
        raise CliError(f"simulation: {e}", EXIT_INVALID) from None
    s = {"config": str(cfg.path), **sim.summary(traj, ff, pd)}
    at = f"p1 = {traj.p1:.6g}" if traj.p1 is not None else traj.kind
    print(
        f"MuJoCo physics check: {cfg.path.name}, {at}, T = {traj.duration:.6f} s, {cfg.dynamics.payload:g} kg payload, "
        f"servo {rate:g} Hz, kp = {kp:.4g} N·m/rad, kd = {kd:.4g} N·m·s/rad"
        + (f" ({args.bandwidth:g} Hz loop)" if args.kp is None and args.kd is None else "")
    )
    print(sim_table(s))
    plots: dict[Path, sim.TrackResult] = {}
    if args.plot is not None and pd_path is not None:
        # The plots follow the robot sim.SETTLE_TIME past the plan's end T (the plan held there).
        for path, feedforward in ((args.plot, True), (pd_path, False)):
            plots[path] = sim.track(sim.held(traj), cfg.robot, cfg.dynamics, kp, kd, rate, feedforward=feedforward)
    limit = cfg.limits.torque if cfg.limits is not None else None
    with Outputs(cfg.path, sim_outputs) as out:
        if args.json is not None:
            import json

            out.write(args.json, lambda p: p.write_text(json.dumps(s, indent=2) + "\n"))
        for path, settled in plots.items():
            out.write(path, partial(sim.plot_tracking, settled, end_time=traj.duration, torque_limit=limit))
    for path in (args.json, args.plot, pd_path):
        if path is not None:
            print(f"wrote {path}")
    return EXIT_OK
