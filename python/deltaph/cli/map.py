"""``deltaph map``: the cycle-time map of every pick of a grid against every place of a grid."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from tqdm import tqdm  # type: ignore[import-untyped]

from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.outputs import Outputs, check_outputs
from deltaph.io.config import Config, load_config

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


def map_method(cfg: Config) -> str:
    """The map planner a config's [optimize] asks for: "time-optimal" for method "time-optimal",
    else "optimize" (p1 optimised per move) for p1 "auto", else "paper" at its p1 (and "paper" at
    p1 = 0.5 without [limits], which the other two need)."""
    if cfg.limits is None:
        return "paper"
    if cfg.optimize.method == "time-optimal":
        return "time-optimal"
    return "optimize" if cfg.optimize.p1 == "auto" else "paper"


def cmd_map(args: argparse.Namespace) -> int:
    from deltaph.study import cycle_time_map

    named = [("--out", args.out), ("--plot", args.plot)]
    check_outputs(args.config, named)
    if args.out is not None and args.out.suffix not in (".npz", ".csv"):
        raise CliError(f"--out {args.out}: the map is written as .npz or .csv, got the suffix {args.out.suffix!r}", EXIT_INVALID)
    picks, places = grid_points(args.picks, "picks"), grid_points(args.places, "places")
    if len(picks) * len(places) > MAX_MAP_MOVES:
        raise CliError(
            f"--picks and --places: {len(picks)} × {len(places)} = {len(picks) * len(places)} moves; a map takes at most "
            f"{MAX_MAP_MOVES:.0e}: use fewer points per axis",
            EXIT_INVALID,
        )
    cfg = load_config(args.config)
    t = cfg.task
    method = args.method if args.method is not None else map_method(cfg)
    p1 = cfg.optimize.p1 if isinstance(cfg.optimize.p1, (int, float)) else 0.5
    # Progress on stderr, one step per chunk of moves; silent when stderr is not a terminal.
    with tqdm(total=len(picks) * len(places), file=sys.stderr, disable=None, unit="move", desc="map", leave=False) as bar:
        res = cycle_time_map(
            cfg.robot,
            cfg.limits,
            picks,
            places,
            clearance_z=t.clearance_z,
            transition=t.transition,
            method=method,
            dynamics=cfg.dynamics,
            vertical_accel=t.vertical_accel,
            horizontal_accel=t.horizontal_accel,
            p1=p1,
            bounds=cfg.optimize.bounds,
            rate_hz=cfg.optimize.rate_hz,
            progress=bar.update,
            nodes=cfg.optimize.nodes if method == "time-optimal" else None,
        )
    print(f"{res.shape[0]} × {res.shape[1]} moves ({method}): {100 * res.feasible_fraction:.1f}% feasible")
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
