"""The planned trajectory through the Python API, checked against the paper's closed forms."""

import math

import deltaph
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

S2 = math.sqrt(2)
C36 = 36 - 6 * S2 + math.sqrt(19 - 6 * S2)


def eq44(task, p1, p2):
    w, m1, j1, j2, a1, a3 = task.horizontal_distance, task.transition, task.j1, task.j2, task.vertical_accel, task.horizontal_accel
    root = math.sqrt(4 * a3 / 3 * (w / 2 - m1) + 2 * a1 * (j1 + j2) / 3)
    shift = (j2 - j1) * a1 / (2 * a3)
    return (
        math.sqrt(3 * j1 / a1)
        + math.sqrt(3 * j2 / a1)
        + m1 / 17 * C36 / (7 / 15 + 8 / 15 * p1) * math.sqrt(3 / (4 * j1 * a1))
        + 2 * (shift + w / 2 - m1) / (math.sqrt(4 * a1 * j1 / 3) + root)
        + 2 * (w / 2 - m1 - shift) / (math.sqrt(4 * a1 * j2 / 3) + root)
        + m1 / 17 * C36 / (7 / 15 + 8 / 15 * p2) * math.sqrt(3 / (4 * j2 * a1))
    )


def eq47(task, p1):
    w, m1, j1, j2, a1 = task.horizontal_distance, task.transition, task.j1, task.j2, task.vertical_accel
    vb = math.sqrt(4 * a1 * (j1 + m1 - w / 2) / 3)
    return 2 / vb * (j1 + j2 + 2 * m1 - w) + w / 17 * C36 / ((7 / 15 + 8 / 15 * p1) * vb)


def test_paper_cases_match_the_closed_forms(case1, case2):
    for p1 in (0.1, 0.5, 0.9, 1.7):
        t1 = deltaph.plan(case1, p1)
        assert t1.case == 1 and len(t1.phases) == 6
        assert t1.duration == pytest.approx(eq44(case1, p1, p1), rel=1e-13)
        assert t1.path_length == pytest.approx(0.030 + 0.025 + 0.280 + 2 / 17 * 0.020 * (19 - 6 * S2 + math.sqrt(19 - 6 * S2)), rel=1e-13)
        t2 = deltaph.plan(case2, p1)
        assert t2.case == 2 and [p.name for p in t2.phases] == ["1 A-B", "2 B-C", "5 E-F", "6 F-G"]
        assert t2.duration == pytest.approx(eq47(case2, p1), rel=1e-13)
    # p2 is independent of p1 (eq. 44's last term).
    assert deltaph.plan(case1, 0.5, 1.2).duration == pytest.approx(eq44(case1, 0.5, 1.2), rel=1e-13)


def test_phase_structure_case1(case1):
    tr = deltaph.plan(case1, 0.5)
    vb, vf, _vmax = tr.speeds.v_b, tr.speeds.v_f, tr.speeds.v_max
    assert vb == pytest.approx(math.sqrt(4 * 15 * 0.030 / 3)) and vf == pytest.approx(math.sqrt(4 * 15 * 0.025 / 3))
    wk1, wk2 = tr.top_split
    assert wk1 + wk2 == pytest.approx(0.280 - 2 * 0.020)
    assert wk1 == pytest.approx(0.120 + 15 * (0.025 - 0.030) / 60)
    # The peak accelerations of the straight phases are the task's (a1max, a3max, eq. before 44).
    ph = tr.phases
    for k, a_max in ((0, 15.0), (2, 30.0), (3, 30.0), (5, 15.0)):
        mid = ph[k].start_time + ph[k].duration / 2
        _, _, a = tr.at_time(mid)
        assert np.linalg.norm(a) == pytest.approx(a_max, rel=1e-9)
    # Phase records chain end to end.
    for a, b in zip(ph, ph[1:], strict=False):
        assert b.start_time == pytest.approx(a.start_time + a.duration, rel=1e-15)
        assert np.allclose(a.end_point, b.start_point, atol=1e-15)
        assert a.end_speed == pytest.approx(b.start_speed, rel=1e-12)
    assert ph[1].kind == "ph" and ph[2].kind == "line"
    assert ph[1].end_point[2] == pytest.approx(-0.750 + 0.020)  # the top runs m above HL


def test_case2_geometry(case2):
    tr = deltaph.plan(case2, 0.5)
    ph = tr.phases
    assert ph[0].length == pytest.approx(0.030 + 0.030 - 0.025)  # j1 + m1 − w/2
    assert ph[3].length == pytest.approx(0.025 + 0.030 - 0.025)
    assert ph[1].end_point == pytest.approx((0.0, 0.0, -0.720))  # the curves meet at the top
    assert ph[1].length == pytest.approx(0.050 + 0.050 / 34 * (2 - 6 * S2 + math.sqrt(19 - 6 * S2)), rel=1e-13)


def test_ph_arc_length_against_adaptive_quadrature(case1):
    tr = deltaph.plan(case1, 0.5)
    ph = tr.phases[1]
    t0, T = ph.start_time, ph.duration
    # Speed |v(t)| along the phase integrates to the curve's length; positions trace the curve.
    val, err = quad(lambda t: np.linalg.norm(tr.at_time(t)[1]), t0, t0 + T, epsabs=1e-14, epsrel=1e-13, limit=200)
    assert val == pytest.approx(ph.length, rel=1e-10)
    ts = np.linspace(t0, t0 + T, 20001)
    P, _, _ = tr.sample(ts)
    chord = np.linalg.norm(np.diff(P, axis=0), axis=1).sum()
    assert chord == pytest.approx(ph.length, rel=1e-8)


def test_at_time_outside_and_nan(case1):
    tr = deltaph.plan(case1, 0.5)
    p, v, a = tr.at_time(-1.0)
    assert np.array_equal(p, case1.pick) and not v.any() and not a.any()
    p, v, a = tr.at_time(tr.duration + 5)
    assert np.array_equal(p, case1.place) and not v.any() and not a.any()
    with pytest.raises(deltaph.InvalidInputError, match="NaN"):
        tr.at_time(math.nan)
    with pytest.raises(deltaph.InvalidInputError, match="NaN"):
        tr.sample([0.1, math.nan])


def test_sample_matches_at_time(case1):
    tr = deltaph.plan(case1, 0.7)
    ts = np.random.default_rng(0).uniform(-0.1, tr.duration + 0.1, 500)
    P, V, A = tr.sample(ts)
    strided = tr.sample(ts[::3])  # a strided view, read in place
    assert np.allclose(strided[0], P[::3], rtol=0, atol=1e-14) and np.allclose(strided[2], A[::3], rtol=1e-10, atol=1e-10)
    assert np.allclose(tr.sample(list(ts[:7]))[1], V[:7], rtol=1e-12, atol=1e-14)
    for k in range(0, 500, 37):
        p, v, a = tr.at_time(ts[k])
        assert np.array_equal(P[k], p) or np.allclose(P[k], p, rtol=0, atol=1e-15)
        assert np.allclose(V[k], v, rtol=1e-12, atol=1e-14) and np.allclose(A[k], a, rtol=1e-10, atol=1e-10)


@pytest.fixture
def sampled(case2, robot):
    tr = deltaph.plan(case2, 0.5)
    return tr, tr.joint_trajectory(robot, rate_hz=1000.0), math.ceil(tr.duration * 1000) + 1


def test_joint_trajectory_has_the_tick_count_rows(sampled):
    tr, js, n = sampled
    assert len(js) == n == tr.tick_count(1000.0)
    assert js.t.shape == (n,) and js.theta.shape == js.omega.shape == js.alpha.shape == (n, 3)
    assert js.t[-1] >= tr.duration > js.t[-2]


def test_joint_trajectory_is_the_kinematics_of_the_cartesian_samples(sampled, robot):
    tr, js, _ = sampled
    P, V, A = tr.sample(js.t)
    th, om, al = robot.joint_motion(P, V, A)
    assert np.allclose(js.theta, th, atol=1e-14) and np.allclose(js.omega, om, atol=1e-10) and np.allclose(js.alpha, al, atol=1e-7)


def test_iterating_the_stream_gives_the_joint_trajectory(sampled, robot):
    tr, js, n = sampled
    rows = list(tr.stream(robot, dt=0.001))
    assert len(rows) == n
    t, th0, om0, al0 = rows[5]
    assert t == pytest.approx(js.t[5], rel=1e-15) and np.allclose(th0, js.theta[5]) and np.allclose(al0, js.alpha[5], atol=1e-7)


def test_next_into_gives_the_joint_trajectory_and_resets(sampled, robot):
    tr, js, n = sampled
    s = tr.stream(robot, dt=0.001)
    buf = np.zeros(10)
    k = 0
    while s.next_into(buf):
        assert buf[0] == pytest.approx(js.t[k], rel=1e-15, abs=1e-18)
        assert np.allclose(buf[1:4], js.theta[k], atol=1e-14) and np.allclose(buf[7:10], js.alpha[k], atol=1e-7)
        k += 1
    assert k == n and s.remaining == 0
    s.reset()
    assert s.tick == 0 and s.next_into(buf) and buf[0] == 0.0


def test_next_into_refuses_a_wrong_buffer(sampled, robot):
    tr, _, _ = sampled
    s = tr.stream(robot, dt=0.001)
    with pytest.raises(deltaph.InvalidInputError, match="10"):
        s.next_into(np.zeros(4))
    with pytest.raises(deltaph.InvalidInputError, match="float64"):
        s.next_into(np.zeros(10, dtype=np.float32))
    with pytest.raises(deltaph.InvalidInputError, match="contiguous"):
        s.next_into(np.zeros(20)[::2])
    with pytest.raises(deltaph.InvalidInputError):
        s.next_into([0.0] * 10)
    frozen = np.zeros(10)
    frozen.flags.writeable = False
    with pytest.raises(deltaph.InvalidInputError, match="read-only"):
        s.next_into(frozen)
    assert not frozen.any()
    with pytest.raises(deltaph.InvalidInputError, match="dt"):
        tr.stream(robot, dt=0.0)


def test_joint_travel_eq48():
    th = np.array([[0.0, 1.0, 2.0], [0.5, 0.5, 2.0], [0.2, 1.5, 2.0]])
    assert deltaph.joint_travel(th) == pytest.approx(0.5 + 0.3 + 0.5 + 1.0)
    with pytest.raises(deltaph.InvalidInputError):
        deltaph.joint_travel(np.zeros((3, 2)))


def test_paper_case1_joint1_velocity_near_4_13(case1, robot):
    """The independent cross-check of the paper's Case 1 cell: joint 1 peaks near 4.13 rad/s in the horizontal phases."""
    tr = deltaph.plan(case1, 0.5)
    ex = tr.joint_extremes(robot)
    assert ex.min[1, 0] == pytest.approx(-4.133, abs=0.005)
    assert tr.phases[tr.phase_index(ex.t_min[1, 0])].name in ("3 C-D", "4 D-E")


def test_extremes_bound_a_dense_sampling(case1, robot):
    tr = deltaph.plan(case1, 0.9)
    ex = tr.joint_extremes(robot, rate_hz=1000.0)
    js = tr.joint_trajectory(robot, rate_hz=100_000.0)
    for q, arr in enumerate((js.theta, js.omega, js.alpha)):
        assert np.all(arr.max(axis=0) <= ex.max[q] + 1e-9)
        assert np.all(arr.min(axis=0) >= ex.min[q] - 1e-9)
        # and are attained: the refined extreme is not far above the dense one
        assert np.all(ex.max[q] - arr.max(axis=0) < 1e-3 * (1 + np.abs(arr).max()))


def test_invalid_tasks(robot):
    good = dict(
        pick=(0.0, 0.0, -0.80), place=(0.1, 0.0, -0.80), clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0
    )
    cases = [
        (dict(pick=(0.0, 0.0, -0.75)), "at or above the clearance line"),
        (dict(place=(0.1, 0.0, -0.70)), "place z"),
        (dict(place=(0.0, 0.0, -0.79)), "same horizontal position"),
        (dict(transition=0.0), "transition"),
        (dict(vertical_accel=-1.0), "vertical_accel"),
        (dict(horizontal_accel=math.nan), "horizontal_accel"),
        (dict(clearance_z=math.inf), "clearance_z"),
        (dict(pick=(math.nan, 0.0, -0.8)), "pick"),
    ]
    for change, msg in cases:
        with pytest.raises(deltaph.InvalidTaskError, match=msg):
            deltaph.PickPlace(**(good | change))
    task = deltaph.PickPlace(**good)
    with pytest.raises(deltaph.InvalidTaskError, match=r"p1 = -0\.2.*minimum V·p1 at Φ = 1/2"):
        deltaph.plan(task, -0.2)
    with pytest.raises(deltaph.InvalidTaskError, match="p2"):
        deltaph.plan(task, 0.5, math.inf)
    short = deltaph.PickPlace(**(good | dict(place=(0.1, 0.0, -0.76), horizontal_accel=0.5)))
    with pytest.raises(deltaph.InvalidTaskError, match="raise horizontal_accel to at least"):
        deltaph.plan(short, 0.5)
    far = deltaph.PickPlace(**(good | dict(place=(0.9, 0.0, -0.8))))
    with pytest.raises(deltaph.UnreachableError, match=r"the place point is out of reach.*point \(0\.9, 0, -0\.8\).*at t = .* s"):
        deltaph.plan(far, 0.5, robot=robot)
    deltaph.plan(far, 0.5)  # without a robot it is only geometry


tasks = st.builds(
    lambda a, g, lift, m, a1, a3: (a, g, max(a[2], g[2]) + lift, m, a1, a3),
    st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.85, -0.7)),
    st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.85, -0.7)),
    st.floats(0.002, 0.05),
    st.floats(0.003, 0.04),
    st.floats(2.0, 30.0),
    st.floats(2.0, 60.0),
)


@settings(max_examples=300, deadline=None)
@given(tasks, st.floats(0.0, 2.0))
def test_random_tasks_in_the_workspace(spec, p1):
    robot = deltaph.DeltaRobot.paper()
    a, g, zc, m, a1, a3 = spec
    try:
        task = deltaph.PickPlace(pick=a, place=g, clearance_z=zc, transition=m, vertical_accel=a1, horizontal_accel=a3)
        tr = deltaph.plan(task, p1)
    except deltaph.InvalidTaskError as e:
        assert "same horizontal position" in str(e) or "raise horizontal_accel" in str(e)
        return
    expected = eq44(task, p1, p1) if tr.case == 1 else eq47(task, p1)
    assert tr.duration == pytest.approx(expected, rel=1e-12)
    ts = np.linspace(0, tr.duration, 800)
    P, V, A = tr.sample(ts)
    assert np.all(np.isfinite(P)) and np.all(np.isfinite(V)) and np.all(np.isfinite(A))
    assert np.array_equal(P[-1], g) and not V[-1].any()
    # Between the two vertical strokes the path never dips below HL.
    up, down = tr.phases[1].start_time, tr.phases[-1].start_time
    inside = (ts >= up) & (ts <= down)
    assert np.all(P[inside, 2] >= zc - 1e-12)
    # And it stays between the verticals through A and G.
    d = (np.array(g[:2]) - np.array(a[:2])) / task.horizontal_distance
    xi = (P[:, :2] - np.array(a[:2])) @ d
    assert xi.min() >= -1e-12 and xi.max() <= task.horizontal_distance + 1e-12
    js = tr.joint_trajectory(robot, 1000.0)
    assert np.all(np.isfinite(js.alpha))


wild = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=500, deadline=None)
@given(st.tuples(wild, wild, wild), st.tuples(wild, wild, wild), wild, wild, wild, wild, wild, wild, wild)
def test_any_numbers_give_a_plan_or_a_typed_error(a, g, zc, m, a1, a3, p1, t, rate):
    """No input panics, hangs or leaks a NaN: either a typed error or finite output."""
    try:
        task = deltaph.PickPlace(pick=a, place=g, clearance_z=zc, transition=m, vertical_accel=a1, horizontal_accel=a3)
        tr = deltaph.plan(task, p1)
    except deltaph.DeltaphError:
        return
    assert math.isfinite(tr.duration) and tr.duration > 0
    try:
        p, v, acc = tr.at_time(t)
    except deltaph.InvalidInputError:
        assert math.isnan(t)
    else:
        assert np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(acc))
    try:
        n = tr.tick_count(rate)
    except deltaph.InvalidInputError:
        return
    assert n >= 1
    if n <= 20_000:
        robot = deltaph.DeltaRobot.paper()
        try:
            js = tr.joint_trajectory(robot, rate)
            s = tr.stream(robot, dt=1.0 / rate)
        except deltaph.DeltaphError:
            return
        assert len(js) == n == len(s) and np.all(np.isfinite(js.alpha))
