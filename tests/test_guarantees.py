"""Limits are a guarantee, no input crashes the process, errors name the argument and fix."""

import math
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph import paper
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent


def readme_task(**change):
    base = dict(
        pick=(-0.140, 0.0, -0.780),
        place=(0.140, 0.0, -0.775),
        clearance_z=-0.750,
        transition=0.020,
        vertical_accel=15.0,
        horizontal_accel=30.0,
    )
    return deltaph.PickPlace(**(base | change))


# --- 1. Joint extremes that cannot miss a peak ------------------------------------------------


def dense_peak_acceleration(traj, robot, per_phase=4000):
    """Peak |θ̈| by brute force: every phase sampled densely on its own."""
    peak = 0.0
    for ph in traj.phases:
        ts = ph.start_time + np.linspace(0.0, ph.duration, per_phase)
        p, v, a = traj.sample(ts)
        _, _, alpha = robot.joint_motion(p, v, a)
        peak = max(peak, float(np.abs(alpha).max()))
    return peak


@pytest.mark.parametrize("change, p1, true_at_least", [(dict(transition=1e-4), 0.5, 14_000.0), ({}, 1000.0, 2.9e8)])
def test_short_phases_do_not_hide_their_peak(robot, change, p1, true_at_least):
    """The cases a tick-sampled search missed: reported 54.6 and 55.8 rad/s² before, true 14,409 and 3.0e8."""
    traj = deltaph.plan(readme_task(**change), p1)
    ex = traj.joint_extremes(robot)
    reported = float(np.maximum(np.abs(ex.max[2]), np.abs(ex.min[2])).max())
    dense = dense_peak_acceleration(traj, robot)
    assert reported >= true_at_least
    assert reported >= dense * (1 - 1e-9)
    assert reported <= dense * (1 + 1e-3)  # the dense grid itself is only this close


def test_optimiser_does_not_approve_a_cycle_that_breaks_a_limit(robot):
    """transition = 1e-4 with an acceleration limit of 300: approved at p1 = 2 before, 781× the limit."""
    task = readme_task(transition=1e-4)
    limits = deltaph.JointLimits(position=1.0, velocity=10.0, acceleration=300.0)
    for method in ("bracket", "interior-point"):
        try:
            res = deltaph.optimize_p1(task, robot, limits, method=method)
        except deltaph.InfeasibleError as e:
            assert "acceleration" in str(e)
            continue
        assert dense_peak_acceleration(res.trajectory, robot) <= 300.0 * (1 + 1e-6)
        assert all(m.ok for m in res.margins)


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-0.15, 0.15),
    w=st.floats(0.01, 0.3),
    lift=st.floats(0.003, 0.05),
    log_m=st.floats(-4.0, -1.3),
    log_p1=st.floats(-2.0, 3.0),
)
def test_margins_equal_dense_sampling(x, w, lift, log_m, log_p1):
    """Python-side check of the guarantee (the Rust property test runs 10^4 tasks)."""
    robot = deltaph.DeltaRobot.paper()
    try:
        task = deltaph.PickPlace(
            pick=(x, 0.0, -0.8),
            place=(x + w, 0.0, -0.79),
            clearance_z=-0.79 + lift,
            transition=10**log_m,
            vertical_accel=15.0,
            horizontal_accel=30.0,
        )
        traj = deltaph.plan(task, 10**log_p1, robot=robot)
    except deltaph.DeltaphError:
        return
    limits = deltaph.JointLimits(position=1.0, velocity=10.0, acceleration=100.0)
    peak = max(m.value for m in traj.margins(robot, limits) if m.quantity == "acceleration" and m.side == "max")
    low = min(m.value for m in traj.margins(robot, limits) if m.quantity == "acceleration" and m.side == "min")
    dense = dense_peak_acceleration(traj, robot, 2000)
    assert max(peak, -low) >= dense * (1 - 1e-9)


def test_p1_must_be_representable(case1, robot):
    with pytest.raises(deltaph.InvalidTaskError, match="p1 = 1e308"):
        deltaph.plan(case1, 1e308)
    limits = deltaph.JointLimits(0.6, 4.0, 70.0)
    with pytest.raises(deltaph.InvalidInputError, match="bounds"):
        deltaph.optimize_p1(case1, robot, limits, bounds=(0.05, 1e308))


# --- 2. No input crashes the process -----------------------------------------------------------


def test_huge_requests_raise_instead_of_aborting(case1, robot):
    traj = deltaph.plan(case1, 0.5)
    with pytest.raises(deltaph.DeltaphError, match="rate_hz"):
        traj.joint_trajectory(robot, 1e9)
    # A rate above 1 MHz is refused everywhere (test_hostile_input); at the highest rate the
    # extremes need no per-tick storage and are just as exact.
    with pytest.raises(deltaph.InvalidInputError, match="rate_hz"):
        traj.joint_extremes(robot, 1e9)
    ex = traj.joint_extremes(robot, 1e6)
    assert np.all(np.isfinite(ex.max))


def test_a_stroke_too_short_is_refused_with_its_fix():
    with pytest.raises(deltaph.InvalidTaskError, match="j1 = clearance_z − pick z"):
        readme_task(pick=(-0.14, 0.0, -0.75 - 1e-12))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda t, r: deltaph.plan(t, 0.5, "0.5"), "p2"),
        (lambda t, r: deltaph.plan(t, True), "p1"),
        (lambda t, r: deltaph.DeltaRobot(True, 0.05, 0.3, 0.8), "base_radius"),
        (lambda t, r: deltaph.optimize_p1(t, r, None), "limits"),
        (lambda t, r: deltaph.optimize_p1(t, None, deltaph.JointLimits(1, 1, 1)), "robot"),
        (lambda t, r: deltaph.plan(t).at_time(np.array([0.1])), "t"),
        (lambda t, r: deltaph.plan(t).joint_trajectory(None), "robot"),
    ],
)
def test_wrong_types_name_the_argument(case1, robot, call, name):
    with pytest.raises(TypeError) as info:
        call(case1, robot)
    assert name in str(info.value)


@pytest.mark.parametrize(
    "make, hint",
    [
        (lambda: deltaph.DeltaRobot(200, 50, 350, 900), "millimetres"),
        (lambda: deltaph.DeltaRobot(1e150, 0.05, 0.3, 0.8), "millimetres"),
        (lambda: deltaph.DeltaRobot(0.15, 0.05, 0.3, 0.8, (90, 210, 330)), "degrees"),
        (lambda: readme_task(pick=(-140.0, 0.0, -780.0)), "millimetres"),
        (lambda: readme_task(clearance_z=0.04), "absolute height"),
    ],
)
def test_unit_mistakes_are_refused_with_a_hint(make, hint):
    with pytest.raises(deltaph.InvalidInputError, match=hint):
        make()


@pytest.mark.slow
def test_position_limits_outside_the_pick_pose_say_so(robot):
    cfg = paper.cell("case2")
    limits = deltaph.JointLimits(position=(1.0, 2.0), velocity=3.0, acceleration=70.0)
    with pytest.raises(deltaph.InfeasibleError, match="pick pose is outside the joint position range"):
        deltaph.optimize_p1(cfg.task, robot, limits)


def test_tiny_rates_and_steps(case1, robot):
    traj = deltaph.plan(case1, 0.5)
    assert len(traj.joint_trajectory(robot, 5e-324)) == 2
    with pytest.raises(deltaph.InvalidInputError, match="dt"):
        traj.stream(robot, 5e-324)
    with pytest.raises(deltaph.InvalidInputError, match="dt"):
        traj.stream(robot, 0.0)


def test_next_into_says_what_is_wrong_with_the_buffer(case1, robot):
    s = deltaph.plan(case1).stream(robot)
    raw = np.zeros(11 * 8 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64)
    with pytest.raises(deltaph.InvalidInputError, match="aligned"):
        s.next_into(unaligned)
    with pytest.raises(deltaph.InvalidInputError, match="contiguous"):
        s.next_into(np.zeros(20)[::2])


def test_joint_trajectory_into_a_buffer_equals_the_fresh_one(case1, robot):
    traj = deltaph.plan(case1)
    js = traj.joint_trajectory(robot, 1000.0)
    buf = np.full((len(js) + 5, 10), np.nan)
    n = traj.joint_trajectory_into(robot, buf, 1000.0)
    assert n == len(js)
    assert np.array_equal(buf[:n, 0], js.t) and np.array_equal(buf[:n, 1:4], js.theta)
    assert np.array_equal(buf[:n, 4:7], js.omega) and np.array_equal(buf[:n, 7:10], js.alpha)
    assert np.isnan(buf[n:]).all()
    with pytest.raises(deltaph.InvalidInputError, match=str(n)):
        traj.joint_trajectory_into(robot, np.zeros((n - 1, 10)), 1000.0)


# --- 3. The CLI never exports what breaks the limits, never prints a traceback ------------------


def one_line_error(r, code=2):
    assert r.returncode == code, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1, r.stderr


GOOD = (ROOT / "examples" / "case2.toml").read_text()


def test_check_exits_3_when_a_limit_is_broken(tmp_path, cli):
    p = tmp_path / "c.toml"
    p.write_text(GOOD.replace('p1 = "auto"', "p1 = 0.9"))
    r = cli("check", p)
    assert r.returncode == 3 and "BROKEN" in r.stdout and "limit margins" in r.stdout
    r = cli("check", ROOT / "examples" / "case1_eq2_mounting.toml")
    assert r.returncode == 3 and "limit margins" in r.stdout and "infeasible" in r.stdout


@pytest.mark.parametrize(
    "text, words",
    [
        (b"\xff\xfe[robot]", "UTF-8"),
        (GOOD.replace("rate_hz = 1000.0", "rate_hz = 1e9").encode(), "optimize.rate_hz"),
        (GOOD.replace('p1 = "auto"', "p1 = -1").encode(), "optimize.p1"),
        (("version = 2\n" + GOOD).encode(), "version = 2 is not supported"),
    ],
)
def test_bad_configs_are_one_line(tmp_path, text, words, cli):
    p = tmp_path / "c.toml"
    p.write_bytes(text)
    r = cli("plan", p)
    one_line_error(r)
    assert words in r.stderr and str(p) in r.stderr


@pytest.mark.parametrize("spec", ["nan:1:0.5", "0:inf:1", "0:1e9:1e-9"])
def test_bad_sweeps_are_one_line(spec, cli):
    one_line_error(cli("sweep", ROOT / "examples" / "case2.toml", "--p1", spec))


def test_outputs_into_a_new_folder_are_written(tmp_path, cli):
    out = tmp_path / "new" / "deeper" / "c.csv"
    r = cli("plan", ROOT / "examples" / "case2.toml", "--csv", out)
    assert r.returncode == 0, r.stderr
    assert out.exists()


def test_sweep_rows_name_each_broken_quantity_once(cli):
    r = cli("sweep", ROOT / "examples" / "case2.toml", "--p1", "1.5:1.5:1")
    row = r.stdout.strip().splitlines()[-1]
    names = row.split("BREAKS ")[1].split(", ")
    assert len(names) == len(set(names))


def test_optimiser_wall_time_is_the_solve_time(case2, robot):
    res = deltaph.optimize_p1(case2, robot, deltaph.JointLimits(0.4, 3.0, 70.0), method="bracket")
    assert 0 < res.wall_time < 5.0 and math.isfinite(res.wall_time)
