"""The ``deltaph view`` subcommand: a config planned as ``deltaph plan`` (or ``deltaph cycle``)
plans it, written as one self-contained, animated 3-D HTML page.

``add_parser(subparsers)`` adds it to the ``deltaph`` parser and ``run(args)`` runs it; the
planning, the error messages and the exit codes are those of :mod:`deltaph.cli`.
"""

from __future__ import annotations

import argparse
import math
import textwrap
from pathlib import Path

from deltaph.view.build import write_comparison_html
from deltaph.view.scene import MAX_FRAMES

__all__ = ["add_parser", "run", "write_comparison_html"]

DESCRIPTION = (
    "Plans the config as `deltaph plan` does (its [cycle] as `deltaph cycle` does, when it has one) and writes one "
    "self-contained HTML page (every script inline: it opens offline, from a file) that shows the robot in 3-D from its "
    "real dimensions and planned joint angles, the [cell] partitions and carried part, the TCP path, pick and place, and "
    "the binding limit of [limits], animated with play/pause and a time slider. Drag to rotate, wheel to zoom."
)


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Adds ``view`` to the ``deltaph`` subcommands and returns its parser."""
    vw = subparsers.add_parser(
        "view",
        help="the cell in 3-D: one self-contained, animated HTML page (robot, partitions, path, binding limit)",
        description=textwrap.fill(DESCRIPTION, 100),
        epilog="examples:\n  deltaph view examples/cycle_two_picks.toml -o cell.html\n  deltaph view examples/case2.toml -o case2.html",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    vw.add_argument("config", metavar="CONFIG", help="a cell config (TOML: [robot], [task], optional [limits], [cell], [cycle])")
    vw.add_argument("-o", "--output", type=Path, default=None, metavar="OUT.html", help="the page to write (default CONFIG with .html)")
    vw.add_argument("--p1", default=None, metavar="auto|VALUE", help="as for `deltaph plan`; default optimize.p1 of the config")
    which = vw.add_mutually_exclusive_group()
    which.add_argument("--move", action="store_true", help="show the [task] move even when the config has a [cycle]")
    which.add_argument("--cycle", action="store_true", help="show the [cycle] (the default when the config has one)")
    vw.add_argument("--rate", type=float, default=None, metavar="HZ", help="controller rate for the margins (default optimize.rate_hz)")
    vw.add_argument(
        "--frames", type=int, default=MAX_FRAMES, metavar="N", help=f"most animation frames, 1 to {MAX_FRAMES} (default {MAX_FRAMES})"
    )
    vw.set_defaults(func=run)
    return vw


def run(args: argparse.Namespace) -> int:
    """Runs ``deltaph view``: plans, builds the scene, writes the page; returns the exit code."""
    from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
    from deltaph.cli.outputs import Outputs
    from deltaph.view.build import scene_of_config, write_html

    if args.rate is not None and not (math.isfinite(args.rate) and 0 < args.rate <= 1e6):
        raise CliError(f"--rate must be a number in (0, 1e6] Hz, got {args.rate}", EXIT_INVALID)
    if not 1 <= args.frames <= MAX_FRAMES:
        raise CliError(f"--frames must be an integer in [1, {MAX_FRAMES}], got {args.frames}", EXIT_INVALID)
    out = args.output if args.output is not None else Path(args.config).with_suffix(".html")
    if args.p1 is not None and args.cycle:
        raise CliError("--p1 applies to the [task] move; a cycle plans p1 per move: drop --p1 or pass --move", EXIT_INVALID)
    with Outputs(args.config, [("--output", out)]) as files:
        cycle = True if args.cycle else (False if args.move or args.p1 is not None else None)
        scene = scene_of_config(args.config, p1=args.p1, cycle=cycle, rate_hz=args.rate, max_frames=args.frames)
        files.write(out, lambda p: write_html(scene, p))
    size = out.stat().st_size if out.exists() else 0
    print(scene.title)
    for line in scene.info + scene.warnings:
        print(f"  {line}")
    print(f"wrote {out} ({size / 1024:.0f} kB, {len(scene.frame_times())} frames)")
    return EXIT_OK
