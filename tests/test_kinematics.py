"""Kinematics through the Python API: round trips, loop closure, FD cross-checks, typed errors."""

import math

import deltaph
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st


def elbows(robot, theta):
    """Elbow positions e_i + r_f u_i (eq. 1-2), computed here independently of the core."""
    phi = np.array(robot.arm_angles)
    d = robot.base_radius - robot.platform_radius
    rf = robot.upper_arm
    th = np.asarray(theta)
    return np.stack([(d + rf * np.cos(th)) * np.cos(phi), (d + rf * np.cos(th)) * np.sin(phi), -rf * np.sin(th)], axis=-1)


def test_paper_home_pose(robot):
    th = robot.inverse(np.array([0.0, 0.0, -0.78]))
    assert th.shape == (3,)
    assert np.allclose(th, 0.29, atol=0.01)
    # All arms equal by symmetry; the loop closes.
    assert np.ptp(th) < 1e-14
    assert np.allclose(np.linalg.norm(np.array([0, 0, -0.78]) - elbows(robot, th), axis=1), robot.lower_arm, atol=1e-14)


def test_batch_round_trip_10000_points(robot):
    rng = np.random.default_rng(1)
    theta = rng.uniform(-0.3, 1.1, size=(10_000, 3))
    p = robot.forward(theta)
    assert p.shape == (10_000, 3) and p.dtype == np.float64
    back = robot.inverse(p)
    assert np.abs(back - theta).max() < 1e-12
    assert np.abs(robot.forward(back) - p).max() < 1e-12
    # Loop closure |p − e_i − r_f u_i| = r_e for every arm of every sample.
    dist = np.linalg.norm(p[:, None, :] - elbows(robot, back), axis=2)
    assert np.abs(dist - robot.lower_arm).max() < 1e-12


@settings(max_examples=300, deadline=None)
@given(
    st.floats(-0.3, 1.1),
    st.floats(-0.3, 1.1),
    st.floats(-0.3, 1.1),
    st.floats(0.0, 2 * math.pi),
)
def test_round_trip_any_mounting(a, b, c, rot):
    tau = 2 * math.pi
    robot = deltaph.DeltaRobot(0.15, 0.051, 0.325, 0.8, (rot % tau, (rot + tau / 3) % tau, (rot + 2 * tau / 3) % tau))
    theta = np.array([a, b, c])
    p = robot.forward(theta)
    assert np.abs(robot.inverse(p) - theta).max() < 1e-12


def test_inputs_accept_lists_and_strided_arrays(robot):
    p = np.array([[0.05, -0.02, -0.8], [0.0, 0.1, -0.75]])
    ref = robot.inverse(p)
    assert np.array_equal(robot.inverse(p.tolist()), ref)
    assert np.array_equal(robot.inverse(tuple(p[0])), ref[0])
    wide = np.zeros((2, 6))
    wide[:, ::2] = p
    assert np.array_equal(robot.inverse(wide[:, ::2]), ref)  # non-contiguous view, read in place
    assert np.array_equal(robot.inverse(np.asfortranarray(p)), ref)


def test_jacobian_against_finite_differences(robot):
    rng = np.random.default_rng(2)
    for _ in range(200):
        p = robot.forward(rng.uniform(0.0, 0.9, 3))
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        h = 1e-6
        fd = (robot.inverse(p + h * d) - robot.inverse(p - h * d)) / (2 * h)
        J = robot.jacobian(p)
        assert J.shape == (3, 3)
        assert np.allclose(J @ d, fd, rtol=1e-6, atol=1e-7)
    batch = robot.forward(rng.uniform(0.0, 0.9, (5, 3)))
    Jb = robot.jacobian(batch)
    assert Jb.shape == (5, 3, 3)
    assert np.allclose(Jb[3], robot.jacobian(batch[3]), rtol=0, atol=0)


def test_joint_motion_along_random_smooth_paths(robot):
    """θ̇ and θ̈ from joint_motion against central differences of inverse along
    p(t) = p0 + A sin(ωt) + B t²."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 0.2, 4001)
    h = t[1] - t[0]
    for _ in range(20):
        p0 = robot.forward(rng.uniform(0.1, 0.7, 3))
        A, B, w = rng.uniform(-0.03, 0.03, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(5, 30)
        p = p0 + np.outer(np.sin(w * t), A) + np.outer(t**2, B)
        v = np.outer(w * np.cos(w * t), A) + np.outer(2 * t, B)
        a = np.outer(-(w**2) * np.sin(w * t), A) + np.outer(np.full_like(t, 2.0), B)
        th, om, al = robot.joint_motion(p, v, a)
        ref = robot.inverse(p)
        assert np.array_equal(th, ref)
        fd_om = (ref[2:] - ref[:-2]) / (2 * h)
        fd_al = (ref[2:] - 2 * ref[1:-1] + ref[:-2]) / h**2
        assert np.allclose(om[1:-1], fd_om, rtol=1e-5, atol=1e-5)
        assert np.allclose(al[1:-1], fd_al, rtol=1e-4, atol=1e-3)
    one = robot.joint_motion(p[7], v[7], a[7])
    assert all(x.shape == (3,) for x in one)
    assert np.allclose(one[2], al[7], rtol=0, atol=0)


def test_errors_are_typed_and_name_the_value(robot):
    with pytest.raises(deltaph.UnreachableError, match=r"0\.9.*arm"):
        robot.inverse([0.9, 0.0, -0.5])
    with pytest.raises(deltaph.UnreachableError, match="below the base"):
        robot.inverse([0.0, 0.0, 0.1])
    with pytest.raises(deltaph.InvalidInputError, match="finite"):
        robot.inverse([math.nan, 0.0, -0.7])
    with pytest.raises(deltaph.InvalidInputError, match="shape"):
        robot.inverse(np.zeros((4, 2)))
    with pytest.raises(deltaph.InvalidInputError, match="dtype float64"):
        robot.inverse(np.array([0, 0, -1]))
    with pytest.raises(deltaph.InvalidInputError):
        robot.inverse("abc")
    with pytest.raises(deltaph.UnreachableError, match="row 1"):
        robot.inverse(np.array([[0.0, 0.0, -0.8], [0.0, 0.0, -3.0]]))
    with pytest.raises(deltaph.InvalidInputError, match="same number of rows"):
        robot.joint_motion(np.zeros((2, 3)) - 0.8, np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(deltaph.InvalidInputError, match="all be single points"):
        robot.joint_motion([0, 0, -0.8], np.zeros((2, 3)), [0, 0, 0])
    for bad in [dict(base_radius=0.0), dict(upper_arm=-1.0), dict(lower_arm=math.inf), dict(platform_radius=-0.01)]:
        args = dict(base_radius=0.15, platform_radius=0.05, upper_arm=0.3, lower_arm=0.8) | bad
        with pytest.raises(deltaph.InvalidInputError, match=next(iter(bad))):
            deltaph.DeltaRobot(**args)
    with pytest.raises(deltaph.InvalidInputError, match="coincide"):
        deltaph.DeltaRobot(0.15, 0.05, 0.3, 0.8, (0.0, 1.0, 2 * math.pi))
    assert issubclass(deltaph.DeltaphError, ValueError)
    for cls in (deltaph.UnreachableError, deltaph.SingularityError, deltaph.InvalidInputError, deltaph.InvalidTaskError):
        assert issubclass(cls, deltaph.DeltaphError)


def test_singularity_is_raised_near_the_boundary(robot):
    # Straight down on the axis at full stretch: every arm and forearm collinear.
    d = robot.base_radius - robot.platform_radius
    z = -math.sqrt((robot.upper_arm + robot.lower_arm) ** 2 - d**2)
    p = np.array([0.0, 0.0, z * (1 - 1e-12)])
    robot.inverse(p)  # reachable ...
    with pytest.raises(deltaph.SingularityError, match="collinear"):
        robot.jacobian(p)  # ... but singular
    with pytest.raises(deltaph.SingularityError):
        robot.joint_motion(p, [0, 0, 0], [0, 0, 0])
    sm = robot.singularity_measures(p)
    arm, vol = sm.arm, sm.volume
    assert arm < deltaph.limits.SINGULARITY_TOL
    sm = robot.singularity_measures([0, 0, -0.78])
    arm, vol = sm.arm, sm.volume
    assert 0.5 < arm <= 1 and 0.1 < vol <= 1


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10), st.text(max_size=2), st.none()), max_size=5)
)
@pytest.mark.slow
def test_garbage_never_panics(values):
    robot = deltaph.DeltaRobot.paper()
    for call in (robot.inverse, robot.forward, robot.jacobian):
        try:
            out = call(values)
        except deltaph.DeltaphError:
            continue
        assert np.all(np.isfinite(out))
