"""The dynamics figures, printed as the Markdown tables of BENCHMARKS.md:

1. the payload study, ``deltaph.study.payload_table``, for both planners on the Autonox RL5 example
   (the 25/305/25 mm cycle, its stated torque limit) and on the paper's cells (the paper's robot
   with ``deltaph.paper.assumed_dynamics`` and ``ASSUMED_TORQUE``: invented masses and motor);
2. the physics check on MuJoCo (``deltaph.sim``, needs the ``[sim]`` extra): each cell planned by
   both planners under its torque limit, played with the lumped torques as feed-forward + PD and
   with PD alone at the same gains (a critically damped 10 Hz joint loop), and the lumped model's
   torques against the simulator's inverse dynamics for forearm splits 0.5, 2/3 (Codourey) and 1.

Run: ``python benches/dynamics_study.py`` (about a minute).
"""

from __future__ import annotations

import deltaph
import deltaph.dynamics
from deltaph import paper
from deltaph.io import Config
from deltaph.study import payload_table


def with_torque(limits: deltaph.JointLimits, torque: float) -> deltaph.JointLimits:
    return limits.replace(torque=torque)


def cells() -> list[tuple[str, Config, deltaph.DeltaDynamics, deltaph.JointLimits, list[float]]]:
    """(name, config, dynamics, limits with torque, payloads) per studied cell."""
    ax = paper.cell("autonox_rl5")
    assert ax.dynamics is not None and ax.limits is not None
    out = [("autonox_rl5, 25/305/25 mm", ax, ax.dynamics, ax.limits, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])]
    for name in ("case1", "case2"):
        cfg = paper.cell(name)
        assert cfg.limits is not None
        lim = with_torque(cfg.limits, paper.ASSUMED_TORQUE)
        out.append((f"paper {name} (assumed masses)", cfg, paper.assumed_dynamics(), lim, [0.0, 0.1, 0.25, 0.5, 1.0]))
    return out


def payload_section() -> None:
    print("### Payload study (`deltaph.study.payload_table`, both planners)\n")
    for name, cfg, dyn, lim, payloads in cells():
        torque = lim.torque[0][1] if lim.torque else float("nan")
        print(f"**{name}**, torque limit {torque:g} N·m per joint\n")
        print(
            "| payload (kg) | paper: T_move (s) | paper: picks/min | paper: p1 "
            "| time-optimal: T_move (s) | time-optimal: picks/min | time-optimal binds |"
        )
        print("|---:|---:|---:|---:|---:|---:|---|")
        for row in payload_table(cfg.task, cfg.robot, dyn, lim, payloads).rows:
            p, t = row.entry("paper"), row.entry("time-optimal")
            pc = f"{p.duration:.4f} | {p.picks_per_minute:.1f} | {p.p1:.3f}" if p.feasible else "infeasible | — | —"
            tc = f"{t.duration:.4f} | {t.picks_per_minute:.1f} | {' '.join(t.binding.split()[:3])}" if t.feasible else "infeasible | — | —"
            print(f"| {row.payload:g} | {pc} | {tc} |")
        print()


def physics_section() -> None:
    try:
        from deltaph import sim
    except ImportError:
        print("(physics check skipped: mujoco is not installed)")
        return
    print("### Physics check on MuJoCo (`deltaph.sim`), 10 Hz PD gains, 1 kHz servo\n")
    print(
        "| cell | planner | T (s) | TCP error FF+PD max (mm) | PD alone max (mm) | ratio | torque error RMS / peak, split 2/3 "
        "| split 0.5 | split 1 | peak torque (N·m) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, cfg, dyn, lim, _ in cells():
        kp, kd = deltaph.dynamics.pd_gains(cfg.robot, dyn)
        plans = [("paper p1*", deltaph.optimize_p1(cfg.task, cfg.robot, lim, method="bracket", dynamics=dyn).trajectory)]
        plans.append(("time-optimal", deltaph.plan_time_optimal(cfg.task, cfg.robot, lim, dynamics=dyn).trajectory))
        for planner, traj in plans:
            ff = sim.track(traj, cfg.robot, dyn, kp, kd)
            pd = sim.track(traj, cfg.robot, dyn, kp, kd, feedforward=False)
            splits = []
            for split in (2 / 3, 0.5, 1.0):
                d = deltaph.dynamics.replace(dyn, forearm_split=split)
                ag = sim.torque_agreement(traj, cfg.robot, d, model=sim.build_model(cfg.robot, dyn))
                splits.append(f"{ag.rms_error:.2%} / {ag.peak_error:.2%}")
            print(
                f"| {name} | {planner} | {traj.duration:.4f} | {ff.tcp_error_max * 1e3:.3f} | {pd.tcp_error_max * 1e3:.2f} "
                f"| {pd.tcp_error_max / ff.tcp_error_max:.1f}× | {' | '.join(splits)} | {ff.agreement.peak_torque:.2f} |"
            )
    print()


if __name__ == "__main__":
    payload_section()
    physics_section()
