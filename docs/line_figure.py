"""Draws the pictures of docs/concepts/line.md: a two-station line at 0.3 m/s and 200 parts a
minute (its Gantt chart and its 3-D view in headless Chromium) and a small sweep of belt speed and
arrival rate (the misses).

Run ``python docs/line_figure.py`` (needs an installed deltaph, matplotlib and chromium; a few
minutes: every pick is planned). The PNGs are committed so that building the site needs neither.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import deltaph
from deltaph.plots import plot_line_gantt, plot_line_sweep
from deltaph.study import line_sweep
from deltaph.view.build import write_line_html

IMG = Path(__file__).resolve().parent / "img"
ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)


def line(n: int, speed: float) -> deltaph.Line:
    belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=speed)
    stations = [
        deltaph.Station(
            robot=ROBOT, origin=(1.0 * i, 0.0, 0.0), limits=LIMITS, place=(1.0 * i + 0.15, -0.12, -0.78), clearance_z=-0.75, transition=0.02
        )
        for i in range(n)
    ]
    return deltaph.Line(infeed=belt, stations=stations)


def main() -> int:
    two = line(2, 0.3)
    parts = deltaph.arrivals(rate_per_min=200.0, start=(-0.6, 0.0, -0.8), lateral=(-0.08, 0.08), duration=12.0, conveyor=two.infeed, seed=5)
    res = two.simulate(parts, duration=12.0)
    plot_line_gantt(res, IMG / "line_gantt.png", title="2 stations 1 m apart, 0.3 m/s, 200 parts/min")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is not None:
        with tempfile.TemporaryDirectory() as tmp:
            page = write_line_html(two, res, Path(tmp) / "line.html")
            cmd = [
                chromium,
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                "--hide-scrollbars",
                f"--screenshot={IMG / 'line_view.png'}",
            ]
            cmd += ["--window-size=1000,720", "--virtual-time-budget=5000", page.as_uri() + "#t=8.0"]
            subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    sweep = line_sweep(
        line(1, 0.3),
        belt_speed=[0.1, 0.3, 0.5],
        rate_per_min=[60.0, 120.0],
        duration=8.0,
        start=(-0.6, 0.0, -0.8),
        lateral=(-0.08, 0.08),
        seed=5,
    )
    plot_line_sweep(sweep, IMG / "line_sweep.png", title="one station: misses against belt speed")
    print(sweep.missed, sweep.parts)
    return 0


if __name__ == "__main__":
    sys.exit(main())
