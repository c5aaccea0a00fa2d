"""Export a planned cycle: controller-rate CSV, JSON summary with a ROS JointTrajectory, a plot."""

import json
import sys
import tempfile
from pathlib import Path

import deltaph

cfg = deltaph.load_config(Path(__file__).with_name("case2.toml"))
res = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, method="bracket")
out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="deltaph-"))
out.mkdir(parents=True, exist_ok=True)

rows = deltaph.write_csv(out / "cycle.csv", res.trajectory, cfg.robot, rate_hz=1000.0)
js = res.trajectory.joint_trajectory(cfg.robot, 1000.0)
summary = deltaph.plan_summary(res.trajectory, cfg.robot, 1000.0, cfg.limits, res)
deltaph.write_json(out / "cycle.json", summary, js)
msg = deltaph.to_joint_trajectory_msg(js, joint_names=("axis_1", "axis_2", "axis_3"))
print(json.dumps(msg["points"][1], indent=1))
try:
    from deltaph.plots import plot_trajectory

    plot_trajectory(res.trajectory, cfg.robot, out / "cycle.png", cfg.limits)
except ModuleNotFoundError as e:
    print(e)
print(f"wrote {rows} CSV rows and the JSON/PNG to {out}")
