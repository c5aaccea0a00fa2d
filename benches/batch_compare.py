"""Batch planning against the Python loop, 1 vs 2 threads, and the Dask path against the local batch
Prints a Markdown table for BENCHMARKS.md.

    python benches/batch_compare.py [--quick]

Figures are wall-clock on the machine it runs on (best of a few repeats); nothing here is a test.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from collections.abc import Callable

import deltaph
import numpy as np
from deltaph import _core
from deltaph.study import cycle_time_map

ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.2, velocity=8.0, acceleration=150.0)  # the moves are feasible, a joint limit binds


def moves(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    a = np.column_stack([rng.uniform(-0.2, -0.1, n), rng.uniform(-0.05, 0.05, n), np.full(n, -0.80)])
    g = np.column_stack([rng.uniform(0.1, 0.2, n), rng.uniform(-0.05, 0.05, n), np.full(n, -0.78)])
    return a, g


def best(f: Callable[[], object], repeat: int = 3) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out)


def task(a: np.ndarray, g: np.ndarray) -> deltaph.PickPlace:
    return deltaph.PickPlace(pick=tuple(a), place=tuple(g), clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller batches")
    args = ap.parse_args()
    q = args.quick
    rows: list[tuple[str, str, str]] = []

    def row(what: str, n: int, t: float, note: str = "") -> float:
        per = t / n
        rows.append((what, f"{n / t:,.0f} tasks/s ({per * 1e6:,.2f} µs/task)", note))
        return per

    # 1. The paper's plan alone.
    n = 200_000 if q else 1_000_000
    a, g = moves(n)
    per_plan = {}
    for th in (1, 2):
        t = best(lambda th=th: _core.plan_batch(None, a, g, -0.75, 0.02, 15.0, 30.0, threads=th))
        per_plan[th] = row(f"plan_batch paper, plan only, {th} thread(s)", n, t, f"N = {n:,}")
    loop_n = 2000
    t = best(lambda: [deltaph.plan(task(a[i], g[i]), 0.5) for i in range(loop_n)])
    per_loop_plan = row("Python loop: PickPlace + deltaph.plan", loop_n, t)
    # 2. With reachability at 1 kHz.
    n = 2000 if q else 10_000
    for th in (1, 2):
        t = best(lambda th=th: _core.plan_batch(ROBOT, a[:n], g[:n], -0.75, 0.02, 15.0, 30.0, threads=th), 2)
        row(f"plan_batch paper + reachability 1 kHz, {th} thread(s)", n, t)
    loop_n = 300
    t = best(lambda: [deltaph.plan(task(a[i], g[i]), 0.5, robot=ROBOT) for i in range(loop_n)], 2)
    per_loop_reach = row("Python loop: deltaph.plan(robot=...)", loop_n, t)
    # 3. Paper + limits (exact extremes).
    n = 500 if q else 2000
    per_limits = {}
    for th in (1, 2):
        t = best(lambda th=th: _core.plan_batch(ROBOT, a[:n], g[:n], -0.75, 0.02, 15.0, 30.0, limits=LIMITS, threads=th), 2)
        per_limits[th] = row(f"plan_batch paper + reachability + limits, {th} thread(s)", n, t)
    # 4. Optimiser.
    n = 16 if q else 64
    per_opt = {}
    for th in (1, 2):
        t = best(
            lambda th=th: _core.plan_batch(ROBOT, a[:n], g[:n], -0.75, 0.02, 15.0, 30.0, method="optimize", limits=LIMITS, threads=th), 1
        )
        per_opt[th] = row(f"plan_batch optimize (bracket), {th} thread(s)", n, t)
    loop_n = 4 if q else 8

    def opt_loop() -> None:
        for i in range(loop_n):
            with contextlib.suppress(deltaph.InfeasibleError):
                deltaph.optimize_p1(task(a[i], g[i]), ROBOT, LIMITS, method="bracket")

    t = best(opt_loop, 1)
    per_loop_opt = row("Python loop: optimize_p1(method='bracket')", loop_n, t)

    # 5. Dask: a map of P × Q moves, 2 in-process workers, 3 partition sizes.
    dask_rows: list[tuple[str, str, str]] = []
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        dask_rows.append(("Dask", "not installed", ""))
    else:
        side = 300 if q else 700
        picks, places = moves(side, 1)
        mv = side * side
        t_local = best(lambda: cycle_time_map(None, None, picks, places), 2)
        dask_rows.append((f"cycle_time_map local, paper plan only, {mv:,} moves", f"{t_local:.3f} s ({mv / t_local:,.0f} moves/s)", ""))
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cl, Client(cl) as client:
            for part in (mv // 2, mv // 8, mv // 32):
                t = best(lambda part=part: cycle_time_map(None, None, picks, places, client=client, partition_size=part), 2)
                dask_rows.append(
                    (f"same on Dask, 2 workers, partition {part:,}", f"{t:.3f} s ({mv / t:,.0f} moves/s)", f"overhead {t - t_local:+.3f} s")
                )
            sm, sg = moves(16, 2)
            t_ol = best(lambda: cycle_time_map(ROBOT, LIMITS, sm, sg[:4], method="optimize"), 1)
            t_od = best(lambda: cycle_time_map(ROBOT, LIMITS, sm, sg[:4], method="optimize", client=client, partition_size=16), 1)
            dask_rows.append(("optimize map 16 × 4, local", f"{t_ol:.2f} s", ""))
            dask_rows.append(("optimize map 16 × 4, Dask 2 workers, partition 16", f"{t_od:.2f} s", f"overhead {t_od - t_ol:+.2f} s"))

    print("| measurement | throughput | note |\n|---|---|---|")
    for r in rows + dask_rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} |")
    print()
    print("| ratio | value |\n|---|---|")
    print(f"| plan only: 2 vs 1 thread | {per_plan[1] / per_plan[2]:.2f}x |")
    print(f"| paper + limits: 2 vs 1 thread | {per_limits[1] / per_limits[2]:.2f}x |")
    print(f"| optimize: 2 vs 1 thread | {per_opt[1] / per_opt[2]:.2f}x |")
    print(f"| plan only, batch (2 threads) vs Python loop, per task | 1/{per_loop_plan / per_plan[2]:.0f} |")
    print(f"| plan + reachability: Python loop µs/task | {per_loop_reach * 1e6:.1f} |")
    print(f"| optimize, batch (2 threads) vs Python loop, per task | 1/{per_loop_opt / per_opt[2]:.1f} |")
    print()
    print(
        "| 10^8-move map, extrapolated from the per-move cost on one core | 1 worker (2 cores) | 10 workers | 100 workers |\n|---|---|---|---|"
    )
    for name, per_core in (
        ("paper plan only", per_plan[1]),
        ("paper + reachability + limits", per_limits[1]),
        ("optimize (bracket)", per_opt[1]),
    ):
        cells = [
            f"{1e8 * per_core / (2 * w):,.0f} s" if 1e8 * per_core / (2 * w) < 7200 else f"{1e8 * per_core / (2 * w) / 3600:,.1f} h"
            for w in (1, 10, 100)
        ]
        print(f"| {name} | {' | '.join(cells)} |")

    time_optimal_table()


def time_optimal_table(n: int = 24) -> None:
    """The time-optimal planner in a batch (1 and 2 threads) against the Python loop of the public
    ``plan_time_optimal``, on ``n`` random Case 1-like moves under the Case 1 limits."""
    from deltaph import paper

    c = paper.cell("case1")
    t = c.task
    rng = np.random.default_rng(3)
    picks = np.column_stack([rng.uniform(-0.14, -0.06, n), rng.uniform(-0.05, 0.05, n), rng.uniform(-0.80, -0.77, n)])
    places = np.column_stack([rng.uniform(0.06, 0.14, n), rng.uniform(-0.05, 0.05, n), rng.uniform(-0.80, -0.77, n)])
    print()
    print("| planner | per task, 1 thread | per task, 2 threads | 2 vs 1 | Python loop per task |\n|---|---|---|---|---|")
    for jerk in (None, 8000.0):
        lim = c.limits.replace(jerk=jerk)
        per = {}
        for th in (1, 2):
            per[th] = best(
                lambda th=th, lim=lim: _core.plan_batch(
                    c.robot, picks, places, -0.75, t.transition, t.vertical_accel, t.horizontal_accel,
                    method="time-optimal", limits=lim, threads=th,
                ),
                2,
            ) / n  # fmt: skip
        tasks = [
            deltaph.PickPlace(
                pick=tuple(a), place=tuple(g), clearance_z=-0.75, transition=t.transition,
                vertical_accel=t.vertical_accel, horizontal_accel=t.horizontal_accel,
            )
            for a, g in zip(picks, places, strict=True)
        ]  # fmt: skip
        loop = best(lambda lim=lim, tasks=tasks: [deltaph.plan_time_optimal(k, c.robot, lim) for k in tasks], 1) / n
        name = "no jerk" if jerk is None else "jerk 8000 rad/s³"
        print(f"| time-optimal, {name} | {per[1] * 1e3:.2f} ms | {per[2] * 1e3:.2f} ms | {per[1] / per[2]:.2f}× | {loop * 1e3:.2f} ms |")


if __name__ == "__main__":
    main()
