"""deltaph side by side with its peers, in one run on one machine; writes BENCHMARKS.md.

    python benches/compare.py            # full run: cargo benches + Python figures, ~3 minutes
    python benches/compare.py --quick --out /tmp/b.md   # tiny sizes, no cargo (the smoke test)

Peers (requirements in benches/requirements.txt, or `pip install ".[bench]"`): ruckig for
planning and sampling a 3-DoF move of the same size, TOPP-RA for the time-optimal
parameterisation of the same geometric path under the same joint limits, and a vectorised NumPy
implementation of the same trajectory and kinematics (benches/numpy_baseline.py).
Every figure is the median over repeated runs; ratios compare figures measured in this run.
"""

from __future__ import annotations

import argparse
import glob
import json
import logging
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import deltaph  # noqa: E402
from deltaph import paper  # noqa: E402
from numpy_baseline import NumpyPlan, joint_motion  # noqa: E402

# The paper's cells, from their one source (deltaph/paper/cells/*.toml).
_CELLS = paper.cells()
CASE1 = _CELLS["case1"].task.to_dict()
CASE2 = _CELLS["case2"].task.to_dict()
_R = _CELLS["case2"].robot
ROBOT = (_R.base_radius, _R.platform_radius, _R.upper_arm, _R.lower_arm)
ALONG_Y = _CELLS["case1"].robot.arm_angles


def per_call(fn, number: int, repeat: int) -> float:
    """Median over `repeat` runs of the mean time of one call (s), `number` calls a run."""
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - t0) / number)
    return statistics.median(runs)


def once(fn, repeat: int) -> float:
    """Median wall time of `fn()` over `repeat` runs (s)."""
    return per_call(fn, 1, repeat)


def machine() -> dict[str, str]:
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions = {"python": platform.python_version(), "numpy": np.__version__, "deltaph": deltaph.__version__}
    for mod in ("scipy", "ruckig", "toppra"):
        try:
            m = __import__(mod)
            versions[mod] = getattr(m, "__version__", "installed")
        except ImportError:
            versions[mod] = "not installed"
    try:
        versions["rustc"] = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        versions["rustc"] = "not found"
    return {"cpu": cpu, "cores": str(os.cpu_count()), "os": platform.platform(), **versions}


def cargo_benches() -> tuple[list[tuple[str, float]], list[str]]:
    """Runs the criterion benches and the worst-case bench; returns (name, median ns) and the
    worst-case lines."""
    env = dict(os.environ, CARGO_TERM_COLOR="never")
    import shutil

    shutil.rmtree(ROOT / "target" / "criterion", ignore_errors=True)  # only this run's benches
    subprocess.run(
        ["cargo", "bench", "--bench", "kinematics", "--bench", "trajectory", "--", "--noplot"],
        cwd=ROOT,
        check=True,
        env=env,
        capture_output=True,
    )
    rows = []
    for path in sorted(glob.glob(str(ROOT / "target" / "criterion" / "*" / "*" / "new" / "estimates.json"))):
        parts = Path(path).parts
        name = f"{parts[-4]}/{parts[-3]}"
        with open(path) as f:
            rows.append((name, json.load(f)["median"]["point_estimate"]))
    out = subprocess.run(["cargo", "bench", "--bench", "worst_case"], cwd=ROOT, check=True, env=env, capture_output=True, text=True).stdout
    return rows, [line for line in out.splitlines() if line.startswith("worst_case/")]


def fmt_t(s: float) -> str:
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.3f} s"


def _long_motion(task: deltaph.PickPlace, n: int) -> deltaph.Trajectory:
    """The paper's plan of ``task`` at p1 = 0.5, or, where n ticks of it would need more than 1 MHz,
    a back-and-forth cycle of it (no dwell) long enough for n ticks at 1 MHz, planned here."""
    ab = deltaph.plan(task, 0.5)
    if (n - 1) / ab.duration <= 1e6:
        return ab
    back = deltaph.plan(deltaph.PickPlace(**(task.to_dict() | {"pick": task.place, "place": task.pick})), 0.5)
    reps = math.ceil((n - 1) / 1e6 / (ab.duration + back.duration))
    return deltaph.cycle_of([ab, back] * reps, 0.0)


def python_side(quick: bool) -> dict:
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    n_call, rep = (200, 3) if quick else (20_000, 7)
    robot = deltaph.DeltaRobot.paper()
    task = deltaph.PickPlace(**CASE1)
    traj = deltaph.plan(task, 0.5)
    vmax = traj.speeds.v_max
    out: dict = {}

    # Planning.
    out["deltaph plan()"] = per_call(lambda: deltaph.plan(task, 0.5), n_call, rep)
    inp = InputParameter(3)
    inp.current_position, inp.target_position = list(CASE1["pick"]), list(CASE1["place"])
    inp.current_velocity = inp.current_acceleration = [0.0, 0.0, 0.0]
    inp.target_velocity = inp.target_acceleration = [0.0, 0.0, 0.0]
    inp.max_velocity = [vmax] * 3
    inp.max_acceleration = [CASE1["horizontal_accel"]] * 3
    inp.max_jerk = [2000.0] * 3
    otg, rtraj = Ruckig(3), Trajectory(3)
    assert otg.calculate(inp, rtraj) in (Result.Working, Result.Finished)
    out["ruckig calculate()"] = per_call(lambda: otg.calculate(inp, rtraj), n_call, rep)
    out["ruckig duration [s]"] = rtraj.duration

    # Sampling, one call each.
    t_mid = 0.5 * traj.duration
    out["deltaph at_time()"] = per_call(lambda: traj.at_time(t_mid), n_call, rep)
    out["ruckig at_time()"] = per_call(lambda: rtraj.at_time(0.5 * rtraj.duration), n_call, rep)
    stream = traj.stream(robot, dt=0.001)
    buf = np.zeros(10)

    def tick():
        if not stream.next_into(buf):
            stream.reset()

    out["deltaph stream tick (next_into)"] = per_call(tick, n_call, rep)
    it = iter(traj.stream(robot, dt=0.001))

    def tick_iter():
        nonlocal it
        try:
            next(it)
        except StopIteration:
            it = iter(traj.stream(robot, dt=0.001))

    out["deltaph stream tick (iterator)"] = per_call(tick_iter, n_call, rep)
    out["deltaph robot.inverse(point)"] = per_call(lambda: robot.inverse((0.01, 0.02, -0.8)), n_call, rep)

    # Batch joint sampling, 10^6 joint states: deltaph in one call vs the NumPy baseline. A rate is
    # at most 1 MHz (what the core accepts), so deltaph samples a back-and-forth cycle of the move
    # long enough for n ticks at 1 MHz; the baseline samples the move itself n times.
    n = 20_000 if quick else 1_000_000
    long = _long_motion(task, n)
    rate = min((n - 1) / long.duration, 1e6)
    out["batch N"] = long.tick_count(rate)
    out["deltaph joint_trajectory (N)"] = once(lambda: long.joint_trajectory(robot, rate), rep)
    owned = np.zeros((out["batch N"], 10))
    owned[:] = 1.0  # pages touched once, as a controller's own buffer would be
    out["deltaph joint_trajectory_into (N)"] = once(lambda: long.joint_trajectory_into(robot, owned, rate), rep)
    npl = NumpyPlan(**CASE1, p1=0.5)
    ts = np.linspace(0.0, traj.duration, out["batch N"])
    params = (*ROBOT, robot.arm_angles)
    out["numpy baseline (N)"] = once(lambda: joint_motion(params, *npl.sample(ts)), rep)
    # Cross-check: the two implementations agree on the move's own 1 MHz ticks.
    js = traj.joint_trajectory(robot, rate)
    th, om, al = joint_motion(params, *npl.sample(np.asarray(js.t)))
    out["baseline max |Δθ̈| [rad/s²]"] = float(np.abs(al - js.alpha).max())

    # Scaling: plan + sample against the number of samples, and against the number of tasks.
    sizes = [100, 1000, 10_000] if quick else [100, 1000, 10_000, 100_000, 1_000_000, 5_000_000]  # one pass: at most 1e7 ticks
    out["scaling samples"] = [
        (k, once(lambda k=k: _long_motion(task, k).joint_trajectory(robot, min((k - 1) / traj.duration, 1e6)), 3)) for k in sizes
    ]
    rng = np.random.default_rng(0)
    counts = [1, 10, 100] if quick else [1, 10, 100, 1000]
    shifts = rng.uniform(-0.05, 0.05, (max(counts), 2))

    def many(k):
        for dx, dy in shifts[:k]:
            t = deltaph.PickPlace(**(CASE1 | dict(pick=(-0.14 + dx, dy, -0.78), place=(0.14 + dx, dy, -0.775))))
            deltaph.plan(t, 0.5).joint_trajectory(robot, 1000.0)

    out["scaling tasks"] = [(k, once(lambda k=k: many(k), 3)) for k in counts]
    return out


def toppra_time(traj, robot, limits) -> tuple[float, float]:
    """(duration, wall time) of TOPP-RA's time-optimal parameterisation of the trajectory's
    geometric path under the joint velocity and acceleration limits (ParametrizeConstAccel)."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    # The door path by arc length (the core's geometry, no timing): TOPP-RA's spline through
    # 1001 evenly spaced points (samples in time crowd at the rest ends, and 3001 points make its
    # spline ring at 801 grid points: it then finds no profile).
    door = traj.task.path()
    s = np.linspace(0.0, door.length, 1001)
    theta = robot.inverse(door.points(s))
    s = s / door.length
    lo, hi = limits.bounds()
    vlim = np.column_stack([lo[1], hi[1]])
    alim = np.column_stack([lo[2], hi[2]])

    def run():
        path = ta.SplineInterpolator(s, theta)
        inst = algo.TOPPRA(
            [constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)],
            path,
            parametrizer="ParametrizeConstAccel",
            gridpoints=np.linspace(0, 1, 801),
        )
        return inst.compute_trajectory(0.0, 0.0)

    wall = once(run, 3)
    return float(run().duration), wall


def optimisation(quick: bool) -> list[dict]:
    rep = 2 if quick else 5
    cells = [
        ("Case 2, eq. (50), arm 1 along +x", _CELLS["case2"].robot, _CELLS["case2"].task, _CELLS["case2"].limits),
        ("Case 1, eq. (49), arm 1 along +y", _CELLS["case1"].robot, _CELLS["case1"].task, _CELLS["case1"].limits),
    ]
    rows = []
    for name, robot, task, limits in cells:
        deltaph.optimize_p1(task, robot, limits, method="bracket")  # warm the imports
        row = {"cell": name}
        for method in ("bracket", "interior-point"):
            res = deltaph.optimize_p1(task, robot, limits, method=method)
            row[method] = (
                res.p1,
                res.duration,
                once(lambda m=method, t=task, r=robot, lim=limits: deltaph.optimize_p1(t, r, lim, method=m), rep),
                res.evaluations,
            )
        # For reference: trust-constr with scipy's own defaults, unscaled barrier.
        plain = deltaph.OptimizeOptions(
            method="interior-point",
            solver_options=dict(initial_barrier_parameter=0.1, initial_barrier_tolerance=0.1, xtol=1e-8, gtol=1e-8, maxiter=1000),
        )
        res = deltaph.optimize_p1(task, robot, limits, options=plain)
        row["interior-point, scipy defaults"] = (
            res.p1,
            res.duration,
            once(lambda t=task, r=robot, lim=limits, o=plain: deltaph.optimize_p1(t, r, lim, options=o), 1),
            res.evaluations,
        )
        try:
            row["toppra"] = toppra_time(row_traj := deltaph.plan(task, row["bracket"][0]), robot, limits)
            row["binding"] = deltaph.margins(row_traj, robot, limits)[0].describe()
        except ImportError:
            row["toppra"] = None
        rows.append(row)
    return rows


def report(m: dict, cargo: tuple | None, py: dict, opt: list[dict], quick: bool) -> str:
    L = ["# Benchmarks", ""]
    L.append(
        "Written by `python benches/compare.py`"
        + (" --quick (tiny sizes: not representative)" if quick else "")
        + f" on {time.strftime('%Y-%m-%d')}."
    )
    L.append("Every figure is a median over repeated runs on this machine; peers were measured in the same run.")
    L.append("The machine is a shared 2-core VM: medians are stable to ~10 %, maxima are the OS's, not the code's.")
    L += ["", "## Machine", "", "| | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in m.items()]
    if cargo is not None:
        rows, worst = cargo
        targets = {
            "kinematics/inverse": "≤ 60 ns",
            "kinematics/joint_motion": "≤ 150 ns",
            "trajectory/plan": "≤ 1 µs",
            "trajectory/joint_sample_servo_tick": "≤ 250 ns",
        }
        L += ["", "## Rust core (criterion, `cargo bench`), per call", "", "| bench | median | target |", "|---|---|---|"]
        L += [f"| {n} | {fmt_t(v * 1e-9)} | {targets.get(n, '')} |" for n, v in rows]
        L += (
            [
                "",
                "Worst case over 10^6 consecutive calls (`cargo bench --bench worst_case`, 1 kHz stream looping over the cycle, timer cost subtracted):",
                "",
                "```",
            ]
            + worst
            + ["```"]
        )
    L += ["", "## Targets of the issues", "", "| target | measured | met |", "|---|---|---|"]
    checks = []
    if cargo is not None:
        med = dict(cargo[0])
        checks += [
            ("Rust `inverse` (all three arms) ≤ 60 ns", med.get("kinematics/inverse", math.nan) * 1e-9, 60e-9),
            ("Rust `joint_motion` (θ, θ̇, θ̈) ≤ 150 ns", med.get("kinematics/joint_motion", math.nan) * 1e-9, 150e-9),
            ("Rust `plan` ≤ 1 µs", med.get("trajectory/plan", math.nan) * 1e-9, 1e-6),
            (
                "Rust joint-space sample (at_time + joint_motion) ≤ 250 ns",
                med.get("trajectory/joint_sample_servo_tick", math.nan) * 1e-9,
                250e-9,
            ),
        ]
    N = py["batch N"]
    checks += [
        (
            f"Python: {N:,} joint samples in one call ≤ 0.3 s"
            if N >= 1_000_000
            else f"Python: {N:,} joint samples (quick run; target is 10^6 in ≤ 0.3 s)",
            py["deltaph joint_trajectory (N)"],
            0.3 * N / 1e6,
        ),
        ("Python: a stream tick ≤ 1 µs", py["deltaph stream tick (next_into)"], 1e-6),
        ("Python: `plan()` no slower than ruckig `calculate()`", py["deltaph plan()"], py["ruckig calculate()"]),
        ("Python: a stream tick no slower than ruckig `at_time()`", py["deltaph stream tick (next_into)"], py["ruckig at_time()"]),
        ("Python: an iterator stream tick no slower than ruckig `at_time()`", py["deltaph stream tick (iterator)"], py["ruckig at_time()"]),
    ]
    for name, got, bound in checks:
        L.append(f"| {name} | {fmt_t(got)} (bound {fmt_t(bound)}) | {'yes' if got <= bound else '**no**'} |")
    speedup = py["numpy baseline (N)"] / py["deltaph joint_trajectory (N)"]
    L.append(f"| batch joint sampling ≥ 20× the NumPy baseline | {speedup:.1f}× | {'yes' if speedup >= 20 else '**no**'} |")
    for r in opt:
        sp = r["interior-point"][2] / r["bracket"][2]
        L.append(f"| bracket ≥ 10× faster than interior-point, {r['cell']} | {sp:.1f}× | {'yes' if sp >= 10 else '**no**'} |")
        L.append(
            f"| both methods agree to 1e-3 in p1, {r['cell']} | {abs(r['bracket'][0] - r['interior-point'][0]):.1e} | {'yes' if abs(r['bracket'][0] - r['interior-point'][0]) < 1e-3 else '**no**'} |"
        )
    L += ["", "## From Python, per call", "", "| operation | deltaph | peer | ratio (peer / deltaph) |", "|---|---|---|---|"]
    L.append(
        f"| plan a cycle | {fmt_t(py['deltaph plan()'])} `plan()` | {fmt_t(py['ruckig calculate()'])} ruckig `calculate()` (3-DoF move A→G) | {py['ruckig calculate()'] / py['deltaph plan()']:.1f}× |"
    )
    L.append(
        f"| one sample | {fmt_t(py['deltaph at_time()'])} `at_time()` | {fmt_t(py['ruckig at_time()'])} ruckig `at_time()` | {py['ruckig at_time()'] / py['deltaph at_time()']:.1f}× |"
    )
    L.append(
        f"| one servo tick, joint space | {fmt_t(py['deltaph stream tick (next_into)'])} `stream.next_into(buf)` | {fmt_t(py['ruckig at_time()'])} ruckig `at_time()` (Cartesian only) | {py['ruckig at_time()'] / py['deltaph stream tick (next_into)']:.1f}× |"
    )
    L.append(f"| one inverse kinematics | {fmt_t(py['deltaph robot.inverse(point)'])} `robot.inverse(p)` | | |")
    N = py["batch N"]
    L.extend(
        [
            f"| one servo tick, iterating the stream | {fmt_t(py['deltaph stream tick (iterator)'])} `for tick in stream` | {fmt_t(py['ruckig at_time()'])} ruckig `at_time()` | {py['ruckig at_time()'] / py['deltaph stream tick (iterator)']:.1f}× |",
            f"| {N:,} joint states (θ, θ̇, θ̈) | {fmt_t(py['deltaph joint_trajectory (N)'])} `joint_trajectory` | {fmt_t(py['numpy baseline (N)'])} NumPy baseline (benches/numpy_baseline.py) | {py['numpy baseline (N)'] / py['deltaph joint_trajectory (N)']:.1f}× |",
            f"| {N:,} joint states into an owned buffer | {fmt_t(py['deltaph joint_trajectory_into (N)'])} `joint_trajectory_into` | {fmt_t(py['numpy baseline (N)'])} NumPy baseline | {py['numpy baseline (N)'] / py['deltaph joint_trajectory_into (N)']:.1f}× |",
        ]
    )
    L += [
        "",
        f"ruckig's move (v_max = V_max of the plan, a_max = horizontal_accel, j_max = 2000 m/s³) takes {py['ruckig duration [s]']:.4f} s; ruckig plans a straight line, deltaph the door path around the clearance line: the figures compare cost, not motion.",
        f"The NumPy baseline is an independent implementation; it agrees with deltaph to {py['baseline max |Δθ̈| [rad/s²]']:.1e} rad/s² in θ̈ over the batch.",
    ]
    L += ["", "## Scaling (from Python)", "", "| samples | plan + joint_trajectory | per sample |", "|---|---|---|"]
    L += [f"| {k:,} | {fmt_t(t)} | {fmt_t(t / k)} |" for k, t in py["scaling samples"]]
    L += ["", "| tasks (Python loop, no batch planner) | plan + 1 kHz joint_trajectory each | per task |", "|---|---|---|"]
    L += [f"| {k:,} | {fmt_t(t)} | {fmt_t(t / k)} |" for k, t in py["scaling tasks"]]
    L += [
        "",
        "## Optimisation of p1 against TOPP-RA",
        "",
        "| cell | method | p1 | T_all | wall time | cycle evaluations |",
        "|---|---|---|---|---|---|",
    ]
    for r in opt:
        for method in ("bracket", "interior-point", "interior-point, scipy defaults"):
            p1, T, wall, ev = r[method]
            L.append(f"| {r['cell']} | {method} | {p1:.5f} | {T:.5f} s | {fmt_t(wall)} | {ev} |")
        if r.get("toppra"):
            T, wall = r["toppra"]
            L.append(f"| {r['cell']} | TOPP-RA (ParametrizeConstAccel) | | {T:.5f} s | {fmt_t(wall)} | |")
    L += [
        "",
        "| cell | bracket speed-up over interior-point | deltaph T_all / TOPP-RA T_all | binding limit at the optimum |",
        "|---|---|---|---|",
    ]
    for r in opt:
        ratio = f"{r['bracket'][1] / r['toppra'][0]:.3f}" if r.get("toppra") else "n/a"
        L.append(f"| {r['cell']} | {r['interior-point'][2] / r['bracket'][2]:.1f}× | {ratio} | {r.get('binding', '')} |")
    L += [
        "",
        "TOPP-RA parameterises the same geometric path (sampled from the planned trajectory, arc-length parameterised, cubic spline in joint space) under the same joint velocity and acceleration limits; its cycle time is, to its grid's accuracy (0.3 % here, see the time-optimal section), the shortest without a jerk limit for that path. deltaph keeps the paper's polynomial speed laws (smooth, zero acceleration at the phase ends) and pays for that in time.",
    ]
    changes = HERE / "changes.md"  # the hand-written sections (targets, studies): kept as they are
    if changes.exists():
        L += ["", changes.read_text(encoding="utf-8").strip()]
    return "\n".join(L) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="tiny sizes, no cargo benches (a smoke test)")
    ap.add_argument("--out", type=Path, default=ROOT / "BENCHMARKS.md")
    ap.add_argument("--no-cargo", action="store_true", help="skip the Rust criterion benches")
    args = ap.parse_args()
    m = machine()
    cargo = None if (args.quick or args.no_cargo) else cargo_benches()
    py = python_side(args.quick)
    opt = optimisation(args.quick)
    text = report(m, cargo, py, opt, args.quick)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
