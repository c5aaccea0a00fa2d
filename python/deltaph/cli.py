"""The ``deltaph`` command: demo, init, plan, check, sweep, payload, cycle, compare, map, sim.

Exit codes: 0 ok, 2 invalid input (bad config, bad task, unreachable path, missing matplotlib,
unwritable output), 3 infeasible (no p1 meets the joint limits, the planned cycle breaks them, or
the carried part hits a partition of the configured ``[cell]``).
Errors go to stderr, one readable line each, never a traceback. Nothing that breaks a configured
limit is written unless ``--allow-violations`` is given, and then the files say so.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import tempfile
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from deltaph import _core, paper
from deltaph._core import CartesianLimits, CollisionError, DeltaDynamics, DeltaphError, DeltaRobot, JointLimits, Margin, Trajectory, plan
from deltaph.analysis import joint_travel, peak_joint_rates
from deltaph.config import Config, load_config
from deltaph.drive import DriveConvention, drive_arg
from deltaph.limits import margins
from deltaph.optimize import InfeasibleError, OptimizeOptions, OptimizeResult, TimeOptimalResult, _optimize, plan_time_optimal, sweep_p1
from deltaph.view import cli as view_cli

EXIT_OK, EXIT_INVALID, EXIT_INFEASIBLE = 0, 2, 3

T = TypeVar("T")


class CliError(Exception):
    """An error with its exit code, printed as one line."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def phase_table(traj: Trajectory) -> str:
    lines = [f"{'phase':<7} {'kind':<5} {'start [s]':>10} {'T_i [s]':>10} {'length [m]':>11} {'v0 [m/s]':>9} {'v1 [m/s]':>9}"]
    for p in traj.phases:
        lines.append(
            f"{p.name:<7} {p.kind:<5} {p.start_time:10.5f} {p.duration:10.5f} {p.length:11.6f} {p.start_speed:9.4f} {p.end_speed:9.4f}"
        )
    return "\n".join(lines)


def report(traj: Trajectory, robot: DeltaRobot, rate_hz: float) -> str:
    js = traj.joint_trajectory(robot, rate_hz)
    peak_w, peak_a = peak_joint_rates(traj, robot, rate_hz)
    sp = traj.speeds
    head = f"case {traj.case}, " + (f"p1 = {traj.p1:.6g}, p2 = {traj.p2:.6g}" if traj.p1 is not None else f"{traj.kind} timing")
    speeds = "" if sp is None else f"   V_B = {sp.v_b:.4f}  V_F = {sp.v_f:.4f}  V_max = {sp.v_max:.4f} m/s"
    return "\n".join(
        [
            head,
            phase_table(traj),
            f"T_all = {traj.duration:.6f} s   path length = {traj.path_length:.6f} m{speeds}",
            f"F_joint = {joint_travel(js.theta):.6f} rad (eq. 48, {len(js)} samples at {rate_hz:g} Hz)",
            "peak |θ̇| [rad/s]  = " + "  ".join(f"{x:.4f}" for x in peak_w),
            "peak |θ̈| [rad/s²] = " + "  ".join(f"{x:.3f}" for x in peak_a),
        ]
    )


def margin_table(ms: list[Margin]) -> str:
    """The margins, most used first; a broken limit is marked."""
    lines = ["limit margins (used fraction, most used first):"]
    for m in sorted(ms, key=lambda m: -m.used):
        flag = "  BROKEN" if not m.ok else ""
        lines.append(f"  {100 * max(m.used, 0.0):6.1f}%  {m.describe()}{flag}")
    return "\n".join(lines)


def config_margins(cfg: Config, traj: Trajectory, rate: float) -> list[Margin]:
    """Every margin of the config's limits on ``traj``, most used first (none without limits)."""
    return [] if cfg.limits is None else margins(traj, cfg.robot, cfg.limits, rate, cfg.dynamics, cfg.tcp)


def broken(ms: list[Margin]) -> list[Margin]:
    """The margins of ``ms`` whose limit is broken."""
    return [m for m in ms if not m.ok]


def describe_result(res: OptimizeResult | TimeOptimalResult) -> str:
    if isinstance(res, TimeOptimalResult):
        return (
            f"{res.planner}: T = {res.duration:.6f} s (without the jerk limit {res.bound:.6f} s; no motion within these limits "
            f"is shorter than {res.lower_bound:.6f} s), {res.iterations} SLP rounds, "
            f"{res.wall_time * 1e3:.1f} ms; most used: {res.binding.describe()}"
        )
    why = "the p1 upper bound" if res.limited_by == "bound" else "a joint limit"
    return (
        f"optimal p1 = {res.p1:.6f} ({res.method}, {res.evaluations} evaluations, {res.wall_time * 1e3:.1f} ms), "
        f"T_all = {res.duration:.6f} s, limited by {why}; most used: {res.binding.describe()}"
    )


def _writable(path: Path | None, flag: str) -> None:
    """Says in one line why ``path`` cannot be an output file (a folder), without creating anything."""
    if path is None:
        return
    if path.is_dir():
        raise CliError(f"{flag} {path}: is a folder; give a file name", EXIT_INVALID)


def _is_special(path: Path) -> bool:
    """An existing file that is not a regular file (``/dev/stdout``, ``/dev/null``, a pipe): written
    in place, since it cannot be replaced by a rename."""
    return path.exists() and not path.is_file() and not path.is_dir()


def _same(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name the same file (resolved paths, or the same inode)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def check_outputs(config: str | Path | None, named: Sequence[tuple[str, Path | None]]) -> list[tuple[str, Path]]:
    """The output files of one command, checked before any work is done: none may be a folder, the
    config file itself, or the same file as another output (compared by resolved path). Returns the
    (flag, path) pairs that are given."""
    given = [(flag, Path(path)) for flag, path in named if path is not None]
    for i, (flag, path) in enumerate(given):
        _writable(path, flag)
        if config is not None and _same(path, Path(config)):
            raise CliError(
                f"{flag} {path} is the config file itself: writing it would overwrite the cell; give another file name", EXIT_INVALID
            )
        for other_flag, other in given[:i]:
            if not _is_special(path) and _same(path, other):
                raise CliError(
                    f"{other_flag} {other} and {flag} {path} are the same file: give each output its own file name", EXIT_INVALID
                )
    return given


class Outputs:
    """The files one command writes, all or nothing: each is written to a temporary file next to
    it and renamed over its name only when every output has been written; on any failure the
    temporary files (and the folders made for them) are removed and nothing is left behind.
    Devices and pipes (``/dev/stdout``) are written in place. Use as a context manager::

        with Outputs(cfg.path, [("--csv", args.csv), ("--json", args.json)]) as out:
            out.write(args.csv, lambda p: write_csv(p, ...))
    """

    def __init__(self, config: str | Path | None, named: Sequence[tuple[str, Path | None]]):
        self.flags = {Path(path): flag for flag, path in check_outputs(config, named)}
        self._temps: list[tuple[Path, Path]] = []  # (temporary, final)
        self._made: list[Path] = []  # folders created for the outputs, outermost first

    def __enter__(self) -> Outputs:
        for path, flag in self.flags.items():
            missing = [d for d in (path.parent, *path.parent.parents) if not d.exists()][::-1]
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                self._abort()
                raise CliError(f"{flag} {path}: cannot create the folder {path.parent} ({e.strerror})", EXIT_INVALID) from None
            self._made.extend(missing)
        return self

    def write(self, path: Path, write: Callable[[Path], T]) -> T:
        """``write(p)`` with ``p`` the temporary file of the output ``path`` (``path`` itself for a
        device or pipe); an ``OSError`` is a one-line ``CliError`` naming the output."""
        path = Path(path)
        flag = self.flags.get(path, "output")
        try:
            if _is_special(path):
                return write(path)
            final = path.resolve()  # a symbolic link keeps pointing at the file, which is replaced
            fd, name = tempfile.mkstemp(dir=final.parent, prefix=f".{final.name}.", suffix=f".tmp{final.suffix}")
            os.close(fd)
            self._temps.append((Path(name), final))
            return write(Path(name))
        except OSError as e:
            raise CliError(f"{flag} {path}: cannot write it ({e.strerror or e})", EXIT_INVALID) from None

    def _commit(self) -> None:
        umask = os.umask(0)
        os.umask(umask)
        try:
            for tmp, final in self._temps:
                mode = final.stat().st_mode & 0o7777 if final.exists() else 0o666 & ~umask
                os.chmod(tmp, mode)
                os.replace(tmp, final)
        except OSError as e:
            self._abort()
            raise CliError(f"cannot write the outputs ({e.strerror or e})", EXIT_INVALID) from None
        self._temps = []

    def _abort(self) -> None:
        for tmp, _ in self._temps:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self._temps = []
        for folder in reversed(self._made):  # innermost first; only the empty ones go
            with contextlib.suppress(OSError):
                folder.rmdir()
        self._made = []

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: Any) -> None:
        if kind is None:
            self._commit()
        else:
            self._abort()


def outputs(
    traj: Trajectory,
    robot: DeltaRobot,
    rate: float,
    csv: Path | None,
    json_path: Path | None,
    png: Path | None,
    limits: JointLimits | None,
    res: OptimizeResult | None,
    violations: list[Margin] | None = None,
    dynamics: DeltaDynamics | None = None,
    drive: DriveConvention | None = None,
    tcp: CartesianLimits | None = None,
    config: str | Path | None = None,
) -> list[str]:
    """Writes the requested CSV, JSON and plot of ``traj``, all or nothing (see :class:`Outputs`);
    none may be ``config`` or another of them. Returns the "wrote ..." lines."""
    from deltaph.export import plan_summary, write_csv, write_json

    written = []
    with Outputs(config, [("--csv", csv), ("--json", json_path), ("--plot", png)]) as out:
        if csv is not None:
            n = out.write(csv, lambda p: write_csv(p, traj, robot, rate, violations=violations, dynamics=dynamics, drive=drive))
            written.append(f"wrote {csv} ({n} rows)")
        if json_path is not None:
            summary = plan_summary(traj, robot, rate, limits, res, dynamics, tcp)
            js = traj.joint_trajectory(robot, rate, dynamics)
            out.write(json_path, lambda p: write_json(p, summary, js, drive))
            written.append(f"wrote {json_path}")
        if png is not None:
            from deltaph.plots import plot_trajectory

            try:
                out.write(png, lambda p: plot_trajectory(traj, robot, p, limits, rate, dynamics=dynamics))
            except ModuleNotFoundError as e:
                raise CliError(str(e), EXIT_INVALID) from None
            written.append(f"wrote {png}")
    return written


#: The joint jerk limit (rad/s³, every joint) of the demo's jerk-limited time-optimal plan.
DEMO_JERK = 8000.0


@dataclass(frozen=True)
class PlannerRow:
    """One planner's motion on a demo cell: ``duration`` (s), ``picks_per_minute`` (there and back,
    no dwell: ``deltaph.study.picks_per_minute``), ``peak_jerk`` the largest |θ⃛| over the joints
    inside the motion's smooth pieces (exact extremes, ``joint_extremes(..., jerk=True)``) and
    ``peak_tick_jerk`` the largest |Δθ̈/Δt| between neighbouring servo ticks (which also sees the
    steps of θ̈ a planner without a jerk limit makes); ``error`` why the planner gave no motion."""

    label: str
    trajectory: Trajectory | None
    duration: float = float("nan")
    picks_per_minute: float = float("nan")
    peak_jerk: float = float("nan")
    peak_tick_jerk: float = float("nan")
    error: str | None = None


def planner_row(label: str, traj: Trajectory, robot: DeltaRobot, rate: float) -> PlannerRow:
    """The figures of :class:`PlannerRow` for ``traj``."""
    from deltaph.plots import joint_jerk_samples
    from deltaph.study import picks_per_minute

    ex = traj.joint_extremes(robot, rate, None, True)
    peak = float(np.maximum(np.abs(ex.max[3]), np.abs(ex.min[3])).max())
    _, tick = joint_jerk_samples(traj, robot, rate)
    return PlannerRow(label, traj, traj.duration, picks_per_minute(traj.duration), peak, float(np.abs(tick).max()))


def planner_rows(
    paper_traj: Trajectory, paper_label: str, task: Any, robot: DeltaRobot, limits: JointLimits, rate: float, jerk: float = DEMO_JERK
) -> list[PlannerRow]:
    """The paper's plan and ``plan_time_optimal`` without a jerk limit and with ``jerk`` (rad/s³)
    on the same task and velocity/acceleration limits, side by side."""
    free = limits.replace(jerk=None)
    capped = limits.replace(jerk=jerk)
    rows = [planner_row(paper_label, paper_traj, robot, rate)]
    for label, lim in (("time-optimal, no jerk limit", free), (f"time-optimal, jerk <= {jerk:g}", capped)):
        try:
            opt = plan_time_optimal(task, robot, lim)
        except DeltaphError as e:
            rows.append(PlannerRow(label, None, error=f"{type(e).__name__}: {e}"))
            continue
        if opt.planner != "time-optimal":
            label = f"{label} ({opt.planner})"
        rows.append(planner_row(label, opt.trajectory, robot, rate))
    return rows


def planner_table(rows: list[PlannerRow], rate: float) -> str:
    """The rows of :func:`planner_rows` as a table."""
    w = max(len(r.label) for r in rows)
    lines = [
        f"{'planner':<{w}} {'T [s]':>9} {'picks/min':>10} {'peak |θ⃛| [rad/s³]':>19} {f'peak |Δθ̈/Δt| @ {rate:g} Hz':>24}",
    ]
    for r in rows:
        if r.error is not None:
            lines.append(f"{r.label:<{w}} no plan: {r.error}")
        else:
            lines.append(f"{r.label:<{w}} {r.duration:9.5f} {r.picks_per_minute:10.1f} {r.peak_jerk:19.0f} {r.peak_tick_jerk:24.0f}")
    lines.append("(picks/min: there and back, no dwell, 60/(2·T); peak |θ⃛| inside the smooth pieces, |Δθ̈/Δt| also sees θ̈ steps)")
    return "\n".join(lines)


def cmd_demo(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rate = 1000.0
    for name, cfg in paper.cells().items():
        robot, task, limits = cfg.robot, cfg.task, cfg.limits
        assert limits is not None  # every paper cell has its limits
        print(f"=== {name}: the paper's Section 4.1 task on the Section 4.2 robot ({cfg.path.name}) ===")
        for label, point in (("pick", task.pick), ("place", task.place)):
            theta = robot.inverse(point)
            print(f"{label} {tuple(round(c, 4) for c in point)} m: θ = ({', '.join(f'{x:.5f}' for x in theta)}) rad")
        try:
            res = _optimize(task, robot, limits, OptimizeOptions(method="bracket"), cfg.dynamics)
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
        label = f"paper, optimal p1 = {traj.p1:.4f}" if res is not None else f"paper, p1 = {traj.p1:g} (breaks the limits)"
        rows = planner_rows(traj, label, task, robot, limits, rate)
        print(planner_table(rows, rate))
        try:
            from deltaph.plots import plot_planners

            motions = {r.label: r.trajectory for r in rows if r.trajectory is not None}
            title = f"{name}: the paper's plan and the time-optimal plans"
            files.append(f"  wrote {plot_planners(motions, robot, out / f'{name}_planners.png', rate, DEMO_JERK, title)}")
        except ModuleNotFoundError as e:
            files.append(f"  no plot: {e}")
        print("\n".join(files))
        print()
    print(f"demo output in {out.resolve()}")
    return EXIT_OK


def planned(cfg: Config, p1_override: str | None) -> tuple[Trajectory, OptimizeResult | None]:
    """The trajectory of a config: optimised when p1 is "auto" (config or ``--p1``), else planned at
    the given p1; with the optimiser's result when there is one."""
    spec = p1_override if p1_override is not None else cfg.optimize.p1
    if spec == "auto":
        if cfg.limits is None:
            raise CliError(
                f"{cfg.path}: --p1 auto needs a [limits] table (position, velocity, acceleration); add one or pass --p1 VALUE", EXIT_INVALID
            )
        if cfg.optimize.method == "time-optimal":
            opt = plan_time_optimal(cfg.task, cfg.robot, cfg.limits, cfg.tcp, cfg.dynamics)
            return opt.trajectory, opt  # type: ignore[return-value]
        res = _optimize(cfg.task, cfg.robot, cfg.limits, cfg.optimize, cfg.dynamics)
        return res.trajectory, res
    try:
        p1 = float(spec)
        OptimizeOptions(p1=p1)
    except (ValueError, DeltaphError) as e:
        raise CliError(f"--p1 must be 'auto' or a number in [0, {_core.MAX_P1:g}], got {spec!r} ({e})", EXIT_INVALID) from None
    p2 = cfg.optimize.p2 if p1_override is None else None
    return plan(cfg.task, p1, p2, robot=cfg.robot), None


def cmd_plan(args: argparse.Namespace) -> int:
    check_outputs(args.config, [("--csv", args.csv), ("--json", args.json), ("--plot", args.plot)])
    cfg = load_config(args.config)
    rate = args.rate if args.rate is not None else cfg.optimize.rate_hz
    traj, res = planned(cfg, args.p1)
    if res is not None:
        print(describe_result(res))
    print(report(traj, cfg.robot, rate))
    ms = config_margins(cfg, traj, rate)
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
    drive = _drive(cfg, args.joint_names)
    for line in outputs(
        traj, cfg.robot, rate, args.csv, args.json, args.plot, cfg.limits, res, bad or None, cfg.dynamics, drive, cfg.tcp, cfg.path
    ):
        print(line)
    if bad:
        print(f"warning: written with --allow-violations: the plan breaks {len(bad)} limit(s), worst {bad[0].describe()}", file=sys.stderr)
    return EXIT_OK


def _drive(cfg: Config, joint_names: str | None) -> DriveConvention | None:
    """The config's [drive] with ``--joint-names a,b,c`` over its names (None: deltaph's own)."""
    if joint_names is None:
        return cfg.drive
    return drive_arg(cfg.drive, [n.strip() for n in joint_names.split(",")])


def clearance(cfg: Config, traj: Trajectory, rate: float) -> None:
    """With a [cell], checks the swept part against its partitions: prints the minimum clearance,
    or raises CliError (exit 3) naming the partition, the time and the depth."""
    if cfg.cell is None:
        return
    try:
        r = cfg.cell.check(traj, rate)
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    c = r.closest
    where = "" if c is None else f" (partition {c.partition}, at t = {c.time:.4f} s)"
    print(f"clearance: the carried part clears every partition of [cell] by >= {r.min_distance * 1e3:.3f} mm{where}")


def cmd_check(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    rate = cfg.optimize.rate_hz
    print(
        f"{cfg.path}: config valid; case {cfg.task.case}, w = {cfg.task.horizontal_distance:.6f} m, "
        f"j1 = {cfg.task.j1:.6f} m, j2 = {cfg.task.j2:.6f} m"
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
        f"singularity: min |w·ψ| = {sm.arm:.4f} at t = {sm.arm_time:.4f} s, "
        f"min |det J_x| = {sm.volume:.4f} at t = {sm.volume_time:.4f} s (threshold {tol:g})"
    )
    if cfg.limits is not None:
        ms = config_margins(cfg, traj, rate)
        print(margin_table(ms))
        if broken(ms):
            code = EXIT_INFEASIBLE
    try:
        clearance(cfg, traj, rate)
    except CliError as e:
        print(str(e))
        code = EXIT_INFEASIBLE
    return code


MAX_SWEEP_ROWS = 10_000


def p1_range(spec: str) -> np.ndarray:
    """The p1 values of ``START:STOP:STEP`` (STOP included when on the grid)."""
    try:
        start, stop, step = (float(x) for x in spec.split(":"))
    except ValueError:
        raise CliError(f"--p1 must be START:STOP:STEP, got {spec!r}", EXIT_INVALID) from None
    if not all(np.isfinite((start, stop, step))):
        raise CliError(f"--p1 {spec}: START, STOP and STEP must be finite numbers", EXIT_INVALID)
    if not step > 0 or stop < start or start < 0:
        raise CliError(f"--p1 {spec}: need 0 <= START <= STOP and STEP > 0", EXIT_INVALID)
    if stop > _core.MAX_P1:
        raise CliError(f"--p1 {spec}: STOP must be <= {_core.MAX_P1:g}", EXIT_INVALID)
    rows = np.floor((stop - start) / step + 1e-9) + 1  # a float: a tiny STEP gives inf, not an OverflowError
    if not rows <= MAX_SWEEP_ROWS:
        raise CliError(f"--p1 {spec}: {rows:.3g} rows; a sweep takes at most {MAX_SWEEP_ROWS}: raise STEP", EXIT_INVALID)
    return start + step * np.arange(int(rows))


def cmd_sweep(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    values = p1_range(args.p1)
    result = sweep_p1(cfg.task, cfg.robot, values, cfg.limits, cfg.optimize.rate_hz)
    print(result.to_text())
    return EXIT_OK


#: Most payload steps of ``deltaph payload``: each step plans both planners (tens of ms each).
MAX_PAYLOAD_STEPS = 1000


def cmd_payload(args: argparse.Namespace) -> int:
    from deltaph.study import PAYLOAD_PLANNERS, payload_table

    cfg = load_config(args.config)
    if cfg.dynamics is None or cfg.limits is None:
        raise CliError(
            f"{cfg.path}: the payload study needs a [dynamics] table and a [limits] table with limits.torque; add them (see deltaph init)",
            EXIT_INVALID,
        )
    top = args.max if args.max is not None else max(cfg.dynamics.payload, 1.0)
    if not (np.isfinite(top) and top >= 0 and 1 <= args.steps <= MAX_PAYLOAD_STEPS):
        raise CliError(
            f"--max must be a finite number >= 0 (kg) and --steps an integer in [1, {MAX_PAYLOAD_STEPS}], "
            f"got --max {top} --steps {args.steps}",
            EXIT_INVALID,
        )
    payloads = np.linspace(0.0, top, args.steps + 1)
    planners = PAYLOAD_PLANNERS if args.planner == "both" else (args.planner,)
    print(payload_table(cfg.task, cfg.robot, cfg.dynamics, cfg.limits, payloads, cfg.optimize, planners).to_text())
    return EXIT_OK


CONFIG_HELP = "the cell's TOML file ([robot], [task], optional [limits], [optimize], [dynamics]); `deltaph init` writes a template"


def cmd_init(args: argparse.Namespace) -> int:
    from deltaph.template import write_template

    path = Path(args.path)
    if path.is_dir():
        raise CliError(f"{path}: is a folder; give a file name, e.g. {path / 'cell.toml'}", EXIT_INVALID)
    if path.exists() and not args.force:
        raise CliError(f"{path} exists; pass --force to overwrite it, or give another PATH", EXIT_INVALID)
    # Written whole or not at all (a full disk leaves no half template).
    with Outputs(None, [("PATH", path)]) as out:
        out.write(path, lambda p: write_template(p, force=True))
    print(f"wrote {path}: the paper's Case 1 cell, every key commented; next: deltaph check {path}")
    return EXIT_OK


def cmd_cycle(args: argparse.Namespace) -> int:
    from deltaph.cycle import plan_cycle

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
    bad = broken(config_margins(cfg, r.trajectory, rate))
    if bad:
        raise CliError(f"the cycle breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}; nothing written", EXIT_INFEASIBLE)
    drive = _drive(cfg, args.joint_names)
    for line in outputs(
        r.trajectory, cfg.robot, rate, args.csv, args.json, args.plot, cfg.limits, None, None, cfg.dynamics, drive, cfg.tcp, cfg.path
    ):
        print(line)
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    from deltaph.compare import compare_section_4_3

    r = compare_section_4_3()
    print("Section 4.3: pick (-140, 0, -780) mm, place (140, 0, -780) mm, h1 = h2 = 50 mm, a 40 mm partition at x = -139.1 mm")
    print(r.table())
    if args.plot is not None:
        out = Path(args.plot)
        if out.exists() and not out.is_dir():
            raise CliError(f"--plot {out}: is a file; give a folder for the figures", EXIT_INVALID)
        try:
            from deltaph.plots import plot_section_4_3
        except ModuleNotFoundError as e:
            raise CliError(str(e), EXIT_INVALID) from None
        figures = [out / "section_4_3.png", out / "cell_3d.html"]
        with Outputs(None, [("--plot", f) for f in figures]) as files:
            files.write(figures[0], lambda p: plot_section_4_3(r, p))
            files.write(figures[1], lambda p: view_cli.write_comparison_html(r, p))
        for f in figures:
            print(f"wrote {f}")
    clears = r.door_path.collided_partition is None
    collide = r.ph_corners.collided_partition is not None and r.superposition.collided_partition is not None
    print(
        "outcome: "
        + ("both baselines collide" if collide else "a baseline clears")
        + ", "
        + ("the door path clears the partition" if clears else "the door path COLLIDES")
    )
    return EXIT_OK if clears else EXIT_INFEASIBLE


#: Most moves a ``deltaph map`` plans (picks × places): about 5 GB of results and several minutes
#: of planning on a few cores.
MAX_MAP_MOVES = 10_000_000


def grid_points(spec: str, what: str) -> np.ndarray:
    """``X0:X1:NX,Y0:Y1:NY,Z`` (each axis a value or START:STOP:COUNT, metres) → the grid's points:
    finite numbers, an integer COUNT >= 1, at most ``MAX_MAP_MOVES`` points."""
    axes = spec.split(",")
    if len(axes) != 3:
        raise CliError(f"--{what} {spec}: need three comma-separated axes x,y,z, each V or START:STOP:COUNT", EXIT_INVALID)
    specs = []
    for ax in axes:
        try:
            parts = [float(v) for v in ax.split(":")]
        except ValueError:
            raise CliError(f"--{what} {spec}: {ax!r} is not a number or START:STOP:COUNT", EXIT_INVALID) from None
        if not all(math.isfinite(v) for v in parts):
            raise CliError(f"--{what} {spec}: {ax!r}: every value must be a finite number (m)", EXIT_INVALID)
        if len(parts) == 1:
            specs.append((parts[0], parts[0], 1))
        elif len(parts) == 3 and parts[2] >= 1 and parts[2] == int(parts[2]):
            if parts[2] > MAX_MAP_MOVES:
                raise CliError(
                    f"--{what} {spec}: COUNT {parts[2]:.0f} in {ax!r}; an axis takes at most {MAX_MAP_MOVES:.0e} points", EXIT_INVALID
                )
            specs.append((parts[0], parts[1], int(parts[2])))
        else:
            raise CliError(f"--{what} {spec}: {ax!r} must be V or START:STOP:COUNT with an integer COUNT >= 1", EXIT_INVALID)
    total = math.prod(c for _, _, c in specs)
    if total > MAX_MAP_MOVES:
        raise CliError(f"--{what} {spec}: {total} points; a grid takes at most {MAX_MAP_MOVES:.0e}: use smaller COUNTs", EXIT_INVALID)
    x, y, z = np.meshgrid(*(np.linspace(a, b, c) for a, b, c in specs), indexing="ij")
    return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


def cmd_map(args: argparse.Namespace) -> int:
    from deltaph.study import cycle_time_map

    named = [("--out", args.out), ("--plot", args.plot)]
    check_outputs(args.config, named)
    if args.out is not None and args.out.suffix not in (".npz", ".csv"):
        raise CliError(f"--out {args.out}: the map is written as .npz or .csv, got the suffix {args.out.suffix!r}", EXIT_INVALID)
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            from deltaph.plots import MISSING

            raise CliError(MISSING, EXIT_INVALID) from None
    picks, places = grid_points(args.picks, "picks"), grid_points(args.places, "places")
    if len(picks) * len(places) > MAX_MAP_MOVES:
        raise CliError(
            f"--picks and --places: {len(picks)} × {len(places)} = {len(picks) * len(places)} moves; a map takes at most "
            f"{MAX_MAP_MOVES:.0e}: use fewer points per axis",
            EXIT_INVALID,
        )
    cfg = load_config(args.config)
    t = cfg.task
    p1 = cfg.optimize.p1 if isinstance(cfg.optimize.p1, (int, float)) else 0.5
    res = cycle_time_map(
        cfg.robot,
        cfg.limits,
        picks,
        places,
        clearance_z=t.clearance_z,
        transition=t.transition,
        method=args.method,
        dynamics=cfg.dynamics,
        vertical_accel=t.vertical_accel,
        horizontal_accel=t.horizontal_accel,
        p1=p1,
        bounds=cfg.optimize.bounds,
        rate_hz=cfg.optimize.rate_hz,
    )
    print(f"{res.shape[0]} × {res.shape[1]} moves ({args.method}): {100 * res.feasible_fraction:.1f}% feasible")
    if res.feasible.any():
        print(f"picks per minute: {np.nanmin(res.picks_per_minute):.1f} - {np.nanmax(res.picks_per_minute):.1f}")
    with Outputs(cfg.path, named) as out:
        if args.out is not None:
            out.write(args.out, res.save)
        if args.plot is not None:
            from deltaph.plots import plot_cycle_time_map

            out.write(args.plot, lambda p: plot_cycle_time_map(res, cfg.robot, p))
    for path in (args.out, args.plot):
        if path is not None:
            print(f"wrote {path}")
    return EXIT_OK


#: The default joint loop of ``deltaph sim``: critically damped at this bandwidth (Hz) on the lumped
#: arm inertia, as in ``examples/07_physics_check.py`` and the sim tests (kp = I·ω², kd = 2·I·ω).
SIM_BANDWIDTH_HZ = 10.0

SIM_MISSING = (
    "the physics check needs mujoco, which is not installed: "
    'pip install mujoco (the [sim] extra: pip install ".[sim]" in a deltaph checkout)'
)


def sim_gains(robot: DeltaRobot, dyn: DeltaDynamics, bandwidth_hz: float = SIM_BANDWIDTH_HZ) -> tuple[float, float]:
    """PD gains (kp in N·m/rad, kd in N·m·s/rad) of a critically damped joint loop at ``bandwidth_hz``
    on the lumped arm inertia I_b of ``dyn``: kp = I_b·ω², kd = 2·I_b·ω with ω = 2π·bandwidth_hz."""
    w = 2 * np.pi * bandwidth_hz
    inertia = dyn.arm_lumped_inertia(robot)
    return inertia * w * w, 2 * inertia * w


def _track_summary(r: Any) -> dict[str, Any]:
    """One ``deltaph.sim.TrackResult``'s errors as plain data (m, rad)."""
    return {
        "tcp_error_max": r.tcp_error_max,
        "tcp_error_rms": r.tcp_error_rms,
        "joint_error_max": [float(x) for x in r.joint_error_max],
        "joint_error_rms": [float(x) for x in r.joint_error_rms],
        "loop_violation_max": r.loop_violation_max,
    }


def sim_summary(cfg: Config, traj: Trajectory, ff: Any, pd: Any) -> dict[str, Any]:
    """The physics check as plain data: the plan, the gains, both runs' errors and the torque agreement."""
    ag = ff.agreement
    return {
        "config": str(cfg.path),
        "planner": traj.kind,
        "p1": traj.p1,
        "duration": traj.duration,
        "rate_hz": ff.rate_hz,
        "kp": [float(x) for x in ff.kp],
        "kd": [float(x) for x in ff.kd],
        "feedforward": _track_summary(ff),
        "pd_only": _track_summary(pd),
        "tcp_error_ratio": pd.tcp_error_max / ff.tcp_error_max if ff.tcp_error_max > 0 else None,
        "torque_agreement": {"peak_torque": ag.peak_torque, "rms_error": ag.rms_error, "peak_error": ag.peak_error},
        "units": "m, rad, N·m; rms_error and peak_error are shares of peak_torque",
    }


def sim_table(s: dict[str, Any]) -> str:
    """The physics check of :func:`sim_summary` as a readable table (mm, mrad)."""
    ff, pd = s["feedforward"], s["pd_only"]
    ratio = s["tcp_error_ratio"]

    def row(label: str, a: float, b: float, scale: float, r: str = "") -> str:
        return f"  {label:<24} {a * scale:12.4f} {b * scale:12.4f} {r:>8}".rstrip()

    ag = s["torque_agreement"]
    lines = [
        f"  {'':<24} {'FF + PD':>12} {'PD only':>12} {'PD/FF':>8}",
        row("TCP error max [mm]", ff["tcp_error_max"], pd["tcp_error_max"], 1e3, "-" if ratio is None else f"{ratio:.1f}x"),
        row("TCP error RMS [mm]", ff["tcp_error_rms"], pd["tcp_error_rms"], 1e3, _ratio(pd["tcp_error_rms"], ff["tcp_error_rms"])),
    ]
    a, b = max(ff["joint_error_max"]), max(pd["joint_error_max"])
    lines.append(row("joint error max [mrad]", a, b, 1e3, _ratio(b, a)))
    a, b = _rms(ff["joint_error_rms"]), _rms(pd["joint_error_rms"])
    lines.append(row("joint error RMS [mrad]", a, b, 1e3, _ratio(b, a)))
    lines.append(row("loop closure max [µm]", ff["loop_violation_max"], pd["loop_violation_max"], 1e6))
    lines.append(
        f"torque, lumped model against the simulator's inverse dynamics: RMS error {100 * ag['rms_error']:.2f}%, "
        f"peak error {100 * ag['peak_error']:.2f}% of the peak torque {ag['peak_torque']:.4f} N·m"
    )
    return "\n".join(lines)


def _rms(per_joint: list[float]) -> float:
    """The RMS over the joints and ticks from the per-joint RMS values."""
    return float(np.sqrt(np.mean(np.square(per_joint))))


def _ratio(num: float, den: float) -> str:
    return f"{num / den:.1f}x" if den > 0 else "-"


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
    kp0, kd0 = sim_gains(cfg.robot, cfg.dynamics, args.bandwidth)
    kp = args.kp if args.kp is not None else kp0
    kd = args.kd if args.kd is not None else kd0
    if not (np.isfinite(kp) and np.isfinite(kd) and kp >= 0 and kd >= 0):
        raise CliError(f"--kp and --kd must be finite numbers >= 0, got kp = {kp}, kd = {kd}", EXIT_INVALID)
    traj, res = planned(cfg, args.p1)
    if res is not None:
        print(describe_result(res))
    bad = broken(config_margins(cfg, traj, rate))
    if bad:
        print(f"warning: the plan breaks {len(bad)} limit(s) of [limits], worst {bad[0].describe()}; simulating it anyway", file=sys.stderr)
    try:
        ff = sim.track(traj, cfg.robot, cfg.dynamics, kp, kd, rate)
        pd = sim.track(traj, cfg.robot, cfg.dynamics, kp, kd, rate, feedforward=False)
    except ValueError as e:
        raise CliError(f"simulation: {e}", EXIT_INVALID) from None
    s = sim_summary(cfg, traj, ff, pd)
    at = f"p1 = {traj.p1:.6g}" if traj.p1 is not None else traj.kind
    print(
        f"MuJoCo physics check: {cfg.path.name}, {at}, T = {traj.duration:.6f} s, {cfg.dynamics.payload:g} kg payload, "
        f"servo {rate:g} Hz, kp = {kp:.4g} N·m/rad, kd = {kd:.4g} N·m·s/rad"
        + (f" ({args.bandwidth:g} Hz loop)" if args.kp is None and args.kd is None else "")
    )
    print(sim_table(s))
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            from deltaph.plots import MISSING

            raise CliError(MISSING, EXIT_INVALID) from None
    with Outputs(cfg.path, sim_outputs) as out:
        if args.json is not None:
            import json

            out.write(args.json, lambda p: p.write_text(json.dumps(s, indent=2) + "\n"))
        if args.plot is not None and pd_path is not None:
            out.write(args.plot, lambda p: sim.plot_tracking(ff, p))
            out.write(pd_path, lambda p: sim.plot_tracking(pd, p))
    for path in (args.json, args.plot, pd_path):
        if path is not None:
            print(f"wrote {path}")
    return EXIT_OK


def _sub(sub: argparse._SubParsersAction, name: str, help: str, description: str, epilog: str | None = None) -> argparse.ArgumentParser:
    """A subcommand whose description is wrapped here and whose epilog (examples) is kept as written."""
    return sub.add_parser(
        name, help=help, description=textwrap.fill(description, 100), epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter
    )


def build_parser() -> argparse.ArgumentParser:
    """The ``deltaph`` command's parser (the docs' CLI reference is generated from it)."""
    ap = argparse.ArgumentParser(
        prog="deltaph",
        description="Pick-and-place trajectories for Delta robots (PH-curve door paths).",
        epilog="Exit codes: 0 ok, 2 invalid input, 3 infeasible (limits). `deltaph COMMAND --help` describes each command.",
    )
    ap.add_argument("--version", action="version", version=f"deltaph {_core.__version__}", help="print the version and exit")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND", help="one of the commands below")
    d = _sub(
        sub,
        "demo",
        "the paper's Case 1 and Case 2 cells: optimise, print, write CSV/JSON/plots; the paper vs the time-optimal planner",
        "Plans the paper's cells (deltaph/cells/case1.toml, case1_eq2_mounting.toml, case2.toml): optimises p1 under "
        "their limits, prints the phase table, T_all, F_joint and the joint peaks, and writes <cell>.csv, <cell>.json "
        "and <cell>.png (with matplotlib) into --out. Then puts the paper's optimum side by side with the time-optimal "
        f"planner without and with a joint jerk limit of {DEMO_JERK:g} rad/s³ (cycle time, picks per minute, peak joint jerk) "
        "and writes <cell>_planners.png: the path speed along the path and the joint jerk against time.",
    )
    d.add_argument("--out", default="deltaph-demo", metavar="DIR", help="output folder, created if missing (default ./deltaph-demo)")
    d.set_defaults(func=cmd_demo)
    i = _sub(
        sub,
        "init",
        "write a commented template config to start a new cell from",
        "Writes a TOML cell file with every table and key explained (unit, default): the paper's Case 1 cell, which "
        "`deltaph check` passes. Edit it, then run `deltaph check PATH` and `deltaph plan PATH`.",
    )
    i.add_argument("path", nargs="?", default="deltaph.toml", metavar="PATH", help="the file to write (default ./deltaph.toml)")
    i.add_argument("--force", action="store_true", help="overwrite PATH if it exists")
    i.set_defaults(func=cmd_init)
    p = _sub(
        sub,
        "plan",
        "plan the cell of a TOML config; print it, optionally write CSV/JSON/plot",
        "Plans the cell: optimises p1 when it is 'auto' (config [optimize] p1 or --p1), prints the phases, T_all, F_joint "
        "and joint peaks, and writes the requested files. A plan that breaks [limits] is refused (exit 3, nothing written) "
        "unless --allow-violations is given.",
        epilog="example:\n  deltaph plan examples/case1.toml --csv out/case1.csv --json out/case1.json --rate 2000",
    )
    p.add_argument("config", metavar="CONFIG", help=CONFIG_HELP)
    p.add_argument(
        "--p1",
        default=None,
        metavar="auto|VALUE",
        help="'auto' (optimise under [limits]) or a value in [0, 1e6]; default optimize.p1 of the config",
    )
    p.add_argument(
        "--rate", type=float, default=None, metavar="HZ", help="controller rate in Hz, in (0, 1e6] (default optimize.rate_hz, 1000)"
    )
    p.add_argument(
        "--csv",
        type=Path,
        default=None,
        metavar="OUT.csv",
        help="write the setpoints at the rate: t, x y z, v, a, then θ, θ̇, θ̈ per joint (and τ with [dynamics]); SI units",
    )
    p.add_argument(
        "--json", type=Path, default=None, metavar="OUT.json", help="write the plan summary, every limit margin and a ROS JointTrajectory"
    )
    p.add_argument("--plot", type=Path, default=None, metavar="OUT.png", help="plot the Cartesian and joint motion (needs matplotlib)")
    p.add_argument(
        "--allow-violations",
        action="store_true",
        help="write the files even when the plan breaks [limits] (they then say so); without it such a plan exits 3 and writes nothing",
    )
    p.add_argument("--joint-names", default=None, metavar="A,B,C", help="joint names in the JSON's ROS JointTrajectory (default [drive])")
    p.set_defaults(func=cmd_plan)
    c = _sub(
        sub,
        "check",
        "validate a config; report workspace, singularity and limit margins",
        "Loads and validates the config, plans it (optimising when p1 is 'auto'), checks that every tick is reachable, "
        "and prints the singularity measures and every limit's margin, most used first. Exit 0 when the cell is "
        "feasible, 3 when a limit is broken, 2 for invalid input.",
    )
    c.add_argument("config", metavar="CONFIG", help=CONFIG_HELP)
    c.set_defaults(func=cmd_check)
    s = _sub(
        sub,
        "sweep",
        "the paper's Tables I/II for any cell",
        "Plans the cell at each p1 of START:STOP:STEP (p2 = p1) and prints T_all, F_joint and each joint's peak |θ̇| and "
        "|θ̈|; with [limits], marks the rows that break them.",
        epilog="example:\n  deltaph sweep examples/case2.toml --p1 0.1:0.9:0.1",
    )
    s.add_argument("config", metavar="CONFIG", help=CONFIG_HELP)
    s.add_argument(
        "--p1",
        required=True,
        metavar="START:STOP:STEP",
        help=f"the p1 grid, 0 <= START <= STOP <= 1e6, STEP > 0, at most {MAX_SWEEP_ROWS} rows",
    )
    s.set_defaults(func=cmd_sweep)
    pl = _sub(
        sub,
        "payload",
        "cycle time and picks per minute against payload (needs [dynamics] and limits.torque)",
        "Plans the cell at payloads from 0 to --max kg under its limits, torque included, with the paper's optimum and the "
        "time-optimal planner, and prints each one's cycle time and picks per minute (a there-and-back cycle, no dwell) per "
        "payload, or why a payload is infeasible for it.",
    )
    pl.add_argument("config", metavar="CONFIG", help=CONFIG_HELP + "; needs [dynamics] and limits.torque")
    pl.add_argument(
        "--max", type=float, default=None, metavar="KG", help="largest payload in kg (default: the config's payload, at least 1)"
    )
    pl.add_argument(
        "--steps", type=int, default=6, metavar="N", help=f"number of payload steps from 0 to --max, 1 to {MAX_PAYLOAD_STEPS} (default 6)"
    )
    pl.add_argument(
        "--planner",
        choices=("both", "paper", "time-optimal"),
        default="both",
        help="the paper's p1 optimum, the time-optimal planner (jerk-limited with limits.jerk), or both (default)",
    )
    pl.set_defaults(func=cmd_payload)
    cy = _sub(
        sub,
        "cycle",
        "plan the [cycle] of a config: [[cycle.moves]] as one trajectory; picks per minute",
        "Plans every move of [[cycle.moves]] (pick → place, the return to the next pick, dwells) as one trajectory on one "
        "time base, prints its segments and picks per minute, checks [limits] and the [cell] clearance (exit 3 when broken) "
        "and writes the requested files.",
    )
    cy.add_argument("config", metavar="CONFIG", help=CONFIG_HELP + "; needs [cycle] with [[cycle.moves]]")
    cy.add_argument("--rate", type=float, default=None, metavar="HZ", help="controller rate in Hz (default optimize.rate_hz, 1000)")
    cy.add_argument("--csv", type=Path, default=None, metavar="OUT.csv", help="write the joint setpoints of the whole cycle")
    cy.add_argument("--json", type=Path, default=None, metavar="OUT.json", help="write the summary and a ROS JointTrajectory")
    cy.add_argument("--plot", type=Path, default=None, metavar="OUT.png", help="plot the cycle (needs matplotlib)")
    cy.add_argument("--joint-names", default=None, metavar="A,B,C", help="joint names in the ROS JointTrajectory (default [drive])")
    cy.set_defaults(func=cmd_cycle)
    cm = _sub(
        sub,
        "compare",
        "the paper's Section 4.3: the two methods of its ref. [4] against the door path",
        "Rebuilds the paper's Section 4.3 scenario (pick (-140, 0, -780) mm, place (140, 0, -780) mm, a 40 mm partition) "
        "and prints each method's cycle time and minimum clearance; exit 0 when the door path clears, 3 when it collides.",
    )
    cm.add_argument("--plot", type=Path, default=None, metavar="DIR", help="write Figs. 14-16 and the 3-D view cell_3d.html into DIR")
    cm.set_defaults(func=cmd_compare)
    view_cli.add_parser(sub)
    mp = _sub(
        sub,
        "map",
        "cycle-time map: every pick of a grid against every place of a grid (.npz/.csv, PNG)",
        "Plans every pick of the --picks grid against every place of the --places grid with the cell's robot, task "
        "parameters and limits (in Rust, on every core) and reports the feasible fraction and picks per minute; writes the "
        "map and a heatmap over the workspace with its reachable outline.",
        epilog="example:\n  deltaph map examples/case1.toml --picks=-0.15:-0.05:5,0,-0.78 --places=0.05:0.15:5,0,-0.78 --plot map.png",
    )
    mp.add_argument("config", metavar="CONFIG", help=CONFIG_HELP)
    mp.add_argument(
        "--picks",
        required=True,
        metavar="X,Y,Z",
        help="pick grid, each axis V or START:STOP:COUNT (m, finite; COUNT an integer >= 1); --picks=-0.2:... for a leading '-'",
    )
    mp.add_argument(
        "--places",
        required=True,
        metavar="X,Y,Z",
        help=f"place grid, each axis V or START:STOP:COUNT (m); at most {MAX_MAP_MOVES:.0e} moves (picks × places) in all",
    )
    mp.add_argument(
        "--method",
        choices=("paper", "optimize", "time-optimal"),
        default="paper",
        help="planner: the paper's plan at the config's p1 (default), p1 optimised per move, or the time-optimal planner",
    )
    mp.add_argument("--out", type=Path, default=None, metavar="MAP.npz|MAP.csv", help="write the map")
    mp.add_argument("--plot", type=Path, default=None, metavar="MAP.png", help="write the heatmap (needs matplotlib)")
    mp.set_defaults(func=cmd_map)
    sm = _sub(
        sub,
        "sim",
        "physics check on MuJoCo: play the plan with feed-forward + PD and with PD only (needs [dynamics], mujoco)",
        "Plans the cell as `deltaph plan` does, builds a MuJoCo rigid-body model of the robot from [robot] and [dynamics] "
        "(real upper arms and forearm rods, nothing lumped), plays the plan on it at the servo rate with the lumped model's "
        "torques as feed-forward plus joint PD, and again with PD only at the same gains, and prints the TCP and joint "
        "tracking errors of both, their ratio, and how well the lumped model's torques match the simulator's inverse "
        "dynamics (RMS and peak error as a share of the peak torque). Default gains: a critically damped joint loop at "
        "--bandwidth on the lumped arm inertia.",
        epilog="example:\n  deltaph sim examples/autonox_rl5.toml --plot out/autonox_sim.png --json out/autonox_sim.json",
    )
    sm.add_argument("config", metavar="CONFIG", help=CONFIG_HELP + "; needs [dynamics]")
    sm.add_argument(
        "--p1", default=None, metavar="auto|VALUE", help="as for `deltaph plan`: 'auto' or a value; default optimize.p1 of the config"
    )
    sm.add_argument("--rate", type=float, default=None, metavar="HZ", help="servo rate in Hz, in (0, 1e6] (default optimize.rate_hz, 1000)")
    sm.add_argument("--kp", type=float, default=None, metavar="N·m/rad", help="joint PD stiffness (default from --bandwidth)")
    sm.add_argument("--kd", type=float, default=None, metavar="N·m·s/rad", help="joint PD damping (default from --bandwidth)")
    sm.add_argument(
        "--bandwidth",
        type=float,
        default=SIM_BANDWIDTH_HZ,
        metavar="HZ",
        help=f"bandwidth of the default gains: kp = I·ω², kd = 2·I·ω, ω = 2π·HZ, I the lumped arm inertia (default {SIM_BANDWIDTH_HZ:g})",
    )
    sm.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="OUT.png",
        help="plot planned against simulated (TCP and joint errors, torques) with feed-forward; PD only goes to OUT_pd.png",
    )
    sm.add_argument("--json", type=Path, default=None, metavar="OUT.json", help="write the figures of the table (SI units)")
    sm.set_defaults(func=cmd_sim)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command in ("plan", "cycle", "sim") and args.rate is not None and not (np.isfinite(args.rate) and 0 < args.rate <= 1e6):
        print(f"deltaph: error: --rate must be a number in (0, 1e6] Hz, got {args.rate}", file=sys.stderr)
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
    except MemoryError:
        print("deltaph: error: out of memory: ask for less (a lower --rate, a coarser grid, fewer steps)", file=sys.stderr)
        return EXIT_INVALID
    except RecursionError:
        print("deltaph: error: an input nested too deeply to process", file=sys.stderr)
        return EXIT_INVALID
    except (OSError, ValueError, TypeError, ArithmeticError, LookupError, AttributeError) as e:  # the last line of defence: one line
        print(f"deltaph: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INVALID


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
