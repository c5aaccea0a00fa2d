"""The text the commands print: phase tables, the plan report, limit margins, optimiser results,
the planner comparison and the physics check, as fixed-width tables."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from deltaph._core import DeltaRobot, Margin, Trajectory
from deltaph.analysis import joint_travel, peak_joint_rates
from deltaph.optimize import OptimizeResult, TimeOptimalResult

if TYPE_CHECKING:
    from deltaph.study.planners import PlannerRow


def phase_table(traj: Trajectory) -> str:
    """One row per phase: name, kind, start, duration, length and the speeds at its ends."""
    lines = [f"{'phase':<7} {'kind':<5} {'start [s]':>10} {'T_i [s]':>10} {'length [m]':>11} {'v0 [m/s]':>9} {'v1 [m/s]':>9}"]
    for p in traj.phases:
        lines.append(
            f"{p.name:<7} {p.kind:<5} {p.start_time:10.5f} {p.duration:10.5f} {p.length:11.6f} {p.start_speed:9.4f} {p.end_speed:9.4f}"
        )
    return "\n".join(lines)


def case_gloss(case: int) -> str:
    """What the paper's Case 1 and Case 2 mean, in a few words."""
    if case == 1:
        return "pick and place at least 2·transition apart: a straight top between the corners"
    return "pick and place closer than 2·transition: the corners meet at the top"


def report(traj: Trajectory, robot: DeltaRobot, rate_hz: float) -> str:
    """The plan as `deltaph plan` prints it: the phases, T_all, F_joint and the joint peaks."""
    js = traj.joint_trajectory(robot, rate_hz)
    peak_w, peak_a = peak_joint_rates(traj, robot, rate_hz)
    sp = traj.speeds
    head = f"case {traj.case} ({case_gloss(traj.case)}), " + (
        f"p1 = {traj.p1:.6g}, p2 = {traj.p2:.6g}" if traj.p1 is not None else f"{traj.kind} timing"
    )
    speeds = "" if sp is None else f"   V_B = {sp.v_b:.4f}  V_F = {sp.v_f:.4f}  V_max = {sp.v_max:.4f} m/s"
    return "\n".join(
        [
            head,
            phase_table(traj),
            f"T_all = {traj.duration:.6f} s   path length = {traj.path_length:.6f} m{speeds}",
            f"F_joint = {joint_travel(js.theta):.6f} rad (the joints' total travel, summed over the three joints, eq. 48; "
            f"{len(js)} samples at {rate_hz:g} Hz)",
            "peak |θ̇| [rad/s]  = " + "  ".join(f"{x:.4f}" for x in peak_w),
            "peak |θ̈| [rad/s²] = " + "  ".join(f"{x:.3f}" for x in peak_a),
        ]
    )


def margin_table(ms: list[Margin]) -> str:
    """The margins, most used first; a broken limit is marked."""
    lines = ["limit margins (used fraction, most used first):"]
    for m in sorted(ms, key=lambda m: -m.used):
        flag = "  BROKEN" if not m.ok else ""
        lines.append(f"  {100 * max(m.used, 0.0):6.1f}%  {m.describe()}{flag}")
    return "\n".join(lines)


def describe_result(res: OptimizeResult | TimeOptimalResult) -> str:
    """One line on an optimiser's result: the cycle time, its cost and the most used limit."""
    if isinstance(res, TimeOptimalResult):
        return (
            f"{res.planner}: T = {res.duration:.6f} s (without the jerk limit {res.bound:.6f} s; no motion within these limits "
            f"is shorter than {res.lower_bound:.6f} s), {res.iterations} SLP rounds (rounds of sequential linear programming), "
            f"{res.wall_time * 1e3:.1f} ms; most used: {res.binding.describe()}"
        )
    why = "the p1 upper bound" if res.limited_by == "bound" else "a joint limit"
    return (
        f"optimal p1 = {res.p1:.6f} ({res.method}, {res.evaluations} evaluations, {res.wall_time * 1e3:.1f} ms), "
        f"T_all = {res.duration:.6f} s, limited by {why}; most used: {res.binding.describe()}"
    )


def planner_table(rows: list[PlannerRow], rate: float) -> str:
    """The rows of :func:`planner_rows` as a table."""
    w = max(len(r.label) for r in rows)
    lines = [
        f"{'planner':<{w}} {'T [s]':>9} {'picks/min':>10} {'peak |θ⃛| [rad/s³]':>19} {f'peak |Δθ̈/Δt| @ {rate:g} Hz':>24}",
    ]
    for r in rows:
        if r.error is not None:
            lines.append(f"{r.label:<{w}} no plan: {r.error}")
        else:
            lines.append(f"{r.label:<{w}} {r.duration:9.5f} {r.picks_per_minute:10.1f} {r.peak_jerk:19.0f} {r.peak_tick_jerk:24.0f}")
    lines.append("(picks/min: there and back, no dwell, 60/(2·T); peak |θ⃛| inside the smooth pieces, |Δθ̈/Δt| also sees θ̈ steps)")
    return "\n".join(lines)


def sim_table(s: dict[str, Any]) -> str:
    """The physics check of :func:`sim_summary` as a readable table (mm, mrad)."""
    ff, pd = s["feedforward"], s["pd_only"]
    ratio = s["tcp_error_ratio"]

    def row(label: str, a: float, b: float, scale: float, r: str = "") -> str:
        return f"  {label:<24} {a * scale:12.4f} {b * scale:12.4f} {r:>8}".rstrip()

    ag = s["torque_agreement"]
    lines = [
        f"  {'':<24} {'FF + PD':>12} {'PD only':>12} {'PD/FF':>8}",
        row("TCP error max [mm]", ff["tcp_error_max"], pd["tcp_error_max"], 1e3, "-" if ratio is None else f"{ratio:.1f}x"),
        row("TCP error RMS [mm]", ff["tcp_error_rms"], pd["tcp_error_rms"], 1e3, _ratio(pd["tcp_error_rms"], ff["tcp_error_rms"])),
    ]
    a, b = max(ff["joint_error_max"]), max(pd["joint_error_max"])
    lines.append(row("joint error max [mrad]", a, b, 1e3, _ratio(b, a)))
    a, b = _rms(ff["joint_error_rms"]), _rms(pd["joint_error_rms"])
    lines.append(row("joint error RMS [mrad]", a, b, 1e3, _ratio(b, a)))
    lines.append(row("loop closure max [µm]", ff["loop_violation_max"], pd["loop_violation_max"], 1e6))
    lines.append(
        f"torque, lumped model against the simulator's inverse dynamics: RMS error {100 * ag['rms_error']:.2f}%, "
        f"peak error {100 * ag['peak_error']:.2f}% of the peak torque {ag['peak_torque']:.4f} N·m"
    )
    return "\n".join(lines)


def _rms(per_joint: list[float]) -> float:
    """The RMS over the joints and ticks from the per-joint RMS values."""
    return float(np.sqrt(np.mean(np.square(per_joint))))


def _ratio(num: float, den: float) -> str:
    return f"{num / den:.1f}x" if den > 0 else "-"
