"""A packaging line: two stations on one belt, Poisson arrivals, who picks what, what is missed, and
how close the stations' arms come to each other (`deltaph line examples/line.toml` from a config).

    python examples/09_line.py
"""

import deltaph

robot = deltaph.DeltaRobot.paper()
limits = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=0.3)
# 1 m apart: the robot is 0.95 m across at its elbows, so neighbours' arms do not interleave.
stations = [
    deltaph.Station(
        robot=robot, origin=(1.0 * i, 0.0, 0.0), limits=limits, place=(1.0 * i + 0.15, -0.12, -0.78), clearance_z=-0.75, transition=0.02
    )
    for i in range(2)
]
line = deltaph.Line(infeed=belt, stations=stations, strategy="first-come", link_clearance=0.05)
parts = deltaph.arrivals(rate_per_min=180.0, start=(-0.6, 0.0, -0.80), lateral=(-0.08, 0.08), duration=10.0, conveyor=belt, seed=5)
res = line.simulate(parts, duration=10.0)

for k, s in enumerate(res.stations):
    print(
        f"station {k}: {len(s.jobs)} picks, {s.picks_per_minute:.1f}/min, busy {100 * s.utilisation:.0f} %, worst limit {s.worst_use:.6f}"
    )
print(f"{len(res.parts)} parts, {res.missed} missed ({100 * res.miss_rate:.1f} %)")
for r in res.parts:
    if r.picked_by is None:
        print(f"  part {r.index} missed: {r.reason}")
for c in res.clearances:
    print(f"stations {c.stations}: links at least {1e3 * c.lower_bound:.1f} mm apart ({'clear' if c.clear else 'COLLISION'})")
if not res.clearances:
    print("the stations never came near each other")
