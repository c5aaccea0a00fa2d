"""What the commands share: the exit codes, ``CliError`` (a message and its exit code), the help
of the CONFIG argument, and the steps several commands take on a config (plan it as ``--p1`` says,
its drive convention, its ``[cell]`` clearance)."""

from __future__ import annotations

from deltaph import _core
from deltaph._core import CollisionError, DeltaphError, Trajectory, plan
from deltaph.io.config import Config
from deltaph.io.drive import DriveConvention, drive_arg
from deltaph.optimize import OptimizeOptions, OptimizeResult, TimeOptimalResult, optimize_p1, plan_time_optimal

EXIT_OK, EXIT_INTERNAL, EXIT_INVALID, EXIT_INFEASIBLE = 0, 1, 2, 3

CONFIG_HELP = "the cell's TOML file ([robot], [task], optional [limits], [optimize], [dynamics]); `deltaph init` writes a template"


class CliError(Exception):
    """An error with its exit code, printed as one line."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def planned(cfg: Config, p1_override: str | None) -> tuple[Trajectory, OptimizeResult | TimeOptimalResult | None]:
    """The trajectory of a config: optimised when p1 is "auto" (config or ``--p1``), else planned at
    the given p1; with the optimiser's result when there is one."""
    spec = p1_override if p1_override is not None else cfg.optimize.p1
    if spec == "auto":
        if cfg.limits is None:
            raise CliError(
                f"{cfg.path}: --p1 auto needs a [limits] table (position, velocity, acceleration); add one or pass --p1 VALUE", EXIT_INVALID
            )
        if cfg.optimize.method == "time-optimal":
            opt = plan_time_optimal(cfg.task, cfg.robot, cfg.limits, cfg.tcp, cfg.dynamics, nodes=cfg.optimize.nodes)
            return opt.trajectory, opt
        res = optimize_p1(cfg.task, cfg.robot, cfg.limits, options=cfg.optimize, dynamics=cfg.dynamics)
        return res.trajectory, res
    try:
        p1 = float(spec)
        OptimizeOptions(p1=p1)
    except (ValueError, DeltaphError) as e:
        raise CliError(f"--p1 must be 'auto' or a number in [0, {_core.MAX_P1:g}], got {spec!r} ({e})", EXIT_INVALID) from None
    p2 = cfg.optimize.p2 if p1_override is None else None
    return plan(cfg.task, p1, p2, robot=cfg.robot), None


def drive_of(cfg: Config, joint_names: str | None) -> DriveConvention | None:
    """The config's [drive] with ``--joint-names a,b,c`` over its names (None: deltaph's own)."""
    if joint_names is None:
        return cfg.drive
    return drive_arg(cfg.drive, [n.strip() for n in joint_names.split(",")])


def clearance(cfg: Config, traj: Trajectory, rate: float, label: str = "") -> None:
    """With a [cell], checks the swept part against its partitions: prints the minimum clearance
    (after ``label``), or raises CliError (exit 3) naming the partition, the time and the depth."""
    if cfg.cell is None:
        return
    try:
        r = cfg.cell.check(traj, rate)
    except CollisionError as e:
        raise CliError(f"collision: {e}", EXIT_INFEASIBLE) from None
    c = r.closest
    where = "" if c is None else f" (partition {c.partition + 1}, at t = {c.time:.4f} s)"
    print(f"{label}clearance: the carried part clears every partition of [cell] by >= {r.min_distance * 1e3:.3f} mm{where}")
