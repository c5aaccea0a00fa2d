"""Physics check of the lumped dynamics on MuJoCo (needs mujoco: ``pip install mujoco``, or ``pip install ".[sim]"`` in a checkout).

For the paper's two cells (robot ``DeltaRobot.paper()`` with INVENTED masses, ``deltaph.paper.assumed_dynamics``) and the
Autonox RL5-1450 example (``examples/autonox_rl5.toml``, public dynamic parameters), this plans the
cell, plays it on the MuJoCo rod model with feed-forward + PD and with PD alone at the same gains,
and compares the lumped model's torques with the simulator's inverse dynamics for forearm splits
0.5, 2/3 and 1. Run: ``python examples/07_physics_check.py [PLOT_DIR]``; without mujoco it says so
and exits 0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import deltaph
import deltaph.dynamics
from deltaph import paper

try:
    from deltaph import sim
except ImportError:  # pragma: no cover - the optional extra is missing
    print("07_physics_check: mujoco is not installed (the [sim] extra); skipping")
    sys.exit(0)

PAPER_DYN = paper.assumed_dynamics()


def autonox() -> tuple[deltaph.DeltaRobot, deltaph.DeltaDynamics, deltaph.PickPlace]:
    cfg = paper.cell("autonox_rl5")
    assert cfg.dynamics is not None
    return cfg.robot, cfg.dynamics, cfg.task


def cells() -> list[tuple[str, deltaph.DeltaRobot, deltaph.DeltaDynamics, deltaph.types.Trajectory]]:
    out = []
    for name in ("case1", "case2"):
        cfg = paper.cell(name)
        opt = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, method="bracket")
        out.append((f"{name} (p1 = {opt.p1:.3f})", cfg.robot, PAPER_DYN, opt.trajectory))
    robot, dyn, task = autonox()
    out.append(("autonox_rl5 25/305/25, 3 kg", robot, dyn, deltaph.plan(task, p1=0.5, robot=robot)))
    out.append(("autonox_rl5 25/305/25, 0 kg", robot, dyn.with_payload(0.0), deltaph.plan(task, p1=0.5, robot=robot)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("plot", type=Path, nargs="?", default=None, help="directory for tracking plots (optional)")
    args = ap.parse_args()
    for name, robot, dyn, traj in cells():
        kp, kd = deltaph.dynamics.pd_gains(robot, dyn)
        ff = sim.track(traj, robot, dyn, kp, kd)
        pd = sim.track(traj, robot, dyn, kp, kd, feedforward=False)
        print(f"\n== {name}: T = {traj.duration:.4f} s, kp = {kp:.1f} N·m/rad, kd = {kd:.2f} N·m·s/rad (10 Hz)")
        print(
            f"   TCP error  FF+PD: max {ff.tcp_error_max * 1e3:.4f} mm, rms {ff.tcp_error_rms * 1e3:.4f} mm | "
            f"PD alone: max {pd.tcp_error_max * 1e3:.3f} mm, rms {pd.tcp_error_rms * 1e3:.3f} mm | "
            f"ratio {pd.tcp_error_max / ff.tcp_error_max:.1f}x"
        )
        print(f"   loop violation max {ff.loop_violation_max:.2e} m; peak simulator torque {ff.agreement.peak_torque:.3f} N·m")
        for split in (0.5, 2 / 3, 1.0):
            ag = sim.torque_agreement(traj, robot, deltaph.dynamics.replace(dyn, forearm_split=split))
            print(f"   split {split:.3f}: torque error rms {ag.rms_error:.2%}, peak {ag.peak_error:.2%} of peak torque")
        if args.plot is not None:
            args.plot.mkdir(parents=True, exist_ok=True)
            stem = "".join(c if c.isalnum() else "_" for c in name.split(" (")[0])
            sim.plot_tracking(ff, args.plot / f"{stem}_ff.png")
            sim.plot_tracking(pd, args.plot / f"{stem}_pd.png")


if __name__ == "__main__":
    main()
