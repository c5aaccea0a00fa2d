"""``deltaph check``: validate a config, plan it, and report the workspace, the singularity
measures, every limit's margin and the [cell] clearance (exit 3 when a limit is broken); with a
[cycle], the same for the planned cycle (its limits and clearance)."""

from __future__ import annotations

import argparse

from deltaph import _core
from deltaph._core import CollisionError, plan
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_OK, CliError, clearance, planned
from deltaph.cli.tables import case_gloss, describe_result, margin_table
from deltaph.io.config import Config, load_config
from deltaph.limits import broken
from deltaph.optimize import InfeasibleError


def cmd_check(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    rate = cfg.optimize.rate_hz
    print(
        f"{cfg.path}: config valid; case {cfg.task.case} ({case_gloss(cfg.task.case)}), w = {cfg.task.horizontal_distance:.6f} m "
        f"(pick to place), j1 = {cfg.task.j1:.6f} m, j2 = {cfg.task.j2:.6f} m (the rises from pick and place to the clearance line)"
    )
    code = EXIT_OK
    try:
        traj, res = planned(cfg, None)
    except InfeasibleError as e:
        print(f"optimisation: infeasible: {e}")
        traj, res, code = plan(cfg.task, e.p1 if e.p1 is not None else 0.5), None, EXIT_INFEASIBLE
        print(f"margins at the least-violating p1 = {traj.p1:.6g}:")  # a paper plan, p1 is set
    if res is not None:
        print(describe_result(res))
    traj.check_reachable(cfg.robot, rate)
    at = f"p1 = {traj.p1:.6g}" if traj.p1 is not None else traj.kind
    print(f"workspace: every {1e3 / rate:g} ms tick of the {traj.duration:.6f} s cycle ({at}) is reachable")
    sm = traj.singularity_margin(cfg.robot, rate)
    tol = _core.SINGULARITY_TOL
    print(
        f"singularity: min |w·ψ| = {sm.arm:.4f} at t = {sm.arm_time:.4f} s (upper and lower arm alignment), "
        f"min |det J_x| = {sm.volume:.4f} at t = {sm.volume_time:.4f} s (the lower arms' spread); both in [0, 1], "
        f"0 is a singularity where the platform loses control (threshold {tol:g})"
    )
    if cfg.limits is not None:
        ms = cfg.margins(traj, rate)
        print(margin_table(ms))
        if broken(ms):
            code = EXIT_INFEASIBLE
    try:
        clearance(cfg, traj, rate)
    except CliError as e:
        print(str(e))
        code = EXIT_INFEASIBLE
    if cfg.cycle is not None and not _check_cycle(cfg, rate):
        code = EXIT_INFEASIBLE
    return code


def _check_cycle(cfg: Config, rate: float) -> bool:
    """Plans the [cycle] and prints its duration, its limit margins and its clearance; False when
    it breaks a limit or meets a partition."""
    try:
        r = cfg.plan_cycle(rate)
    except CollisionError as e:
        print(f"cycle: collision: {e}")
        return False
    traj = r.trajectory
    print(f"cycle: {r.moves} pick(s) in {r.duration:.6f} s, {r.picks_per_minute:.2f} picks/min")
    ok = True
    if cfg.limits is not None:
        ms = cfg.margins(traj, rate)
        bad = broken(ms)
        if bad:
            print(f"cycle: breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}")
            ok = False
        elif ms:
            print(f"cycle: all {len(ms)} limits held on the exact extremes; most used: {ms[0].describe()}")
    try:
        clearance(cfg, traj, rate, label="cycle: ")
    except CliError as e:
        print(f"cycle: {e}")
        ok = False
    return ok
