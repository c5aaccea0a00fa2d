"""Sizing a line: how many stations keep the misses under 0.5 % at a given arrival rate and belt
speed, and what a simulated minute costs.

    python benches/line_sizing.py [--duration S] [--rates R,R] [--speeds V,V] [--stations N] [--spacing D] [--method M] [--nodes N]

Stations are the paper's robot (joint limits 8 rad/s, 300 rad/s², 8000 rad/s³) every 1.0 m along
a belt in +x (``--spacing``; the robot's footprint is 0.95 m across), each placing at (origin +
0.15, -0.12, -0.78); parts are seen at x = -0.6 m with ±0.08 m lateral spread at Poisson times
(seed 5), strategy "first-come", stations avoiding each other (``avoid_collisions``). Under
first-come a station's choices do not depend on the stations downstream of it as long as no
station refuses a part for clearance (the "refused" column: when it is 0, every job of the N-station
line was accepted, and each shorter line makes the same ones), so one simulation with N stations
gives the misses of every line of 1..N stations: the parts that none of the first n picked. The
table gives the fewest stations with misses under 0.5 % of the parts (">N" when N do not suffice)
and, for that line, the misses, the parts refused for clearance and the closest two stations
came (lower bound; "inf" when no two can meet); where a part was refused, the fewest stations and
their misses are from the shorter lines simulated on their own; the cost is the wall time of the N-station simulation
per simulated minute and per station-minute. ``--nodes N`` plans every move on the time-optimal
planner's grid of N nodes instead of its default. ``--method paper`` times each move with the paper's
laws (p1 0.5, 100 and 200 m/s²) slowed to the limits instead. With a short ``--duration`` few parts arrive: a line
with no miss among 30 parts is not yet shown to miss under 0.5 %; the part count is in the table.
"""

from __future__ import annotations

import argparse
import time

import deltaph

ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def alone_sizing(
    belt: deltaph.Conveyor, stations: list[deltaph.Station], parts: list[deltaph.Part], duration: float, guess: int, missed_all: int
) -> tuple[int | None, int]:
    """The fewest of the first k stations that miss under 0.5 % simulated on their own, from
    ``guess`` (None when all of them miss more), and their misses; ``missed_all`` is what the
    whole line missed (not simulated again)."""
    alone: dict[int, int] = {len(stations): missed_all}
    total = max(1, len(parts))

    def missed(k: int) -> int:
        if k not in alone:
            alone[k] = deltaph.Line(infeed=belt, stations=stations[:k]).simulate(parts, duration=duration).missed
        return alone[k]

    n = len(stations)
    k = guess
    while k <= n and missed(k) / total >= 0.005:
        k += 1
    while 1 < k <= n and missed(k - 1) / total < 0.005:
        k -= 1
    return (k, missed(k)) if k <= n else (None, missed(n))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="simulated seconds per point (default 20)")
    ap.add_argument("--rates", type=floats, default=[100.0, 200.0, 300.0, 400.0], help="parts a minute")
    ap.add_argument("--speeds", type=floats, default=[0.1, 0.3, 0.5], help="belt speeds (m/s)")
    ap.add_argument("--stations", type=int, default=4, help="most stations (default 4)")
    ap.add_argument("--spacing", type=float, default=1.0, help="m between stations (default 1.0)")
    ap.add_argument("--method", choices=["time-optimal", "paper"], default="time-optimal", help="each move's planner")
    ap.add_argument("--nodes", type=int, default=None, help="the time-optimal planner's grid (default: its own, 300)")
    args = ap.parse_args()
    n = args.stations
    paper = {"p1": 0.5, "vertical_accel": 100.0, "horizontal_accel": 200.0} if args.method == "paper" else {}
    head = f"| belt (m/s) | parts/min | parts | stations for < 0.5 % | missed then | misses with 1..{n} "
    print(head + "| refused | closest (mm) | wall s / simulated min | s / station-min |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for v in args.speeds:
        belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=v)
        stations = [
            deltaph.Station(
                robot=ROBOT,
                origin=(args.spacing * i, 0.0, 0.0),
                limits=LIMITS,
                place=(args.spacing * i + 0.15, -0.12, -0.78),
                clearance_z=-0.75,
                transition=0.02,
                method=args.method,
                nodes=args.nodes,
                **paper,
            )
            for i in range(n)
        ]
        line = deltaph.Line(infeed=belt, stations=stations)
        for r in args.rates:
            parts = deltaph.arrivals(
                rate_per_min=r, start=(-0.6, 0.0, -0.8), lateral=(-0.08, 0.08), duration=args.duration, conveyor=belt, seed=5
            )
            t = time.perf_counter()
            res = line.simulate(parts, duration=args.duration)
            wall = time.perf_counter() - t
            misses = [sum(1 for p in res.parts if p.picked_by is None or p.picked_by >= k) for k in range(1, n + 1)]
            total = max(1, len(res.parts))
            need = next((k for k in range(1, n + 1) if misses[k - 1] / total < 0.005), None)
            per_min = wall / (args.duration / 60.0)
            refused = sum(1 for p in res.parts if p.refused_by)
            closest = min((c.lower_bound for c in res.clearances), default=float("inf"))
            then = misses[need - 1] if need else misses[-1]
            if refused:
                # A refusal can change the upstream stations' choices: the shorter lines on their own.
                need, then = alone_sizing(belt, stations, parts, args.duration, need or n, res.missed)
            print(
                f"| {v:.1f} | {r:.0f} | {len(res.parts)} | {need if need else f'>{n}'} | "
                f"{then} | {', '.join(map(str, misses))} | {refused} | {1e3 * closest:.0f} | "
                f"{per_min:.1f} | {per_min / n:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
