"""``deltaph demo``: the paper's cells optimised, printed and written, and the paper's optimum
beside the time-optimal planner without and with a joint jerk limit."""

from __future__ import annotations

import argparse
from pathlib import Path

from deltaph import paper
from deltaph._core import plan
from deltaph.cli.common import EXIT_OK
from deltaph.cli.outputs import outputs
from deltaph.cli.tables import describe_result, planner_table, report
from deltaph.optimize import InfeasibleError, OptimizeOptions, optimize_p1
from deltaph.study.planners import planner_rows

#: The joint jerk limit (rad/s³, every joint) of the demo's jerk-limited time-optimal plan.
DEMO_JERK = 8000.0


def cmd_demo(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rate = 1000.0
    for name, cfg in paper.cells().items():
        robot, task, limits = cfg.robot, cfg.task, cfg.limits
        assert limits is not None  # every paper cell has its limits
        print(f"=== {name}: the paper's Section 4.1 task on the Section 4.2 robot ({cfg.path.name}) ===")
        for label, point in (("pick", task.pick), ("place", task.place)):
            theta = robot.inverse(point)
            print(f"{label} {tuple(round(c, 4) for c in point)} m: θ = ({', '.join(f'{x:.5f}' for x in theta)}) rad")
        try:
            res = optimize_p1(task, robot, limits, options=OptimizeOptions(method="bracket"), dynamics=cfg.dynamics)
            print(describe_result(res))
            traj = res.trajectory
        except InfeasibleError as e:
            print(f"optimisation: infeasible: {e}")
            print("planning at the paper's simulation value p1 = 0.5 instead")
            traj, res = plan(task, 0.5), None
        print(report(traj, robot, rate))
        files = [f"  {line}" for line in outputs(traj, robot, rate, out / f"{name}.csv", out / f"{name}.json", None, limits, res)]
        try:
            from deltaph.plots import plot_trajectory

            plot_trajectory(traj, robot, out / f"{name}.png", limits, rate, title=name, cell=cfg.cell)
            files.append(f"  wrote {out / (name + '.png')}")
        except ModuleNotFoundError as e:
            files.append(f"  no plot: {e}")
        label = f"paper, optimal p1 = {traj.p1:.4f}" if res is not None else f"paper, p1 = {traj.p1:g} (breaks the limits)"
        rows = planner_rows(traj, label, task, robot, limits, rate, DEMO_JERK)
        print(planner_table(rows, rate))
        try:
            from deltaph.plots import plot_planners

            motions = {r.label: r.trajectory for r in rows if r.trajectory is not None}
            title = f"{name}: the paper's plan and the time-optimal plans"
            files.append(f"  wrote {plot_planners(motions, robot, out / f'{name}_planners.png', rate, DEMO_JERK, title)}")
        except ModuleNotFoundError as e:
            files.append(f"  no plot: {e}")
        print("\n".join(files))
        print()
    print(f"demo output in {out.resolve()}")
    return EXIT_OK
