"""The time-optimal planner against TOPP-RA and the paper's p1 optimum, in one run.

    python benches/topp_compare.py                    # table on stdout, plot benches/topp_compare.png
    python benches/topp_compare.py --repeats 3 --plot /tmp/p.png

On the paper's Case 1 (examples/case1.toml, eq. 49: velocity 4, acceleration 70)
and Case 2 (examples/case2.toml, eq. 50: velocity 3, acceleration 70), and the move of the
25/305/25 mm cycle (5 mm vertical strokes) on the Case 1 robot and limits: TOPP-RA (toppra from
PyPI) on the same geometric path, given as joint waypoints (robot.inverse of door-path points
at uniform arc length, a cubic spline in s), and this planner without jerk and with 8000 and
2000 rad/s³. Duration, compute time (median of repeats, from Python), peak joint jerk (central
differences of the joint acceleration at 10 kHz, so a bang-bang profile shows its jumps as a
large finite number), and the worst use of the velocity and acceleration limits on that 10 kHz
resample (TOPP-RA only constrains its grid points). A second table holds this planner's
`lower_bound` (no motion along the path within the same limits, jerk included, is shorter) against
the issue's cycle-time targets: a target below the bound cannot be reached by any planner. Needs
numpy, toppra, matplotlib (for the plot).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

import deltaph  # noqa: E402
from deltaph.analysis import path_speed  # noqa: E402
from deltaph.study import picks_per_minute  # noqa: E402

CELLS = [("Case 1 (eq. 49)", ROOT / "examples" / "case1.toml"), ("Case 2 (eq. 50)", ROOT / "examples" / "case2.toml")]
#: The move of the 25/305/25 mm cycle (`deltaph.cycle.standard_cycle`: up 25, across 305, down 25 mm
#: at z = -0.8 m, 20 mm corners, so 5 mm vertical strokes) on the Case 1 robot under eq. (49).
STANDARD_MOVE = ("25/305/25 move", ROOT / "examples" / "case1.toml")


def standard_move() -> Any:
    """The pick-to-place move of the 25/305/25 mm cycle."""
    z, height, transition, width = -0.8, 0.025, 0.02, 0.305
    return deltaph.PickPlace(
        pick=(-width / 2, 0.0, z),
        place=(width / 2, 0.0, z),
        clearance_z=z + height - transition,
        transition=transition,
        vertical_accel=15.0,
        horizontal_accel=30.0,
    )


JERKS: list[float | None] = [None, 8000.0, 2000.0]


@dataclass
class Row:
    cell: str
    method: str
    duration: float
    compute_ms: float
    peak_jerk: float
    usage_v: float
    usage_a: float
    #: This planner's `lower_bound`: no motion along the path within the same limits is shorter.
    lower_bound: float | None = None


def median_time(fn: Callable[[], Any], repeats: int) -> float:
    """Median wall time of `fn()` over `repeats` runs (s)."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def joint_stats(theta_dd: np.ndarray, theta_d: np.ndarray, dt: float, v: float, a: float) -> tuple[float, float, float]:
    """(peak |jerk| by central differences, worst velocity use, worst acceleration use)."""
    jerk = np.gradient(theta_dd, dt, axis=0)
    return float(np.abs(jerk).max()), float(np.abs(theta_d).max() / v), float(np.abs(theta_dd).max() / a)


def door_waypoints(task: Any, robot: Any, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, θ(s), p(s)) at `count` uniform arc lengths of the door path (its exact points)."""
    door = task.path()
    s = np.linspace(0.0, door.length, count)
    p = door.points(s)
    return s, robot.inverse(p), p


def run_toppra(task: Any, robot: Any, v: float, a: float, repeats: int, gridpoints: int) -> tuple[Row, np.ndarray, np.ndarray]:
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    s, theta, _ = door_waypoints(task, robot, 1001)
    vlim = np.array([[-v, v]] * 3)
    alim = np.array([[-a, a]] * 3)

    def solve() -> Any:
        path = ta.SplineInterpolator(s, theta)
        inst = algo.TOPPRA(
            [constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)],
            path,
            parametrizer="ParametrizeConstAccel",
            gridpoints=np.linspace(0.0, s[-1], gridpoints),
        )
        return inst, inst.compute_trajectory(0.0, 0.0)

    inst, traj = solve()
    wall = median_time(solve, repeats)
    dt = 1e-4
    ts = np.arange(0.0, traj.duration, dt)
    qd, qdd = traj(ts, 1), traj(ts, 2)
    pj, uv, ua = joint_stats(qdd, qd, dt, v, a)
    _, sd, _, _ = inst.compute_parameterization(0.0, 0.0, return_data=True)
    grid = np.asarray(inst.problem_data.gridpoints)
    row = Row("", "TOPP-RA", float(traj.duration), wall * 1e3, pj, uv, ua)
    return row, grid, np.asarray(sd)


def run_ours(task: Any, robot: Any, v: float, a: float, jerk: float | None, repeats: int, nodes: int) -> tuple[Row, Any]:
    """The public deltaph.plan_time_optimal (the Rust planner, the check against the paper's
    fallback, the margins): its duration and compute time; the joint statistics from the Rust
    plan's own samples (the same motion unless the fallback won, which the method name says)."""
    lim = deltaph.JointLimits(position=3.0, velocity=v, acceleration=a, jerk=jerk)
    res = deltaph.plan_time_optimal(task, robot, lim, nodes=nodes)
    plan = res.trajectory
    wall = median_time(lambda: deltaph.plan_time_optimal(task, robot, lim, nodes=nodes), repeats)
    dt = 1e-4
    js = plan.joint_trajectory(robot, 1.0 / dt)
    pj, uv, ua = joint_stats(np.asarray(js.alpha), np.asarray(js.omega), dt, v, a)
    name = "this, no jerk" if jerk is None else f"this, jerk {jerk:.0f}"
    if res.planner != "time-optimal":
        name += " (fallback)"
    return Row("", name, res.duration, wall * 1e3, pj, uv, ua, res.lower_bound), plan


def run_paper(cfg: Any, v: float, a: float) -> tuple[Row, Any]:
    res = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, method="bracket")
    traj = res.trajectory
    dt = 1e-4
    jt = traj.joint_trajectory(cfg.robot, 1.0 / dt)
    pj, uv, ua = joint_stats(np.asarray(jt.alpha), np.asarray(jt.omega), dt, v, a)
    return Row("", f"paper, p1 = {res.p1:.3f}", res.duration, res.wall_time * 1e3, pj, uv, ua), traj


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=7, help="timing repeats (median)")
    ap.add_argument("--nodes", type=int, default=300, help="grid nodes of this planner")
    ap.add_argument("--toppra-grid", type=int, default=801, help="TOPP-RA grid points")
    ap.add_argument("--plot", type=Path, default=HERE / "topp_compare.png", help="where to write the speed-profile plot")
    args = ap.parse_args(argv)

    rows: list[Row] = []
    curves: dict[str, list[tuple[str, np.ndarray, np.ndarray]]] = {}
    for cell, path in [*CELLS, STANDARD_MOVE]:
        cfg = deltaph.load_config(path)
        if cell == STANDARD_MOVE[0]:
            cfg = dataclasses.replace(cfg, task=standard_move())
        v, a = float(cfg.limits.bounds()[1][1][0]), float(cfg.limits.bounds()[1][2][0])
        cur: list[tuple[str, np.ndarray, np.ndarray]] = []
        try:
            prow, traj = run_paper(cfg, v, a)
            prow.cell = cell
            rows.append(prow)
            ts = np.linspace(0.0, traj.duration, 4001)
            P, V, _ = traj.sample(ts)
            sp = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
            cur.append((prow.method, sp, np.linalg.norm(V, axis=1)))
        except Exception as e:  # the paper's optimiser may refuse a cell; report and go on
            print(f"{cell}: paper optimum failed: {e}", file=sys.stderr)
        try:
            trow, grid, sd = run_toppra(cfg.task, cfg.robot, v, a, args.repeats, args.toppra_grid)
            trow.cell = cell
            rows.append(trow)
            cur.append(("TOPP-RA", grid, sd))
        except ImportError:
            print("toppra is not installed: pip install toppra", file=sys.stderr)
        for jerk in JERKS:
            orow, plan = run_ours(cfg.task, cfg.robot, v, a, jerk, args.repeats, args.nodes)
            orow.cell = cell
            rows.append(orow)
            s_arc, sd = path_speed(plan, 4001)
            cur.append((orow.method, s_arc, sd))
        curves[cell] = cur

    ref = {r.cell: r.duration for r in rows if r.method == "TOPP-RA"}
    head = (
        f"| {'cell':16} | {'method':18} | {'cycle (s)':>9} | {'vs TOPP-RA':>10} | {'picks/min':>9} | {'compute (ms)':>12} | "
        f"{'peak jerk (rad/s³)':>18} | {'v use':>6} | {'a use':>6} |"
    )
    print(head)
    print("|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|")
    for r in rows:
        rel = f"{r.duration / ref[r.cell]:.4f}" if r.cell in ref else "n/a"
        print(
            f"| {r.cell:16} | {r.method:18} | {r.duration:9.4f} | {rel:>10} | {picks_per_minute(r.duration):9.1f} | {r.compute_ms:12.2f} | "
            f"{r.peak_jerk:18.0f} | {r.usage_v:6.4f} | {r.usage_a:6.4f} |"
        )
    # What the cycle-time targets ask, against what any motion can reach.
    targets = {None: 1.005, 8000.0: 1.03, 2000.0: 1.12}
    print()
    print("| cell             | jerk (rad/s³) | lower bound (s) | bound / TOPP-RA | target | this / TOPP-RA | target reachable |")
    print("|------------------|---------------|-----------------|-----------------|--------|----------------|------------------|")
    for r in rows:
        if r.lower_bound is None or r.cell not in ref or "jerk" not in r.method:
            continue
        jerk = None if r.method.startswith("this, no jerk") else float(r.method.split()[2])
        lb, target = r.lower_bound / ref[r.cell], targets[jerk]
        verdict = "no: the bound is above it" if lb > target else "not ruled out"
        print(
            f"| {r.cell:16} | {'none' if jerk is None else f'{jerk:.0f}':>13} | {r.lower_bound:15.4f} | {lb:15.4f} | "
            f"{target:6.3f} | {r.duration / ref[r.cell]:14.4f} | {verdict:16} |"
        )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, len(curves), figsize=(6 * len(curves), 4), squeeze=False)
        for ax, (cell, cur) in zip(axes[0], curves.items(), strict=True):
            for name, s, sd in cur:
                ax.plot(s, sd, label=name, lw=1.2)
            ax.set_title(cell)
            ax.set_xlabel("arc length s (m)")
            ax.set_ylabel("path speed ṡ (m/s)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"plot: {args.plot}")
    except ImportError:
        print("matplotlib is not installed: no plot", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
