"""Plan the paper's Case 1 pick-and-place cycle and sample it in Cartesian and joint space."""

import deltaph

task = deltaph.PickPlace(
    pick=(-0.140, 0.0, -0.780),  # m
    place=(0.140, 0.0, -0.775),
    clearance_z=-0.750,  # the clearance line HL: top of the partitions
    transition=0.020,  # PH corner legs m1 = k1 = m2 = k2
    vertical_accel=15.0,  # a1max = a6max, m/s²
    horizontal_accel=30.0,  # a3max = a4max, m/s²
)
traj = deltaph.plan(task, p1=0.5)  # V_mid = p1·V_B on the PH curves
print(f"case {traj.case}: T_all = {traj.duration:.4f} s, path {traj.path_length:.4f} m")
for ph in traj.phases:
    print(f"  {ph.name:6} {ph.kind:4} t0 = {ph.start_time:.4f} s  T = {ph.duration:.4f} s  L = {ph.length * 1e3:.2f} mm")

p, v, a = traj.at_time(0.2)
print("at t = 0.2 s:", p, v, a)

robot = deltaph.DeltaRobot.paper()
js = traj.joint_trajectory(robot, rate_hz=1000.0)  # t (N,), theta/omega/alpha (N, 3)
print(f"{len(js)} joint samples, F_joint = {deltaph.joint_travel(js.theta):.4f} rad (eq. 48)")
peak_w, peak_a = deltaph.peak_joint_rates(traj, robot)
print("peak |θ̇| per joint:", peak_w, "rad/s;  peak |θ̈|:", peak_a, "rad/s²")
