"""Conveyor tracking: the job time and picks per minute of one robot on a moving belt against the
same pick points with the belt stopped, and the planning time of one interception against one
``plan_time_optimal`` move.

    python benches/conveyor.py [--quick]

The robot is the paper's, with joint limits 8 rad/s, 300 rad/s², 8000 rad/s³; parts are seen
at x = -0.30 m (y = -0.05, 0, 0.05) on a belt along +x (toward the place at (0.15, -0.03, -0.78));
the robot starts at rest over the place. For each belt speed:

- ``job``: the time from the start to the release (``end_time - start_time``) of the earliest
  interception, against the same job with the belt stopped and the part at the same pick point
  (``ratio``; the target is at most 1.10 at 0.3 m/s);
- ``ppm``: picks per minute of ``plan_intercept_sequence`` on 16 parts arriving every 0.25 s
  (faster than the robot can take them, so it never waits: its own rate), and how many it missed;
- ``plan``: the median wall time of ``plan_intercept`` against the median of one
  ``plan_time_optimal`` of its approach move (start to the pick point), both measured here.
"""

from __future__ import annotations

import argparse
import statistics
import time

import deltaph

ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
PLACE = (0.15, -0.03, -0.78)
DOOR = {"clearance_z": -0.75, "transition": 0.02}
GRIP = 0.05


def belt(speed: float) -> deltaph.Conveyor:
    return deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=speed)


def timed(f, repeat: int):  # type: ignore[no-untyped-def]
    walls, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        walls.append(time.perf_counter() - t)
    return out, statistics.median(walls)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one pick point, one repetition, 6 parts")
    args = ap.parse_args()
    ys = [0.0] if args.quick else [-0.05, 0.0, 0.05]
    repeat = 1 if args.quick else 3
    n_parts = 6 if args.quick else 16
    speeds = [0.1, 0.3] if args.quick else [0.1, 0.2, 0.3, 0.5]
    print(
        "| belt (m/s) | job (s) | stopped, same pick (s) | ratio | picks/min | stopped picks/min | missed "
        "| plan_intercept (ms) | plan_time_optimal (ms) | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for v in speeds:
        jobs, stops, walls, pto_walls = [], [], [], []
        for y in ys:
            part = deltaph.Part(position=(-0.30, y, -0.80), time=0.0, conveyor=belt(v))
            job, wall = timed(lambda part=part: deltaph.plan_intercept(ROBOT, part, place=PLACE, limits=LIMITS, grip=GRIP, **DOOR), repeat)
            still = deltaph.Part(position=job.pick_point, conveyor=belt(0.0))
            stop = deltaph.plan_intercept(ROBOT, still, place=PLACE, limits=LIMITS, grip=GRIP, **DOOR)
            task = deltaph.PickPlace(pick=PLACE, place=job.pick_point, vertical_accel=15.0, horizontal_accel=30.0, **DOOR)
            _, pto = timed(lambda task=task: deltaph.plan_time_optimal(task, ROBOT, LIMITS), repeat)
            jobs.append(job.end_time - job.start_time)
            stops.append(stop.end_time - stop.start_time)
            walls.append(wall)
            pto_walls.append(pto)
        parts = [deltaph.Part(position=(-0.30, ys[i % len(ys)], -0.80), time=0.25 * i, conveyor=belt(v)) for i in range(n_parts)]
        seq = deltaph.plan_intercept_sequence(ROBOT, parts, place=PLACE, limits=LIMITS, grip=GRIP, **DOOR)
        still_parts = [deltaph.Part(position=p.pick_point, conveyor=belt(0.0)) for p in seq.picks]
        seq0 = deltaph.plan_intercept_sequence(ROBOT, still_parts, place=PLACE, limits=LIMITS, grip=GRIP, **DOOR)
        job, stop = statistics.mean(jobs), statistics.mean(stops)
        w, p = statistics.median(walls), statistics.median(pto_walls)
        print(
            f"| {v:.1f} | {job:.4f} | {stop:.4f} | {job / stop:.3f} | {seq.picks_per_minute:.1f} | "
            f"{seq0.picks_per_minute:.1f} | {len(seq.missed)} of {n_parts} | {1e3 * w:.0f} | {1e3 * p:.0f} | {w / p:.2f} |"
        )


if __name__ == "__main__":
    main()
