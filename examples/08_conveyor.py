"""Picking from a moving belt: intercept a part, follow it through the grip, place it, stream the
job; then three parts in a row (`deltaph line examples/line.toml` runs a line of two stations).

    python examples/08_conveyor.py
"""

import deltaph
import numpy as np

robot = deltaph.DeltaRobot.paper()
limits = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=0.3)  # m/s along +x
part = deltaph.Part(position=(-0.30, 0.02, -0.80), time=0.0, conveyor=belt)  # where and when the camera saw it
place = (0.15, -0.03, -0.78)

job = deltaph.plan_intercept(robot, part, place=place, limits=limits, clearance_z=-0.75, transition=0.02, grip=0.05)
print(f"pick at t = {job.pick_time:.3f} s at {np.round(job.pick_point, 4)}, placed at t = {job.place_time:.3f} s")
print(f"binding: {job.binding.describe()}")

# Over the grip the tool moves with the part (the trajectory's t = 0 is job.start_time).
ts = np.linspace(job.pick_time, job.pick_time + 0.05, 11)
p, v, _ = job.trajectory.sample(ts - job.start_time)
gap = max(np.linalg.norm(p[k] - np.array(part.at(t))) for k, t in enumerate(ts))
print(f"largest gap between tool and part over the grip: {gap:.2e} m")

# Stream it at 1 kHz like any plan.
stream = job.trajectory.stream(robot, 1e-3)
out = np.empty(10)  # t, then theta, omega, alpha of the three joints
ticks = 0
while stream.next_into(out):
    ticks += 1
print(f"streamed {ticks} ticks")

# Three parts in a row, 0.4 s apart: each job starts where the last one ended.
parts = [deltaph.Part(position=(-0.30, y, -0.80), time=0.4 * i, conveyor=belt) for i, y in enumerate((0.02, -0.03, 0.0))]
seq = deltaph.plan_intercept_sequence(robot, parts, place=place, limits=limits, clearance_z=-0.75, transition=0.02)
print(f"{len(seq.picks)} picked, {len(seq.missed)} missed, {seq.picks_per_minute:.1f} picks per minute")
