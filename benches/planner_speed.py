"""The time-optimal planner's speed against the 2 ms issue's targets, in one run.

    python benches/planner_speed.py                 # markdown table on stdout
    python benches/planner_speed.py --repeats 15 --map 81
    python benches/planner_speed.py --nodes 100     # the same on a coarser grid

Per cell (the paper's Case 1 and Case 2, examples/case1.toml and case2.toml): TOPP-RA's time
(toppra from PyPI, the same path without jerk, as ``benches/topp_compare.py`` runs it) and
``plan_time_optimal``'s without jerk and at 8000 and 2000 rad/s³, medians of ``--repeats`` from
Python, with the ratio TOPP-RA / this against the issue's 7x (jerk) and 30x (no jerk); the
durations against the issue's independent references (each re-verified at 1 MHz, none of them
deltaph's output). Then ``plan_batch(method="time-optimal")`` on one thread over Case 1 moves with
picks and places spread ±40 mm (tasks per second per core, with jerk 8000 and without), and a
``--map`` x ``--map`` ``cycle_time_map(method="time-optimal")`` of those moves on every core
(jerk 8000 and without). ``--nodes N`` runs all of it on the planner's grid of N nodes instead
of its default (the accuracy targets are the default grid's). Needs numpy and toppra.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import deltaph  # noqa: E402
from deltaph.study import cycle_time_map  # noqa: E402
from topp_compare import CELLS, median_time, run_toppra  # noqa: E402

#: The issue's references (s): the best verified motion at 8000 and 2000 rad/s³, the converged
#: TOPP time (64,000 nodes) without jerk; and the tolerance each is to be met within.
REFERENCES = {
    "Case 1 (eq. 49)": {None: 0.32859, 8000.0: 0.33847, 2000.0: 0.39278},
    "Case 2 (eq. 50)": {None: 0.23641, 8000.0: 0.24633, 2000.0: 0.29859},
}
WITHIN = {None: 0.001, 8000.0: 0.0015, 2000.0: 0.003}
#: TOPP-RA's time / this planner's, at least (the issue's 7x with jerk, 30x without).
SPEEDUP = {None: 30.0, 8000.0: 7.0, 2000.0: 7.0}


def jname(jerk: float | None) -> str:
    """A jerk limit as the tables print it."""
    return "none" if jerk is None else f"{jerk:.0f}"


def spread_moves(cfg: deltaph.Config, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count`` picks and places spread ±40 mm in x and y around the cell's own (a square grid)."""
    side = int(np.ceil(np.sqrt(count)))
    off = np.linspace(-0.04, 0.04, side)
    grid = np.array([(dx, dy, 0.0) for dx in off for dy in off])[:count]
    return np.asarray(cfg.task.pick) + grid, np.asarray(cfg.task.place) + grid


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15, help="timing repeats (median)")
    ap.add_argument("--batch", type=int, default=200, help="tasks in the one-thread batch")
    ap.add_argument("--map", type=int, default=81, help="picks (= places) of the cycle-time map; 0 skips it")
    ap.add_argument("--nodes", type=int, default=None, help="the time-optimal planner's grid (default: its own, 300)")
    args = ap.parse_args(argv)
    nodes = args.nodes

    grid = "the default grid" if nodes is None else f"nodes={nodes}"
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; deltaph {deltaph.__version__}; {grid}\n")
    print("| cell | jerk (rad/s³) | TOPP-RA (ms) | this (ms) | TOPP-RA / this | target | duration (s) | vs reference | target |")
    print("|---|---|---|---|---|---|---|---|---|")
    case1 = None
    for cell, path in CELLS:
        cfg = deltaph.load_config(path)
        case1 = case1 or cfg
        v, a = float(cfg.limits.bounds()[1][1][0]), float(cfg.limits.bounds()[1][2][0])
        topp, _, _ = run_toppra(cfg.task, cfg.robot, v, a, args.repeats, 801)
        for jerk in (None, 8000.0, 2000.0):
            lim = deltaph.JointLimits(position=3.0, velocity=v, acceleration=a, jerk=jerk)
            res = deltaph.plan_time_optimal(cfg.task, cfg.robot, lim, nodes=nodes)
            ms = 1e3 * median_time(lambda lim=lim, cfg=cfg: deltaph.plan_time_optimal(cfg.task, cfg.robot, lim, nodes=nodes), args.repeats)
            ratio = topp.compute_ms / ms
            ref = REFERENCES[cell][jerk]
            rel = res.duration / ref - 1.0
            print(
                f"| {cell} | {jname(jerk)} | {topp.compute_ms:.2f} | {ms:.2f} | {ratio:.2f}x | "
                f"≥ {SPEEDUP[jerk]:.0f}x {'yes' if ratio >= SPEEDUP[jerk] else '**no**'} | {res.duration:.5f} | {100 * rel:+.2f} % | "
                f"≤ {100 * WITHIN[jerk]:.2f} % {'yes' if rel <= WITHIN[jerk] else '**no**'} |"
            )
    assert case1 is not None
    v, a = float(case1.limits.bounds()[1][1][0]), float(case1.limits.bounds()[1][2][0])
    t = case1.task
    print("\n| workload | jerk | time | rate | target |")
    print("|---|---|---|---|---|")
    picks, places = spread_moves(case1, args.batch)
    for jerk in (8000.0, None):
        lim = deltaph.JointLimits(position=3.0, velocity=v, acceleration=a, jerk=jerk)

        def batch(lim: deltaph.JointLimits = lim) -> object:
            return deltaph.plan_batch(
                case1.robot,
                picks,
                places,
                t.clearance_z,
                t.transition,
                t.vertical_accel,
                t.horizontal_accel,
                method="time-optimal",
                limits=lim,
                threads=1,
                nodes=nodes,
            )

        dt = median_time(batch, 3)
        rate = len(picks) / dt
        target = "≥ 400 tasks/s " + ("yes" if rate >= 400 else "**no**") if jerk else ""
        print(f"| plan_batch(time-optimal), 1 thread, {len(picks)} tasks | {jname(jerk)} | {dt:.3f} s | {rate:.0f} tasks/s | {target} |")
    if args.map:
        mp, mg = spread_moves(case1, args.map)
        for jerk in (8000.0, None):
            lim = deltaph.JointLimits(position=3.0, velocity=v, acceleration=a, jerk=jerk)
            t0 = time.perf_counter()
            res = cycle_time_map(
                case1.robot, lim, mp, mg, clearance_z=t.clearance_z, transition=t.transition, method="time-optimal", nodes=nodes
            )
            dt = time.perf_counter() - t0
            n = args.map * args.map
            feasible = float(np.isfinite(np.asarray(res.picks_per_minute)).mean())
            target = f"< 30 s {'yes' if dt < 30 else '**no**'}" if jerk and args.map == 81 else ""
            name = f"cycle_time_map(time-optimal) {args.map} x {args.map}, {os.cpu_count()} cores ({100 * feasible:.0f} % feasible)"
            print(f"| {name} | {jname(jerk)} | {dt:.1f} s | {n / dt:.0f} moves/s | {target} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
