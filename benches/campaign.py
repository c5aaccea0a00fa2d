"""An adversarial campaign against ``plan_time_optimal``'s guarantees, judged by ``tests/oracle.py``.

    python benches/campaign.py [--cases N] [--seed S] [--jobs J] [--out results.json] [--only INDEX] [--nodes N]

Each case is a random robot, a random door task in its workspace, random joint limits (position,
velocity, acceleration, jerk in 70 % of cases, asymmetric ranges in some), TCP limits (each in 25 %
of cases) and torque limits with random masses (20 %), with a deliberate share of nasty cases
(tiny corners, very short moves, low jerk limits, places near the workspace edge). Case ``i`` of
seed ``S`` is generated from ``numpy.random.default_rng([S, i])`` alone, so ``--seed S --only i``
reruns exactly that case and prints everything about it. ``--nodes N`` plans every case (the
single call and the batch) on the planner's grid of N nodes: the guarantees do not depend on it.

Per case (every call in try/except, timed with ``time.perf_counter``):

1. the oracle's feasibility at rest (reachability, joint positions, static torque along the path);
2. ``plan_time_optimal``: a refusal of a case the oracle calls feasible is ``refused_feasible``; a
   plan of a case it calls infeasible is ``accepted_infeasible``; an exception that is not a
   ``DeltaphError`` is a ``crash``;
3. the oracle's 100 kHz resample of the returned trajectory: ``limit_violation`` if any limit (joint
   position, velocity, acceleration, jerk, TCP, torque) is used over 1.005; ``margin_over`` if the
   result's own margins report a use over 1 + 1e-6; ``extremes_underreported`` if the resample
   finds a joint extreme beyond the reported exact one by more than 1e-3 of the limit (the oracle's
   stencils never overshoot, see its docstring);
4. the slowed paper plan: ``optimize_p1(limits without jerk, method="bracket")``'s p1 (0.5 when it
   raises), run k times slower with k the oracle's ``stretch_needed`` (jerk, TCP, torque included),
   built for real as ``plan`` of the task with both accelerations / k² and verified by the oracle
   (≤ 1.005): ``slower_than_paper`` if the time-optimal duration exceeds it by more than 1e-6. The
   unslowed plan's shortest phases (tiny corners at full speed last a few ticks) can be too short
   for 100 kHz to resolve, so the slowed plan is re-stretched by what its own resample still needs
   (at most 3 rounds, until its use is ≤ 1 + 1e-5). When ``plan`` refuses the task's speeds (a
   Case 1 top too short for ``horizontal_accel``) the same path with a larger ``horizontal_accel``
   is used (``paper_task`` in the record);
5. ``below_lower_bound``: the time-optimal duration below ``lower_bound·(1 − 1e-9)``;
   ``paper_below_lower_bound``: the verified slowed paper plan below it (any verified motion of any
   planner must be ≥ the bound);
6. ``batch_mismatch``: ``plan_batch(method="time-optimal")``'s duration against the single call's,
   over 1e-9 relative.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import multiprocessing
import os
import statistics
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import deltaph
import numpy as np
from deltaph import _core as deltaph_core

# =================================================================================================
# Adapter: every call this campaign makes into deltaph's API, in one place (the public API is about
# to be renamed in places). Everything below this section talks to deltaph only through these.
# =================================================================================================

API_ERROR: type[Exception] = deltaph.DeltaphError  # the base class of every deliberate refusal
# Margin.quantity → the oracle's channel (TCP margins, where a build reports them, have joint None).
MARGIN_CHANNELS = {
    "position": "theta",
    "velocity": "omega",
    "acceleration": "alpha",
    "jerk": "jerk",
    "torque": "torque",
    "tcp_speed": "tcp_speed",
    "tcp_acceleration": "tcp_accel",
    "tcp_jerk": "tcp_jerk",
}


def _build_now() -> str:
    so = Path(deltaph_core.__file__)
    return f"deltaph {deltaph.__version__}, {so.name} of {time.strftime('%Y-%m-%d %H:%M:%S', time.gmtime(so.stat().st_mtime))} UTC"


_LOADED_BUILD = _build_now()  # the build this process imported (a rebuild on disk does not change it)


def api_build(on_disk: bool = False) -> str:
    """Which deltaph build runs: the version and the extension's modification time when this
    process imported it (``on_disk``: the file there now). The package can be rebuilt while a
    campaign runs; the summary says so when the workers' builds differ."""
    return _build_now() if on_disk else _LOADED_BUILD


def api_robot(spec: dict) -> Any:
    return deltaph.DeltaRobot(
        spec["base_radius"], spec["platform_radius"], spec["upper_arm"], spec["lower_arm"], arm_angles=tuple(spec["arm_angles"])
    )


def api_reachable(robot: Any, points: Any) -> bool:
    """Every point reachable by ``robot.inverse`` (finite θ, no refusal)."""
    try:
        return bool(np.isfinite(np.asarray(robot.inverse(np.asarray(points, dtype=np.float64)))).all())
    except API_ERROR:
        return False


def api_task(spec: dict) -> Any:
    return deltaph.PickPlace(**spec)


def api_task_dict(task: Any) -> dict:
    return dict(task.to_dict())


def api_task_case(task: Any) -> int:
    return int(task.case)


def api_scaled_task(task: Any, k: float) -> Any:
    """The same task run k times slower: both accelerations / k²."""
    d = api_task_dict(task)
    return deltaph.PickPlace(**(d | {"vertical_accel": d["vertical_accel"] / k**2, "horizontal_accel": d["horizontal_accel"] / k**2}))


def api_limits(spec: dict) -> Any:
    return deltaph.JointLimits(**spec)


def api_without_jerk(limits: Any) -> Any:
    return limits.replace(jerk=None)


def api_tcp(spec: dict | None) -> Any:
    return None if spec is None else deltaph.CartesianLimits(**spec)


def api_dynamics(spec: dict | None) -> Any:
    return None if spec is None else deltaph.DeltaDynamics(**spec)


#: The planner's grid of every plan (``--nodes``; None: its default). An environment variable, so
#: that the spawned workers read it when they import this module.
NODES = int(os.environ["DELTAPH_CAMPAIGN_NODES"]) if os.environ.get("DELTAPH_CAMPAIGN_NODES") else None


def api_plan_time_optimal(task: Any, robot: Any, limits: Any, tcp: Any, dynamics: Any) -> dict:
    res = deltaph.plan_time_optimal(task, robot, limits, tcp=tcp, dynamics=dynamics, nodes=NODES)
    margins = [dict(quantity=m.quantity, joint=m.joint, side=m.side, value=m.value, limit=m.limit, used=m.used) for m in res.margins]
    return dict(
        duration=float(res.duration),
        lower_bound=float(res.lower_bound),
        bound=float(res.bound),
        planner=str(res.planner),
        stretch=float(res.stretch),
        trajectory=res.trajectory,
        margins=margins,
    )


def api_optimize_p1(task: Any, robot: Any, limits: Any, dynamics: Any) -> float:
    return float(deltaph.optimize_p1(task, robot, limits, method="bracket", dynamics=dynamics).p1)


def api_plan_paper(task: Any, p1: float) -> Any:
    return deltaph.plan(task, p1)


def api_plan_batch_time_optimal(robot: Any, task: Any, limits: Any, tcp: Any, dynamics: Any) -> tuple[float, bool, str]:
    d = api_task_dict(task)
    b = deltaph_core.plan_batch(
        robot, [d["pick"]], [d["place"]], d["clearance_z"], d["transition"], d["vertical_accel"], d["horizontal_accel"],
        method="time-optimal", limits=limits, dynamics=dynamics, tcp=tcp, nodes=NODES,
    )  # fmt: skip
    return float(b.duration[0]), bool(b.feasible[0]), str(b.reason[0])


# =================================================================================================
# The oracle (tests/oracle.py, numpy only), loaded by path.
# =================================================================================================


def _load_oracle() -> Any:
    path = Path(__file__).resolve().parent.parent / "tests" / "oracle.py"
    spec = importlib.util.spec_from_file_location("deltaph_campaign_oracle", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load the oracle from {path}")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


oracle = _load_oracle()

VIOLATION_TOL = 1.005  # the oracle's 100 kHz use that counts as a broken limit
MARGIN_TOL = 1e-6  # a reported use over 1 + this is a broken limit by the result's own account
UNDERREPORT_TOL = 1e-3  # the resample beyond the reported exact extreme by this share of the limit
DURATION_TOL = 1e-6  # slower than the slowed paper plan by more than this
BOUND_TOL = 1e-9  # below lower_bound by more than this
BATCH_TOL = 1e-9
PAPER_SLACK = 1e-5  # the slowed paper plan is re-stretched until its 100 kHz use is at most 1 + this
KINDS = (
    "crash",
    "refused_feasible",
    "accepted_infeasible",
    "limit_violation",
    "margin_over",
    "extremes_underreported",
    "slower_than_paper",
    "below_lower_bound",
    "paper_below_lower_bound",
    "batch_mismatch",
)
TWO_PI = 2.0 * math.pi


# =================================================================================================
# Random cases (seeded per case index; plain JSON-able specs)
# =================================================================================================


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _range(rng: np.random.Generator, lo: float, hi: float, asym: float) -> float | list[float]:
    """A symmetric limit, or with probability ``asym`` a range (−a, b) with a, b in [lo, hi]."""
    if rng.random() < asym:
        return [-float(rng.uniform(lo, hi)), float(rng.uniform(lo, hi))]
    return float(rng.uniform(lo, hi))


def _corner_points(pick: np.ndarray, place: np.ndarray, top_z: float) -> np.ndarray:
    """Pick, place and the top of the door path above each and half-way."""
    mid = 0.5 * (pick + place)
    return np.array([pick, place, [pick[0], pick[1], top_z], [place[0], place[1], top_z], [mid[0], mid[1], top_z]])


def _edge_radius(robot: Any, psi: float, z: float, top_z: float) -> float:
    """The largest horizontal radius along direction ψ at which a point at z and the point above
    it at top_z are reachable (bisection on robot.inverse)."""

    def ok(rad: float) -> bool:
        c, s = math.cos(psi) * rad, math.sin(psi) * rad
        return api_reachable(robot, [[c, s, z], [c, s, top_z]])

    lo, hi = 0.0, 3.0
    if not ok(lo):
        return 0.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _make_task(rng: np.random.Generator, robot: Any, rs: dict, tags: list[str]) -> dict:  # noqa: C901  (one rejection loop)
    rf, re = rs["upper_arm"], rs["lower_arm"]
    for _attempt in range(500):
        short, tiny, edge = "short_move" in tags, "tiny_corner" in tags, "edge_place" in tags
        dist = _log_uniform(rng, 0.005, 0.015) if short else _log_uniform(rng, 0.005, 0.400)
        transition = _log_uniform(rng, 1e-4, 5e-4) if tiny else _log_uniform(rng, 1e-4, 0.020)
        lift = float(rng.uniform(0.001, 0.060))
        dz = float(rng.uniform(-0.06, 0.06))
        heading = float(rng.uniform(0.0, TWO_PI))
        step = dist * np.array([math.cos(heading), math.sin(heading), 0.0])
        z_pick = -(float(rng.uniform(0.45, 1.0)) * re + float(rng.uniform(0.0, 0.6)) * rf)
        z_place = z_pick + dz
        top_z = max(z_pick, z_place) + lift + transition
        if top_z >= -0.05:
            continue
        if edge:
            psi = float(rng.uniform(0.0, TWO_PI))
            r_max = _edge_radius(robot, psi, z_place, top_z)
            if r_max <= dist:
                continue
            rad = float(rng.uniform(0.97, 0.998)) * r_max
            place = np.array([rad * math.cos(psi), rad * math.sin(psi), z_place])
            pick = place - step
            pick[2] = z_pick
        else:
            centre = rng.uniform(-0.5, 0.5, 2) * (0.6 * re)
            pick = np.array([centre[0], centre[1], z_pick]) - 0.5 * step
            place = pick + step
            place[2] = z_place
        if not api_reachable(robot, _corner_points(pick, place, top_z)):
            continue
        spec = dict(
            pick=[float(x) for x in pick],
            place=[float(x) for x in place],
            clearance_z=float(max(z_pick, z_place) + lift),
            transition=transition,
            vertical_accel=float(rng.uniform(5.0, 30.0)),
            horizontal_accel=float(rng.uniform(10.0, 60.0)),
        )
        try:
            api_task(spec)
        except API_ERROR:
            continue
        spec["attempts"] = _attempt + 1
        return spec
    raise RuntimeError("no valid task in 500 attempts")


def make_case(seed: int, index: int) -> dict:
    """Case ``index`` of campaign ``seed``: JSON-able specs of robot, task, limits, tcp and dynamics."""
    rng = np.random.default_rng([seed, index])
    tags: list[str] = []
    if rng.random() < 0.3:
        for tag in ("tiny_corner", "short_move", "low_jerk", "edge_place"):
            if rng.random() < 0.4:
                tags.append(tag)
        if not tags:
            tags.append(("tiny_corner", "short_move", "low_jerk", "edge_place")[int(rng.integers(4))])
    mount = float(rng.uniform(0.0, TWO_PI))
    robot_spec = dict(
        base_radius=float(rng.uniform(0.10, 0.25)),
        platform_radius=float(rng.uniform(0.03, 0.08)),
        upper_arm=float(rng.uniform(0.20, 0.45)),
        lower_arm=float(rng.uniform(0.60, 1.10)),
        arm_angles=[float((mount + k * TWO_PI / 3.0) % TWO_PI) for k in range(3)],
    )
    robot = api_robot(robot_spec)
    task_spec = _make_task(rng, robot, robot_spec, tags)
    attempts = task_spec.pop("attempts")
    position: float | list[float] = (
        float(rng.uniform(0.8, 2.0)) if rng.random() < 0.65 else [-float(rng.uniform(0.3, 1.5)), float(rng.uniform(0.8, 2.0))]
    )
    limits_spec: dict[str, Any] = dict(
        position=position, velocity=_range(rng, 2.0, 10.0, 0.25), acceleration=_range(rng, 30.0, 300.0, 0.25), jerk=None, torque=None
    )
    if "low_jerk" in tags:
        limits_spec["jerk"] = _log_uniform(rng, 500.0, 2000.0)
    elif rng.random() >= 0.3:
        limits_spec["jerk"] = _log_uniform(rng, 1000.0, 20000.0)
    tcp_spec = {}
    for name, lo, hi in (("speed", 0.5, 5.0), ("acceleration", 5.0, 80.0), ("jerk", 200.0, 10000.0)):
        if rng.random() < 0.25:
            tcp_spec[name] = _log_uniform(rng, lo, hi)
    dyn_spec = None
    if rng.random() < 0.2:
        dyn_spec = dict(
            arm_inertia=float(rng.uniform(0.005, 0.05)),
            arm_mass=float(rng.uniform(0.1, 0.6)),
            arm_com=float(rng.uniform(0.1, 0.2)),
            elbow_mass=float(rng.uniform(0.01, 0.1)),
            forearm_mass=float(rng.uniform(0.05, 0.3)),
            platform_mass=float(rng.uniform(0.1, 0.5)),
            payload=float(rng.uniform(0.0, 1.0)),
        )
        limits_spec["torque"] = float(rng.uniform(2.0, 40.0))
    return dict(
        seed=seed,
        index=index,
        tags=tags,
        task_attempts=attempts,
        robot=robot_spec,
        task=task_spec,
        limits=limits_spec,
        tcp=tcp_spec or None,
        dynamics=dyn_spec,
    )


# =================================================================================================
# One case
# =================================================================================================


def _err(e: BaseException) -> dict:
    return {"type": type(e).__name__, "message": str(e)[:600]}


def _timed(f: Any, *args: Any) -> tuple[Any, float, BaseException | None]:
    t0 = time.perf_counter()
    try:
        out = f(*args)
        return out, time.perf_counter() - t0, None
    except Exception as e:  # noqa: BLE001  (every exception is a result)
        return None, time.perf_counter() - t0, e


def _fail(rec: dict, kind: str, severity: float, detail: str) -> None:
    rec["failures"].append({"kind": kind, "severity": float(severity), "detail": detail})


def _assess(traj: Any, robot: Any, limits: Any, tcp: Any, dyn: Any) -> tuple[Any, dict, str, float]:
    """The oracle's 100 kHz resample of a motion: (extremes, every limit's use, worst key, worst use)."""
    ex = oracle.resample(traj, robot, dynamics=dyn, torque_limits=limits.torque if dyn is not None else None)
    used = oracle.usage(ex, limits, tcp, torque=dyn is not None)
    key, u = oracle.worst(used)
    return ex, used, key, u


def _by_family(used: dict[str, float]) -> dict[str, float]:
    """The largest use per kind of limit: position, velocity, acceleration, jerk, torque, tcp_*."""
    out: dict[str, float] = {}
    for key, u in used.items():
        fam = key.split("[")[0]
        out[fam] = max(out.get(fam, -math.inf), u)
    return out


def _underreport(ex: Any, margins: list[dict]) -> tuple[float, str]:
    """How far the resample's extremes lie beyond the reported exact ones (share of |limit|)."""
    worst, where = 0.0, ""
    for m in margins:
        chan = MARGIN_CHANNELS.get(m["quantity"])
        if chan is None or chan not in ex.channels:
            continue
        ch = ex.channels[chan]
        j = None if m["joint"] is None else int(m["joint"]) - 1
        hi, lo = (float(ch.max), float(ch.min)) if j is None else (float(ch.max[j]), float(ch.min[j]))
        beyond = hi - m["value"] if m["side"] == "max" else m["value"] - lo
        share = beyond / max(abs(m["limit"]), 1e-300)
        if share > worst:
            seen = m["value"] + beyond if m["side"] == "max" else m["value"] - beyond
            name = m["quantity"] if j is None else f"{m['quantity']}[{m['joint']}]"
            worst, where = share, f"{name}.{m['side']}: reported {m['value']:.9g}, 100 kHz {seen:.9g}"
    return worst, where


def _paper_base(task: Any, robot: Any, limits: Any, dyn: Any, out: dict) -> tuple[Any, float, Any] | None:
    """The paper's plan at optimize_p1's p1 (0.5 when it raises). When ``plan`` refuses the task's
    speeds (a Case 1 top too short for horizontal_accel), the same path with a larger
    horizontal_accel: a different timing of the same door path, still a witness motion."""
    dyn_arg = dyn if limits.torque is not None else None
    for factor in (1.0, 2.0, 5.0, 10.0, 100.0):
        t = task
        if factor != 1.0:
            d = api_task_dict(task)
            t = api_task(d | {"horizontal_accel": d["horizontal_accel"] * factor})
        p1, dt, e = _timed(api_optimize_p1, t, robot, api_without_jerk(limits), dyn_arg)
        out["optimize_wall"] = out.get("optimize_wall", 0.0) + dt
        if e is not None:
            out["optimize_error"], p1 = _err(e), 0.5
        base, dt, e = _timed(api_plan_paper, t, p1)
        if e is None:
            out["p1"], out["paper_task"] = p1, "task" if factor == 1.0 else f"task with horizontal_accel×{factor:g} (same path)"
            return t, p1, base
        out.setdefault("plan_errors", []).append(_err(e))
        if not isinstance(e, API_ERROR):
            break
    return None


def _slowed_paper(rec: dict, task: Any, robot: Any, limits: Any, tcp: Any, dyn: Any) -> None:
    """The paper's plan slowed until the oracle finds every limit met (≤ 1 + PAPER_SLACK, at most 3
    rounds; verified when ≤ VIOLATION_TOL)."""
    out: dict[str, Any] = {}
    rec["paper"] = out
    got = _paper_base(task, robot, limits, dyn, out)
    if got is None:
        out["error"] = out["plan_errors"][-1]
        return
    t_used, p1, base = got
    out["duration_unslowed"] = float(base.duration)
    ex, used, key, u = _assess(base, robot, limits, tcp, dyn)
    k = oracle.stretch_needed(ex, limits, tcp, torque=dyn is not None)
    out["worst_unslowed"], out["worst_unslowed_key"], out["k"] = u, key, k
    if not math.isfinite(k):
        out["error"] = {"type": "NoStretch", "message": f"no time stretch makes the paper plan feasible ({key} at {u:.4g})"}
        return
    for attempt in range(3):
        slow, dt, e = _timed(api_plan_paper, api_scaled_task(t_used, k), p1)
        if e is not None:
            out["error"] = _err(e)
            return
        ex_s, used_s, key_s, u_s = _assess(slow, robot, limits, tcp, dyn)
        out.update(duration=float(slow.duration), k=k, worst=u_s, worst_key=key_s, verify_rounds=attempt + 1)
        if u_s <= 1.0 + PAPER_SLACK:
            break
        # The unslowed plan's shortest phases can be too short for 100 kHz to resolve their peaks;
        # slowed, they are resolved: stretch again by what the slowed plan still needs.
        k *= oracle.stretch_needed(ex_s, limits, tcp, torque=dyn is not None) * (1.0 + 1e-9)
        if not math.isfinite(k):
            break
    out["verified"] = bool(out.get("worst", math.inf) <= VIOLATION_TOL)


def run_case(seed: int, index: int, verbose: bool = False) -> dict:  # noqa: C901  (the checks in order)
    t_case = time.perf_counter()
    rec: dict[str, Any] = {"index": index, "seed": seed, "build": api_build(), "failures": [], "notes": []}
    try:
        spec = make_case(seed, index)
    except Exception as e:  # noqa: BLE001
        rec["harness_error"] = _err(e)
        return rec
    rec["spec"] = spec
    robot, task = api_robot(spec["robot"]), api_task(spec["task"])
    limits, tcp, dyn = api_limits(spec["limits"]), api_tcp(spec["tcp"]), api_dynamics(spec["dynamics"])
    rec["case"] = api_task_case(task)

    feas, dt, e = _timed(oracle.position_and_rest_feasible, task, robot, limits, dyn)
    if e is not None:
        rec["feasibility"] = {"error": _err(e)}
        feasible = None
    else:
        rec["feasibility"] = feas.to_dict()
        feasible = bool(feas.feasible)

    res, dt, e = _timed(api_plan_time_optimal, task, robot, limits, tcp, dyn)
    opt: dict[str, Any] = {"wall": dt}
    rec["optimal"] = opt
    refusal = ""
    if e is not None:
        opt["error"] = _err(e)
        if not isinstance(e, API_ERROR):
            _fail(rec, "crash", 1.0, f"{type(e).__name__}: {str(e)[:200]}")
        refusal = f"{type(e).__name__}: {str(e)[:200]}"
    else:
        traj = res.pop("trajectory")
        opt.update(res)
        opt["margins_worst"] = max((m["used"] for m in res["margins"]), default=0.0)
        opt["margins_top"] = sorted(res["margins"], key=lambda m: -m["used"])[:3]
        if feasible is False:
            _fail(rec, "accepted_infeasible", 1.0, f"the oracle: {feas.reason}")
        try:
            ex, used, key, u = _assess(traj, robot, limits, tcp, dyn)
            opt.update(worst=u, worst_key=key, used=used, noise=ex.noise, worst_by=_by_family(used))
            if verbose:
                opt["extremes"] = ex.to_dict()
            if u > VIOLATION_TOL:
                _fail(rec, "limit_violation", u, f"{key} used {u:.6f} at 100 kHz (planner {res['planner']})")
            under, where = _underreport(ex, res["margins"])
            opt["underreport"] = under
            if under > UNDERREPORT_TOL:
                _fail(rec, "extremes_underreported", under, where)
        except Exception as e2:  # noqa: BLE001
            rec["notes"].append(f"oracle resample failed: {type(e2).__name__}: {e2}\n{traceback.format_exc()[-800:]}")
        if opt["margins_worst"] > 1.0 + MARGIN_TOL:
            mw = max(res["margins"], key=lambda m: m["used"])
            _fail(rec, "margin_over", opt["margins_worst"], f"reported {mw['quantity']}[{mw['joint']}].{mw['side']} used {mw['used']:.9f}")
        lb = res["lower_bound"]
        opt["ratio_lower_bound"] = res["duration"] / lb if lb > 0 else math.nan
        if res["duration"] < lb * (1.0 - BOUND_TOL):
            _fail(rec, "below_lower_bound", lb / res["duration"], f"duration {res['duration']:.9g} < lower_bound {lb:.9g}")

    try:
        _slowed_paper(rec, task, robot, limits, tcp, dyn)
    except Exception as e2:  # noqa: BLE001
        rec["paper"] = {"error": _err(e2)}
        rec["notes"].append(f"slowed paper failed in the harness: {traceback.format_exc()[-800:]}")
    pap = rec["paper"]
    if "error" in opt and feasible:
        witness = f"witness: slowed paper plan {pap['duration']:.4g} s verified" if pap.get("verified") else "no verified witness"
        sev = 1.0 + (1.0 / pap["duration"] if pap.get("verified") else 0.0)  # witnessed refusals first, the fastest witness first
        _fail(rec, "refused_feasible", sev, f"{refusal} ({witness})")
    if pap.get("verified") is False:
        rec["notes"].append(f"the slowed paper plan did not verify ({pap.get('worst_key')} at {pap.get('worst'):.6f})")
    if "error" not in opt and pap.get("verified"):
        ratio = opt["duration"] / pap["duration"]
        opt["ratio_paper"] = ratio
        if opt["duration"] > pap["duration"] * (1.0 + DURATION_TOL):
            _fail(
                rec,
                "slower_than_paper",
                ratio,
                f"time-optimal {opt['duration']:.6f} s > slowed paper {pap['duration']:.6f} s (p1 {pap['p1']:.4f}, k {pap['k']:.4f})",
            )
        lb = opt["lower_bound"]
        if pap["duration"] < lb * (1.0 - BOUND_TOL):
            _fail(rec, "paper_below_lower_bound", lb / pap["duration"], f"slowed paper {pap['duration']:.9g} s < lower_bound {lb:.9g} s")

    if "error" in opt:
        rec["batch"] = {"skipped": "single call refused"}
    else:
        out, dt, e = _timed(api_plan_batch_time_optimal, robot, task, limits, tcp, dyn)
        if e is not None:
            rec["batch"] = {"error": _err(e), "wall": dt}
            _fail(rec, "batch_mismatch", math.inf, f"plan_batch raised {type(e).__name__}: {e}")
        else:
            bd, ok, reason = out
            rel = abs(bd - opt["duration"]) / opt["duration"] if ok else math.inf
            rec["batch"] = {"duration": bd, "feasible": ok, "reason": reason, "rel": rel, "wall": dt}
            if not rel <= BATCH_TOL:
                _fail(
                    rec,
                    "batch_mismatch",
                    rel,
                    f"plan_batch {bd:.9g} s (feasible {ok} {reason!r}) vs single {opt['duration']:.9g} s ({opt['planner']})",
                )
    if not verbose:
        opt.pop("used", None)
        opt.pop("margins", None)
    rec["case_wall"] = time.perf_counter() - t_case
    return rec


def _run(args: tuple[int, int]) -> dict:
    seed, index = args
    try:
        return run_case(seed, index)
    except Exception as e:  # noqa: BLE001  (the harness must not lose a case)
        return {"index": index, "seed": seed, "failures": [], "notes": [traceback.format_exc()[-1500:]], "harness_error": _err(e)}


# =================================================================================================
# The summary
# =================================================================================================


def _fmt(x: float | None, spec: str = ".6f") -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def summarize(records: list[dict], seed: int) -> str:  # noqa: C901  (one table)
    opt_ok = [r for r in records if "optimal" in r and "error" not in r["optimal"]]
    refused = [r for r in records if "optimal" in r and "error" in r["optimal"]]
    walls = [r["optimal"]["wall"] for r in records if "optimal" in r]
    count = {k: sum(1 for r in records if any(f["kind"] == k for f in r["failures"])) for k in KINDS}
    exact = [r["optimal"]["margins_worst"] for r in opt_ok]
    dense = [r["optimal"]["worst"] for r in opt_ok if "worst" in r["optimal"]]
    ratios = [r["optimal"]["ratio_lower_bound"] for r in opt_ok if math.isfinite(r["optimal"].get("ratio_lower_bound", math.nan))]
    vs_paper = [r["optimal"]["ratio_paper"] for r in opt_ok if "ratio_paper" in r["optimal"]]
    feas = [r for r in records if r.get("feasibility", {}).get("feasible")]
    verified = [r for r in records if r.get("paper", {}).get("verified")]
    unverified = [r for r in records if r.get("paper", {}).get("verified") is False]
    batch_done = [r for r in records if "rel" in r.get("batch", {})]
    batch_skipped = [r for r in records if r.get("batch", {}).get("skipped")]
    fallback = [r for r in opt_ok if r["optimal"]["planner"] != "time-optimal"]
    harness = [r for r in records if "harness_error" in r or r.get("notes")]

    fams: dict[str, float] = {}
    for r in opt_ok:
        for fam, u in r["optimal"].get("worst_by", {}).items():
            fams[fam] = max(fams.get(fam, -math.inf), u)
    by_family = ", ".join(f"{fam} {u:.6f}" for fam, u in sorted(fams.items())) or "–"

    def worst_of(xs: list[float]) -> str:
        return _fmt(max(xs)) if xs else "–"

    rows = [
        ("cases", f"{len(records)}"),
        ("the planner's grid (`--nodes`)", "default (300)" if NODES is None else f"{NODES} nodes"),
        ("feasible at rest (oracle)", f"{len(feas)}"),
        ("plan_time_optimal returned / refused", f"{len(opt_ok)} / {len(refused)}"),
        ("… of which the paper fallback (`planner` ≠ time-optimal)", f"{len(fallback)}"),
        ("refused feasible", f"{count['refused_feasible']}"),
        ("accepted infeasible", f"{count['accepted_infeasible']}"),
        ("crashes (not a DeltaphError)", f"{count['crash']}"),
        ("worst exact-extremes use (result.margins)", worst_of(exact)),
        ("margins over 1 + 1e-6", f"{count['margin_over']}"),
        ("worst 100 kHz use (oracle, every limit)", worst_of(dense)),
        ("… by kind of limit", by_family),
        ("100 kHz use over 1.005", f"{count['limit_violation']}"),
        ("joint extremes under-reported by > 1e-3 of the limit", f"{count['extremes_underreported']}"),
        ("worst duration / lower_bound", worst_of(ratios)),
        ("median duration / lower_bound", _fmt(statistics.median(ratios)) if ratios else "–"),
        ("duration < lower_bound", f"{count['below_lower_bound']}"),
        ("slowed paper plans verified / not verified", f"{len(verified)} / {len(unverified)}"),
        ("verified slowed paper < lower_bound", f"{count['paper_below_lower_bound']}"),
        ("time-optimal slower than slowed paper", f"{count['slower_than_paper']}"),
        ("worst / median time-optimal ÷ slowed paper", f"{worst_of(vs_paper)} / {_fmt(statistics.median(vs_paper)) if vs_paper else '–'}"),
        ("batch checked / skipped (refused)", f"{len(batch_done)} / {len(batch_skipped)}"),
        ("batch mismatches", f"{count['batch_mismatch']}"),
        ("planning time worst / median (s)", f"{_fmt(max(walls), '.3f')} / {_fmt(statistics.median(walls), '.3f')}" if walls else "–"),
        ("harness errors or notes", f"{len(harness)}"),
    ]
    lines = ["| check | result |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows]
    for kind in KINDS:
        hits = [(f, r) for r in records for f in r["failures"] if f["kind"] == kind]
        if not hits:
            continue
        hits.sort(key=lambda fr: -fr[0]["severity"] if math.isfinite(fr[0]["severity"]) else -math.inf)
        hits.sort(key=lambda fr: 0 if not math.isfinite(fr[0]["severity"]) else 1)
        lines += ["", f"### {kind}: {len(hits)} case(s), the 10 worst", ""]
        for f, r in hits[:10]:
            tags = ",".join(r.get("spec", {}).get("tags", [])) or "-"
            lines.append(
                f"- case {r['index']} [{tags}] severity {_fmt(f['severity'], '.6g')}: {f['detail']}  "
                f"(`python benches/campaign.py --seed {seed} --only {r['index']}`)"
            )
    notes = [(r["index"], n) for r in records for n in r.get("notes", [])] + [
        (r["index"], f"harness error {r['harness_error']}") for r in records if "harness_error" in r
    ]
    if notes:
        lines += ["", f"### harness notes ({len(notes)})", ""] + [f"- case {i}: {n.splitlines()[0][:300]}" for i, n in notes[:10]]
    return "\n".join(lines)


# =================================================================================================
# Main
# =================================================================================================


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=300, help="number of random cases (default 300)")
    ap.add_argument("--seed", type=int, default=1, help="campaign seed (case i uses default_rng([seed, i]))")
    ap.add_argument("--jobs", type=int, default=max(1, (multiprocessing.cpu_count() or 2)), help="worker processes")
    ap.add_argument("--out", default="results.json", help="JSON output, one record per case")
    ap.add_argument("--only", type=int, default=None, help="rerun one case index and print everything about it")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds to wait for any one case's result")
    ap.add_argument("--nodes", type=int, default=None, help="the time-optimal planner's grid (default: its own, 300)")
    args = ap.parse_args(argv)
    if args.nodes is not None:
        global NODES
        NODES = args.nodes
        os.environ["DELTAPH_CAMPAIGN_NODES"] = str(args.nodes)

    if args.only is not None:
        rec = run_case(args.seed, args.only, verbose=True)
        print(json.dumps(_jsonable(rec), indent=2, default=str))
        print()
        print(summarize([rec], args.seed))
        return 1 if rec["failures"] else 0

    t0 = time.perf_counter()
    build_start = api_build(on_disk=True)
    records: list[dict] = []
    jobs = [(args.seed, i) for i in range(args.cases)]
    # spawn, not fork: a forked child of a process whose Rust thread pool had started could deadlock.
    with multiprocessing.get_context("spawn").Pool(args.jobs, maxtasksperchild=50) as pool:
        pending = [(i, pool.apply_async(_run, (job,))) for i, job in enumerate(jobs)]
        for done, (i, ar) in enumerate(pending, 1):
            try:
                rec = ar.get(timeout=args.timeout)
            except multiprocessing.TimeoutError:
                rec = {
                    "index": i,
                    "seed": args.seed,
                    "failures": [],
                    "notes": [f"no result within {args.timeout:g} s"],
                    "harness_error": {"type": "Timeout"},
                }
            records.append(rec)
            if done % 10 == 0 or done == len(jobs):
                bad = sum(1 for r in records if r["failures"])
                print(f"[{done}/{len(jobs)}] {time.perf_counter() - t0:.0f} s, {bad} case(s) with failures", file=sys.stderr, flush=True)
        pool.terminate()
    records.sort(key=lambda r: r["index"])
    builds = sorted({r.get("build", "?") for r in records})
    if api_build(on_disk=True) != build_start:
        print(f"note: deltaph was rebuilt during the run ({build_start} -> {api_build(on_disk=True)})", file=sys.stderr)
    header = {"seed": args.seed, "cases": args.cases, "builds": builds, "records": records}
    Path(args.out).write_text(json.dumps(_jsonable(header), indent=1, default=str))
    print(f"## deltaph time-optimal campaign: {args.cases} cases, seed {args.seed}, {time.perf_counter() - t0:.0f} s\n")
    print(f"Build: {builds[0]}\n" if len(builds) == 1 else f"**The deltaph build changed during the run**: {'; '.join(builds)}\n")
    print(summarize(records, args.seed))
    print(f"\n(records in {args.out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
