"""``deltaph compare``: the paper's Section 4.3, the two methods of its ref. [4] against the door
path (exit 0 when the door path clears the partition, 3 when it collides)."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from deltaph._core import Cell, DeltaRobot
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.outputs import Outputs
from deltaph.paper.section_4_3 import MethodResult


def cmd_compare(args: argparse.Namespace) -> int:
    from deltaph.paper import compare_section_4_3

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
        robot = DeltaRobot.paper()
        cells = {key: m for key, m in (("ph_corners", r.ph_corners), ("superposition", r.superposition), ("door_path", r.door_path))}
        figures = [out / "section_4_3.png", *(out / f"cell_3d_{key}.png" for key in cells)]
        with Outputs(None, [("--plot", f) for f in figures]) as files:
            files.write(figures[0], lambda p: plot_section_4_3(r, p))
            for key, m in cells.items():
                files.write(out / f"cell_3d_{key}.png", functools.partial(_cell_view, m, robot, r.cell))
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


def _cell_view(m: MethodResult, robot: DeltaRobot, cell: Cell, path: Path) -> Path:
    """The 3-D view of one method's motion in the Section 4.3 cell, written to ``path``."""
    from deltaph.plots import plot_cell_3d

    return plot_cell_3d(m.motion, robot, cell, path, title=m.name)
