"""The ``deltaph`` command's parser: every subcommand, its help, its options and the function that
runs it (the docs' CLI reference is generated from :func:`build_parser`)."""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path

from deltaph import _core
from deltaph.cli.check import cmd_check
from deltaph.cli.common import CONFIG_HELP
from deltaph.cli.compare import cmd_compare
from deltaph.cli.cycle import cmd_cycle
from deltaph.cli.demo import DEMO_JERK, cmd_demo
from deltaph.cli.init import cmd_init
from deltaph.cli.intercept import cmd_intercept
from deltaph.cli.line import cmd_line
from deltaph.cli.map import MAX_MAP_MOVES, cmd_map
from deltaph.cli.payload import MAX_PAYLOAD_STEPS, cmd_payload
from deltaph.cli.plan import cmd_plan
from deltaph.cli.sim import cmd_sim
from deltaph.cli.sweep import MAX_SWEEP_ROWS, cmd_sweep
from deltaph.dynamics import PD_BANDWIDTH_HZ
from deltaph.view import cli as view_cli


def _sub(sub: argparse._SubParsersAction, name: str, help: str, description: str, epilog: str | None = None) -> argparse.ArgumentParser:
    """A subcommand whose description is wrapped here and whose epilog (examples) is kept as written."""
    return sub.add_parser(
        name, help=help, description=textwrap.fill(description, 100), epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter
    )


def _floats(text: str) -> list[float]:
    """A comma-separated list of finite numbers (an argparse type)."""
    import math

    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers separated by commas, got {text!r}")
    return values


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
        "Plans the paper's cells (deltaph/paper/cells/case1.toml, case1_eq2_mounting.toml, case2.toml): optimises p1 under "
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
        "and prints the singularity measures and every limit's margin, most used first; with a [cycle], plans it and "
        "checks its limits and clearance too. Exit 0 when the cell is feasible, 3 when a limit is broken or a partition "
        "is hit, 2 for invalid input.",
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
    ic = _sub(
        sub,
        "intercept",
        "plan the picks of the [conveyor] parts on their moving belt, each carried to the [task] place",
        "Picks every part of [conveyor] (its [[conveyor.parts]] or detections CSV) in order with plan_intercept: the tool "
        "meets each part on the belt, follows it for the grip and carries it to the [task] place; parts that leave the "
        "reachable pick window first are reported as missed. Prints the picks and picks per minute, checks [limits] on the "
        "whole run (exit 3 when broken, nothing written) and writes the requested files.",
    )
    ic.add_argument("config", metavar="CONFIG", help=CONFIG_HELP + "; needs [conveyor] with parts and [limits]")
    ic.add_argument("--rate", type=float, default=None, metavar="HZ", help="controller rate in Hz (default optimize.rate_hz, 1000)")
    ic.add_argument("--csv", type=Path, default=None, metavar="OUT.csv", help="write the joint setpoints of the whole run")
    ic.add_argument("--json", type=Path, default=None, metavar="OUT.json", help="write the summary and a ROS JointTrajectory")
    ic.add_argument("--plot", type=Path, default=None, metavar="OUT.png", help="plot the run (needs matplotlib)")
    ic.add_argument("--joint-names", default=None, metavar="A,B,C", help="joint names in the ROS JointTrajectory (default [drive])")
    ic.set_defaults(func=cmd_intercept)
    ln = _sub(
        sub,
        "line",
        "simulate a [line] of stations on the [conveyor] belt: picks/min, utilisation and misses per station",
        "Simulates the stations of [line] (the config's robot, [limits] and [task] door at each origin) picking the parts of "
        "[arrivals] (Poisson arrivals; else the [conveyor] parts) by the [line] strategy, and prints per station its picks "
        "per minute, utilisation and worst limit use, and every miss with its reason. --speeds and --rates sweep belt speed "
        "and arrival rate instead (the misses per point; --plot draws them).",
    )
    ln.add_argument("config", metavar="CONFIG", help=CONFIG_HELP + "; needs [conveyor], [line] and [limits]")
    ln.add_argument("--gantt", type=Path, default=None, metavar="OUT.png", help="write a Gantt chart of the stations (needs matplotlib)")
    ln.add_argument("--view", type=Path, default=None, metavar="OUT.html", help="write the animated 3-D view of the line")
    ln.add_argument("--speeds", type=_floats, default=None, metavar="V,V,...", help="sweep these belt speeds (m/s)")
    ln.add_argument("--rates", type=_floats, default=None, metavar="R,R,...", help="sweep these arrival rates (parts a minute)")
    ln.add_argument("--plot", type=Path, default=None, metavar="OUT.png", help="with a sweep: plot the misses against belt speed")
    ln.set_defaults(func=cmd_line)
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
        default=None,
        help="planner: the paper's plan at a fixed p1, p1 optimised per move (the paper planner), or the time-optimal planner; "
        'default the config\'s [optimize]: "time-optimal" for method "time-optimal", else "optimize" for p1 "auto", else "paper" at its p1',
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
        default=PD_BANDWIDTH_HZ,
        metavar="HZ",
        help=f"bandwidth of the default gains: kp = I·ω², kd = 2·I·ω, ω = 2π·HZ, I the lumped arm inertia (default {PD_BANDWIDTH_HZ:g})",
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
