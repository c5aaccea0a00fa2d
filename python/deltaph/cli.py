"""The ``deltaph`` command: demo, plan, check, sweep.

Exit codes: 0 ok, 2 invalid input (bad config, bad task, unreachable path, missing matplotlib),
3 infeasible (no p1 meets the joint limits). Errors go to stderr, one readable line each.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from deltaph import _core
from deltaph._core import DeltaphError, DeltaRobot, PickPlace, Trajectory, plan
from deltaph.analysis import joint_travel, peak_joint_rates
from deltaph.config import Config, OptimizeOptions, load_config
from deltaph.optimize import InfeasibleError, JointLimits, OptimizeResult, margins, optimize_p1, sweep_p1

EXIT_OK, EXIT_INVALID, EXIT_INFEASIBLE = 0, 2, 3


class CliError(Exception):
    """An error with its exit code, printed as one line."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def paper_cells() -> list[tuple[str, DeltaRobot, PickPlace, JointLimits]]:
    """The paper's Section 4 cells: its robot (Section 4.2), the Case 1 and Case 2 tasks of
    Section 4.1 and the experiment limits of eq. (49) and eq. (50). Mounting: eq. (2)'s arm angles
    (arm 1 along +x), tasks along x."""
    robot = DeltaRobot.paper()
    case1 = PickPlace(pick=(-0.140, 0.0, -0.780), place=(0.140, 0.0, -0.775), clearance_z=-0.750, transition=0.020, vertical_accel=15.0, horizontal_accel=30.0)
    # Case 2 gives no a3max: the task has no horizontal phases, so it is never used.
    case2 = PickPlace(pick=(-0.025, 0.0, -0.780), place=(0.025, 0.0, -0.775), clearance_z=-0.750, transition=0.030, vertical_accel=15.0, horizontal_accel=30.0)
    return [
        ("case1", robot, case1, JointLimits(position=0.6, velocity=4.0, acceleration=70.0)),
        ("case2", robot, case2, JointLimits(position=0.4, velocity=3.0, acceleration=70.0)),
    ]


def phase_table(traj: Trajectory) -> str:
    lines = [f"{'phase':<7} {'kind':<5} {'start [s]':>10} {'T_i [s]':>10} {'length [m]':>11} {'v0 [m/s]':>9} {'v1 [m/s]':>9}"]
    for p in traj.phases:
        lines.append(f"{p.name:<7} {p.kind:<5} {p.start_time:10.5f} {p.duration:10.5f} {p.length:11.6f} {p.start_speed:9.4f} {p.end_speed:9.4f}")
    return "\n".join(lines)


def report(traj: Trajectory, robot: DeltaRobot, rate_hz: float) -> str:
    js = traj.joint_trajectory(robot, rate_hz)
    peak_w, peak_a = peak_joint_rates(traj, robot, rate_hz)
    vb, vf, vmax = traj.speeds
    return "\n".join(
        [
            f"case {traj.case}, p1 = {traj.p1:.6g}, p2 = {traj.p2:.6g}",
            phase_table(traj),
            f"T_all = {traj.duration:.6f} s   path length = {traj.path_length:.6f} m   V_B = {vb:.4f}  V_F = {vf:.4f}  V_max = {vmax:.4f} m/s",
            f"F_joint = {joint_travel(js.theta):.6f} rad (eq. 48, {len(js)} samples at {rate_hz:g} Hz)",
            "peak |θ̇| [rad/s]  = " + "  ".join(f"{x:.4f}" for x in peak_w),
            "peak |θ̈| [rad/s²] = " + "  ".join(f"{x:.3f}" for x in peak_a),
        ]
    )


def optimise(robot: DeltaRobot, task: PickPlace, limits: JointLimits, opt: OptimizeOptions) -> OptimizeResult:
    try:
        return optimize_p1(task, robot, limits, bounds=opt.bounds, method=opt.method, rate_hz=opt.rate_hz)
    except InfeasibleError as e:
        raise CliError(f"infeasible: {e}", EXIT_INFEASIBLE) from None


def describe_result(res: OptimizeResult) -> str:
    why = "the p1 upper bound" if res.limited_by == "bound" else "a joint limit"
    return (
        f"optimal p1 = {res.p1:.6f} ({res.method}, {res.evaluations} evaluations, {res.wall_time * 1e3:.1f} ms), "
        f"T_all = {res.duration:.6f} s, limited by {why}; most used: {res.binding.describe()}"
    )


def outputs(traj: Trajectory, robot: DeltaRobot, rate: float, csv: Path | None, json_path: Path | None, png: Path | None, limits: JointLimits | None, res: OptimizeResult | None) -> list[str]:
    from deltaph.export import plan_summary, write_csv, write_json

    written = []
    if csv is not None:
        n = write_csv(csv, traj, robot, rate)
        written.append(f"wrote {csv} ({n} rows)")
    if json_path is not None:
        write_json(json_path, plan_summary(traj, robot, rate, limits, res), traj.joint_trajectory(robot, rate))
        written.append(f"wrote {json_path}")
    if png is not None:
        from deltaph.plots import plot_trajectory

        try:
            plot_trajectory(traj, robot, png, limits, rate)
        except ModuleNotFoundError as e:
            raise CliError(str(e), EXIT_INVALID) from None
        written.append(f"wrote {png}")
    return written


def cmd_demo(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rate = 1000.0
    for name, robot, task, limits in paper_cells():
        print(f"=== {name}: the paper's Section 4.1 task on the Section 4.2 robot (arm 1 along +x) ===")
        for label, point in (("pick", task.pick), ("place", task.place)):
            theta = robot.inverse(point)
            print(f"{label} {tuple(round(c, 4) for c in point)} m: θ = ({', '.join(f'{x:.5f}' for x in theta)}) rad")
        try:
            res = optimize_p1(task, robot, limits, method="bracket")
            print(describe_result(res))
            traj = res.trajectory
        except InfeasibleError as e:
            print(f"optimisation: infeasible: {e}")
            print("planning at the paper's simulation value p1 = 0.5 instead")
            traj, res = plan(task, 0.5), None
        print(report(traj, robot, rate))
        files = [f"  {line}" for line in outputs(traj, robot, rate, out / f"{name}.csv", out / f"{name}.json", None, limits, res)]
        try:
            from deltaph.plots import plot_trajectory

            plot_trajectory(traj, robot, out / f"{name}.png", limits, rate)
            files.append(f"  wrote {out / (name + '.png')}")
        except ModuleNotFoundError as e:
            files.append(f"  no plot: {e}")
        print("\n".join(files))
        print()
    print(f"demo output in {out.resolve()}")
    return EXIT_OK


def _p1(cfg: Config, override: str | None) -> tuple[Trajectory, OptimizeResult | None]:
    spec = override if override is not None else cfg.optimize.p1
    if spec == "auto":
        if cfg.limits is None:
            raise CliError(f"{cfg.path}: --p1 auto needs a [limits] table", EXIT_INVALID)
        res = optimise(cfg.robot, cfg.task, cfg.limits, cfg.optimize)
        return res.trajectory, res
    try:
        p1 = float(spec)
    except ValueError:
        raise CliError(f"--p1 must be 'auto' or a number, got {spec!r}", EXIT_INVALID) from None
    p2 = cfg.optimize.p2 if override is None else None
    return plan(cfg.task, p1, p2, robot=cfg.robot), None


def cmd_plan(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    traj, res = _p1(cfg, args.p1)
    if res is not None:
        print(describe_result(res))
    print(report(traj, cfg.robot, rate))
    for line in outputs(traj, cfg.robot, rate, args.csv, args.json, args.plot, cfg.limits, res):
        print(line)
    return EXIT_OK


def cmd_check(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    rate = cfg.optimize.rate_hz
    print(f"{cfg.path}: valid; case {cfg.task.case}, w = {cfg.task.horizontal_distance:.6f} m, j1 = {cfg.task.j1:.6f} m, j2 = {cfg.task.j2:.6f} m")
    traj, res = _p1(cfg, None)
    if res is not None:
        print(describe_result(res))
    traj.check_reachable(cfg.robot, rate)
    print(f"workspace: every {1e3 / rate:g} ms tick of the {traj.duration:.6f} s cycle at p1 = {traj.p1:.6g} is reachable")
    arm, vol, t_arm, t_vol = traj.singularity_margin(cfg.robot, rate)
    tol = _core.SINGULARITY_TOL
    print(f"singularity: min |w·ψ| = {arm:.4f} at t = {t_arm:.4f} s, min |det J_x| = {vol:.4f} at t = {t_vol:.4f} s (threshold {tol:g})")
    if cfg.limits is not None:
        print("limit margins (used fraction, most used first):")
        for m in margins(traj, cfg.robot, cfg.limits, rate):
            flag = "  BROKEN" if m.used > 1.0 else ""
            print(f"  {100 * m.used:6.1f}%  {m.describe()}{flag}")
    return EXIT_OK


def _range(spec: str) -> np.ndarray:
    try:
        start, stop, step = (float(x) for x in spec.split(":"))
    except ValueError:
        raise CliError(f"--p1 must be START:STOP:STEP, got {spec!r}", EXIT_INVALID) from None
    if not step > 0 or stop < start:
        raise CliError(f"--p1 {spec}: need STEP > 0 and STOP >= START", EXIT_INVALID)
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)


def cmd_sweep(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    values = _range(args.p1)
    result = sweep_p1(cfg.task, cfg.robot, values, cfg.limits, cfg.optimize.rate_hz)
    print(result.to_text())
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="deltaph", description="Pick-and-place trajectories for Delta robots (PH-curve door paths).")
    ap.add_argument("--version", action="version", version=f"deltaph {_core.__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="the paper's Case 1 and Case 2 cells: optimise, print, write CSV/JSON/plots")
    d.add_argument("--out", default="deltaph-demo", help="output folder (default ./deltaph-demo)")
    d.set_defaults(func=cmd_demo)
    p = sub.add_parser("plan", help="plan the cell of a TOML config")
    p.add_argument("config")
    p.add_argument("--p1", default=None, help="'auto' (optimise) or a value; default from [optimize]")
    p.add_argument("--rate", type=float, default=None, help="controller rate in Hz (default from [optimize], 1000)")
    p.add_argument("--csv", type=Path, default=None)
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--plot", type=Path, default=None, metavar="OUT.png")
    p.set_defaults(func=cmd_plan)
    c = sub.add_parser("check", help="validate a config; report workspace, singularity and limit margins")
    c.add_argument("config")
    c.set_defaults(func=cmd_check)
    s = sub.add_parser("sweep", help="the paper's Tables I/II for any cell")
    s.add_argument("config")
    s.add_argument("--p1", required=True, metavar="START:STOP:STEP")
    s.set_defaults(func=cmd_sweep)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command in ("plan",) and args.rate is not None and not args.rate > 0:
        print(f"deltaph: error: --rate must be > 0, got {args.rate}", file=sys.stderr)
        return EXIT_INVALID
    try:
        return int(args.func(args))
    except CliError as e:
        print(f"deltaph: error: {e}", file=sys.stderr)
        return e.code
    except InfeasibleError as e:
        print(f"deltaph: error: infeasible: {e}", file=sys.stderr)
        return EXIT_INFEASIBLE
    except DeltaphError as e:
        print(f"deltaph: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
