"""``deltaph compare``: the paper's Section 4.3, the two methods of its ref. [4] against the door
path (exit 0 when the door path clears the partition, 3 when it collides)."""

from __future__ import annotations

import argparse
from pathlib import Path

from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.outputs import Outputs, need_matplotlib


def cmd_compare(args: argparse.Namespace) -> int:
    from deltaph.paper import compare_section_4_3

    if args.plot is not None:
        need_matplotlib("--plot", args.plot)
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
        from deltaph.view.build import write_comparison_html

        figures = [out / "section_4_3.png", out / "cell_3d.html"]
        with Outputs(None, [("--plot", f) for f in figures]) as files:
            files.write(figures[0], lambda p: plot_section_4_3(r, p))
            files.write(figures[1], lambda p: write_comparison_html(r, p))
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
