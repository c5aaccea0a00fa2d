"""Keeps benches/compare.py working (tiny sizes, no cargo) and cross-checks deltaph against the
independent NumPy implementation in benches/numpy_baseline.py. No timing is asserted."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import deltaph
import numpy as np
import pytest

BENCHES = Path(__file__).resolve().parent.parent / "benches"


def _baseline():
    spec = importlib.util.spec_from_file_location("numpy_baseline", BENCHES / "numpy_baseline.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("p1", [0.0, 0.5, 1.4])
def test_independent_numpy_implementation_agrees(p1):
    nb = _baseline()
    robot = deltaph.DeltaRobot(0.15, 0.051, 0.325, 0.8, (0.3, 2.4, 4.5))
    for kw in (
        dict(
            pick=(-0.14, 0.02, -0.78),
            place=(0.12, -0.05, -0.775),
            clearance_z=-0.75,
            transition=0.02,
            vertical_accel=15.0,
            horizontal_accel=30.0,
        ),
        dict(
            pick=(-0.025, 0.0, -0.78),
            place=(0.02, 0.01, -0.76),
            clearance_z=-0.75,
            transition=0.03,
            vertical_accel=12.0,
            horizontal_accel=30.0,
        ),
    ):
        tr = deltaph.plan(deltaph.PickPlace(**kw), p1)
        npl = nb.NumpyPlan(**kw, p1=p1)
        assert npl.duration == pytest.approx(tr.duration, rel=1e-14)
        t = np.linspace(0.0, tr.duration, 5001)
        for mine, theirs in zip(tr.sample(t), npl.sample(t), strict=False):
            assert np.allclose(mine, theirs, rtol=1e-9, atol=1e-9)
        js = tr.joint_trajectory(robot, 2000.0)
        th, om, al = nb.joint_motion(
            (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.lower_arm, robot.arm_angles), *npl.sample(np.asarray(js.t))
        )
        assert np.allclose(js.theta, th, atol=1e-12) and np.allclose(js.omega, om, atol=1e-9) and np.allclose(js.alpha, al, atol=1e-7)


def test_parallel_batches_equal_serial_ones():
    """Batches large enough to be split across threads give the same rows as small ones."""
    robot = deltaph.DeltaRobot.paper()
    tr = deltaph.plan(
        deltaph.PickPlace(
            pick=(-0.14, 0.0, -0.78),
            place=(0.14, 0.0, -0.775),
            clearance_z=-0.75,
            transition=0.02,
            vertical_accel=15.0,
            horizontal_accel=30.0,
        ),
        0.5,
    )
    big = tr.joint_trajectory(robot, 200_000.0)
    assert len(big) > 80_000
    for k in (0, 1, 20_000, 40_001, len(big) - 1):
        th, om, al = robot.joint_motion(*tr.at_time(float(big.t[k])))
        assert np.allclose(big.theta[k], th, atol=1e-14) and np.allclose(big.alpha[k], al, atol=1e-9)
    P, V, A = tr.sample(big.t)
    small = tr.sample(big.t[40_000:40_010])
    assert np.array_equal(P[40_000:40_010], small[0])
    theta = robot.inverse(P)
    assert np.array_equal(theta[-5:], robot.inverse(P[-5:]))


@pytest.mark.slow
def test_compare_quick(tmp_path):
    pytest.importorskip("ruckig")
    pytest.importorskip("toppra")
    out = tmp_path / "b.md"
    r = subprocess.run(
        [sys.executable, str(BENCHES / "compare.py"), "--quick", "--out", str(out)], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    for needle in ("## Machine", "ruckig", "TOPP-RA", "NumPy baseline", "## Scaling"):
        assert needle in text


@pytest.mark.slow
def test_dynamics_study_runs_and_the_time_optimal_planner_keeps_up():
    """benches/dynamics_study.py runs; in every payload row the time-optimal move is at most the
    paper's, and with mujoco the feed-forward beats PD alone by 5x."""
    r = subprocess.run([sys.executable, str(BENCHES / "dynamics_study.py")], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = [line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| ") and "payload" not in line]
    payload_rows = [c for c in rows if len(c) == 7]
    assert len(payload_rows) == 17
    for c in payload_rows:
        if c[1].strip() != "infeasible":
            assert float(c[4]) <= float(c[1])
    for c in (c for c in rows if len(c) == 10 and c[0].strip() != "cell"):
        assert float(c[5].strip().rstrip("×")) >= 5.0
