"""The commented template cell configuration that ``deltaph init`` writes.

It is the paper's Case 1 cell as the paper ran it (``deltaph/paper/cells/case1.toml``): it loads with
``load_config`` and ``deltaph check`` passes on it, so a new cell starts from something that works.
Every key is explained with its unit and default; optional tables are present but commented out.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["TEMPLATE", "write_template"]

TEMPLATE = """\
# A deltaph cell: the robot, the pick-and-place task, the joint limits and the optimiser.
# Written by `deltaph init`; the full schema is the docs' "TOML schema" page (and the docstring of
# deltaph.io.config). SI units everywhere: m, s, rad (m/s², rad/s, rad/s², kg, N·m).
# Try it: `deltaph check THIS_FILE`, then `deltaph plan THIS_FILE --csv out.csv`.
# These values are the paper's Case 1 cell (Su et al. 2023, Section 4) with arm 1 along +y.

version = 1                      # the schema version; optional

[robot]                          # required: the Delta robot's geometry
base_radius = 0.150              # R (m): base centre to a motor axis
platform_radius = 0.051          # r (m): platform centre to a rod attachment
upper_arm = 0.325                # r_f (m): the driven arm
lower_arm = 0.800                # r_e (m): the parallelogram rods
# arm_angles (rad): the directions φ1..φ3 of the arms in the base frame; optional, default
# [0, 2π/3, 4π/3] (arm 1 along +x). Here arm 1 is along +y: the robot turned by 90°.
arm_angles = [1.5707963267948966, 3.6651914291880923, 5.759586531581288]

[task]                           # required: the door path (positions are the platform centre's)
pick = [-0.140, 0.0, -0.780]     # A (m), below the base (z < 0)
place = [0.140, 0.0, -0.775]     # G (m)
clearance_z = -0.750             # the clearance line HL (m): top of the partitions, above pick and place
transition = 0.020               # the PH corner legs (m); the path's top is at clearance_z + transition
# The two accelerations set the paper planner's phase laws; the time-optimal planner ignores
# them (its speed comes from [limits] alone).
vertical_accel = 15.0            # paper planner: peak acceleration of the vertical strokes (m/s²)
horizontal_accel = 30.0          # paper planner: peak acceleration of the top (m/s²); unused in Case 2

[limits]                         # optional (required by p1 = "auto"): joint limits
# Each is x (meaning -x..x), [lo, hi], or a list of three of either (one per joint 1..3).
position = 0.6                   # θ (rad)
velocity = 4.0                   # θ̇ (rad/s)
acceleration = 70.0              # θ̈ (rad/s²)
# jerk = 5000.0                  # optional (rad/s³); the paper planner's phase laws rarely meet one:
#                                # with a jerk limit use method = "time-optimal" below
# torque = 50.0                  # optional, motor torque at the arm (N·m); needs [dynamics]

[optimize]                       # optional: which planner, and how p1 (the PH corners' mid-curve speed ratio) is chosen
# Which planner: "bracket" or "interior-point" is the paper's (Su et al.): smooth phase laws set
# by [task] vertical_accel and horizontal_accel, p1 optimised under [limits]; use it to
# reproduce the paper. "time-optimal" (deltaph.plan_time_optimal) is the shortest motion along the
# same path that meets [limits], jerk and torque included: use it in production and with any jerk
# limit.
p1 = "auto"                      # "auto" (the shortest cycle under [limits]) or a number in [0, 1e6]
# p2 = 0.5                       # the second corner's ratio; default p2 = p1; not with p1 = "auto"
bounds = [0.05, 2.0]             # the p1 search range of "auto"
method = "bracket"               # "bracket" (the paper's p1, fast), "interior-point" (the paper's method, scipy) or "time-optimal"
rate_hz = 1000.0                 # the controller rate (Hz) of the limit checks and the CSV, in (0, 1e6]

# [dynamics]                     # optional: Codourey's lumped model, for torques (deltaph.DeltaDynamics)
# arm_inertia = 0.02             # upper-arm inertia about the motor axis, rotor and gearbox included (kg·m²)
# arm_mass = 0.3                 # upper-arm mass (kg)
# arm_com = 0.15                 # its centre of mass from the motor axis (m)
# elbow_mass = 0.05              # point mass at each elbow (kg)
# forearm_mass = 0.1             # one leg's two rods (kg)
# platform_mass = 0.2            # the platform (kg)
# payload = 0.0                  # the carried part (kg); optional, default 0
# forearm_split = 0.6666666666666666  # share of a forearm lumped at the elbow; optional, default 2/3
# gravity = 9.81                 # (m/s²) along −z; optional, default 9.81

# [tcp_limits]                   # optional: limits of the tool point (m/s, m/s², m/s³); any of the three
# speed = 2.0
# acceleration = 30.0
# jerk = 2000.0

# [cell]                         # optional: partitions the carried part must clear (checked by plan, check, cycle)
# tool_offset = [0.0, 0.0, -0.02]  # the tool point from the platform centre (m)
# margin = 0.005                 # the clearance required (m)
# [[cell.partitions]]            # one table per partition: an axis-aligned box (m); its top sets the clearance line
# min = [-0.005, -0.2, -0.85]
# max = [0.005, 0.2, -0.80]
# [cell.part]                    # the carried part in the tool frame (m)
# min = [-0.01, -0.01, -0.02]
# max = [0.01, 0.01, 0.0]

# [cycle]                        # optional: `deltaph cycle`, a sequence of picks planned as one trajectory
# dwell = 0.05                   # s held at each pick and place
# returning = true               # back to the first pick at the end, ready to repeat
# method = "time-optimal"        # default: [optimize] method if "time-optimal", else "paper"
# [[cycle.moves]]                # one table per pick: transition, accelerations (and clearance) from [task]/[cell]
# pick = [-0.140, -0.05, -0.780]
# place = [0.140, -0.05, -0.775]
# [[cycle.moves]]
# pick = [-0.140, 0.05, -0.780]
# place = [0.140, 0.05, -0.775]

# [drive]                        # optional: how the drives count (deltaph.io.DriveConvention)
# offset = [0.0, 0.0, 0.0]       # rad: theta_drive = direction * theta + offset
# direction = [1, 1, 1]          # +1 or -1 per joint
# joint_names = ["j1", "j2", "j3"]
#
# The belt tables ([conveyor], [line], [arrivals]) are on the docs' "TOML schema" page.
"""


def write_template(path: str | Path, force: bool = False) -> Path:
    """Writes ``TEMPLATE`` to ``path`` and returns it.

    Raises:
        FileExistsError: ``path`` exists and ``force`` is False.
    """
    path = Path(path)
    if path.exists() and not force:
        raise FileExistsError(str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(TEMPLATE, encoding="utf-8")
    return path
