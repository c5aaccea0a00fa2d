"""A cell with partitions: derive the clearance line, verify the swept part, run the paper's Section 4.3.

Positions are the platform centre's; the TCP is platform + tool_offset; the part box is in the
tool frame. Distances are signed (negative = penetration depth).
"""

import sys
import tempfile
from pathlib import Path

import deltaph

robot = deltaph.DeltaRobot.paper()
cell = deltaph.Cell(
    [
        deltaph.Box(min=(-0.06, -0.10, -0.80), max=(-0.05, 0.10, -0.745)),  # a wall across the move
        deltaph.Box(min=(0.03, -0.20, -0.80), max=(0.05, -0.12, -0.70)),  # a post beside it, off the path
    ],
    part=deltaph.Box(min=(-0.015, -0.015, -0.03), max=(0.015, 0.015, 0.0)),  # 30 mm cube under the TCP
    tool_offset=(0.0, 0.0, -0.02),
    margin=0.005,
)
pick, place = (-0.14, 0.0, -0.78), (0.14, 0.0, -0.78)

line = cell.clearance_line(pick, place)
print(f"clearance_z = {line.clearance_z:.4f} m, set by partition {line.set_by}, crossed {line.crossed}")
task = cell.task(pick, place, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)
traj = deltaph.plan(task, p1=0.5, robot=robot)
report = cell.check(traj)  # raises CollisionError if any partition is cleared by less than the margin
for c in report.partitions:
    print(f"partition {c.partition}: {1e3 * c.distance:.2f} mm at t = {c.time:.4f} s")

# The same move 3 cm lower collides, and says where.
low = deltaph.PickPlace(**{**task.to_dict(), "clearance_z": task.clearance_z - 0.03})
try:
    cell.check(deltaph.plan(low))
except deltaph.CollisionError as e:
    print("lowered:", str(e)[:120], "...")

result = deltaph.paper.compare_section_4_3()
print(result.table())

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="deltaph-"))
out.mkdir(parents=True, exist_ok=True)
try:
    from deltaph import plots

    plots.plot_section_4_3(result, out / "section_4_3.png")
    plots.plot_cell_3d(traj, robot, cell, out / "cell_3d.png")
    plots.plot_cell_xy(traj, cell, out / "cell_xy.png")
    print(f"plots in {out}")
except ModuleNotFoundError as e:
    print(e)
