"""Makes docs/img/conveyor.png: a tracked pick on a belt at 0.3 m/s (``python docs/conveyor_figure.py``)."""

from __future__ import annotations

from pathlib import Path

import deltaph
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

robot = deltaph.DeltaRobot.paper()
limits = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
belt = deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=0.3)
part = deltaph.Part(position=(-0.30, 0.0, -0.80), time=0.0, conveyor=belt)
job = deltaph.plan_intercept(robot, part, place=(0.15, 0.0, -0.78), limits=limits, clearance_z=-0.75, transition=0.02, grip=0.05)
t = np.linspace(0.0, job.trajectory.duration, 2000)
p, v, _ = job.trajectory.sample(t)
tc = t + job.start_time
part_x = np.array([part.at(x)[0] for x in tc])

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
ax1.plot(tc, p[:, 0], label="tool x")
ax1.plot(tc, part_x, "--", label="part x (on the belt)")
ax1.axvspan(job.pick_time, job.pick_time + 0.05, color="tab:green", alpha=0.2, label="grip: tool follows the part")
ax1.set_xlabel("time (s)")
ax1.set_ylabel("x (m)")
ax1.set_title("The tool meets the part and follows it")
ax1.legend(loc="lower right", fontsize=8)
# Side view near the pick: the world path, and the same path seen from the part.
near = (tc > job.pick_time - 0.12) & (tc < job.pick_time + 0.17)
ax2.plot(p[near, 0], p[near, 2], label="world frame")
ax2.plot(p[near, 0] - (part_x[near] - job.pick_point[0]), p[near, 2], label="seen from the part")
ax2.axhline(job.pick_point[2] + 0.005, color="grey", lw=0.8, ls=":", label="5 mm: vertical relative to the part")
ax2.plot([job.pick_point[0]], [job.pick_point[2]], "k.", ms=8, label="pick point")
ax2.set_xlabel("x (m)")
ax2.set_ylabel("z (m)")
ax2.set_title("Descent and lift, 0.12 s around the pick")
ax2.legend(loc="center right", fontsize=8)
fig.suptitle(f"plan_intercept on a belt at 0.3 m/s: pick at t = {job.pick_time:.3f} s, job {job.end_time:.3f} s")
fig.tight_layout()
out = Path(__file__).parent / "img" / "conveyor.png"
fig.savefig(out, dpi=110)
print(out)
