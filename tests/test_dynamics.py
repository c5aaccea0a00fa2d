"""The lumped dynamics through the Python API against a numpy reference written here from the
model's formulas written out (independently of the Rust code), batches against single points, typed errors."""

import math

import deltaph
import deltaph.dynamics
import deltaph.paper
import numpy as np
import pytest

# The paper robot's assumed masses (deltaph.paper.assumed_dynamics) by parameter name, payload 0.1 kg.
PARAMS = {
    k: v
    for k, v in deltaph.dynamics.parameters(deltaph.paper.assumed_dynamics(0.1)).items()
    if k in (*deltaph.dynamics.REQUIRED, "payload")
}


@pytest.fixture
def dyn():
    return deltaph.DeltaDynamics(**PARAMS)


def reference(robot, prm, p, v, a, split=2 / 3, g=9.81):
    """τ = I_b·θ̈ + ∂U_arms/∂θ + J_pᵀ·m·(a − g) for one point, every piece computed here."""
    rf, re, d = robot.upper_arm, robot.lower_arm, robot.base_radius - robot.platform_radius
    phi = np.array(robot.arm_angles)
    theta = np.zeros(3)
    for i in range(3):
        # U cos θ + V sin θ = W (eq. 6), elbow-out root by atan2/acos.
        rho = p[0] * math.cos(phi[i]) + p[1] * math.sin(phi[i])
        uu, vv = 2 * rf * (d - rho), 2 * rf * p[2]
        ww = re * re - rf * rf - d * d - p @ p + 2 * d * rho
        theta[i] = math.atan2(vv, uu) + math.acos(ww / math.hypot(uu, vv))
    cph, sph, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    u = np.stack([cph * ct, sph * ct, -st], axis=1)
    psi = np.stack([-cph * st, -sph * st, -ct], axis=1)
    elbow = np.stack([(d + rf * ct) * cph, (d + rf * ct) * sph, -rf * st], axis=1)
    q = p - elbow
    jq = rf * np.einsum("ij,ij->i", q, psi)
    omega = (q @ v) / jq
    qdot = v - rf * psi * omega[:, None]
    alpha = (q @ a + rf * omega**2 * np.einsum("ij,ij->i", q, u) + np.einsum("ij,ij->i", qdot, qdot)) / jq
    jp = np.linalg.solve(q, np.diag(jq))  # J_p = J_x⁻¹ J_q
    elbow_mass = prm["elbow_mass"] + split * prm["forearm_mass"]
    ib = prm["arm_inertia"] + elbow_mass * rf * rf
    m = prm["platform_mass"] + prm["payload"] + 3 * (1 - split) * prm["forearm_mass"]
    grav_arm = -g * (prm["arm_mass"] * prm["arm_com"] + elbow_mass * rf) * ct
    tau = ib * alpha + grav_arm + jp.T @ (m * (a - np.array([0.0, 0.0, -g])))
    kinetic = 0.5 * ib * omega @ omega + 0.5 * m * v @ v
    potential = -g * (prm["arm_mass"] * prm["arm_com"] + elbow_mass * rf) * st.sum() + m * g * p[2]
    return tau, kinetic, potential


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.uniform(-0.15, 0.15, (n, 3)) + [0.0, 0.0, -0.8]
    return p, rng.uniform(-3, 3, (n, 3)), rng.uniform(-50, 50, (n, 3))


@pytest.mark.parametrize("split", [0.0, 0.5, 2 / 3, 1.0])
def test_matches_numpy_reference(robot, split):
    dyn = deltaph.DeltaDynamics(**PARAMS, forearm_split=split)
    p, v, a = random_states(300, seed=int(split * 10))
    tau = dyn.torques(robot, p, v, a)
    energy = dyn.energy(robot, p, v)
    for k in range(len(p)):
        ref, kin, pot = reference(robot, PARAMS, p[k], v[k], a[k], split=split)
        assert np.abs(tau[k] - ref).max() < 1e-10 * (1 + np.abs(ref).max()), (k, tau[k], ref)
        assert abs(energy.kinetic[k] - kin) < 1e-12 * (1 + kin)
        assert abs(energy.potential[k] - pot) < 1e-12 * (1 + abs(pot))


def test_any_mounting_and_gravity(dyn):
    robot = deltaph.DeltaRobot(0.2, 0.04, 0.3, 0.7, arm_angles=(0.3, 2.0, 4.5))
    d = deltaph.DeltaDynamics(**PARAMS, gravity=3.7)
    p, v, a = random_states(50, seed=3)
    p = p * [0.6, 0.6, 0.9]
    for k in range(len(p)):
        ref, _, _ = reference(robot, PARAMS, p[k], v[k], a[k], g=3.7)
        assert np.allclose(d.torques(robot, p[k], v[k], a[k]), ref, rtol=0, atol=1e-10 * (1 + np.abs(ref).max()))


def test_batch_equals_per_row(robot, dyn):
    p, v, a = random_states(64, seed=5)
    tau = dyn.torques(robot, p, v, a)
    assert tau.shape == (64, 3) and tau.dtype == np.float64
    rows = dyn.torque_rows(robot, p, v, a)
    e = dyn.energy(robot, p, v)
    for k in range(64):
        assert np.array_equal(tau[k], dyn.torques(robot, p[k], v[k], a[k]))
        one = dyn.torque_rows(robot, p[k], v[k], a[k])
        assert np.array_equal(rows.a[k], one.a) and np.array_equal(rows.b[k], one.b) and np.array_equal(rows.c[k], one.c)
        ek = dyn.energy(robot, p[k], v[k])
        assert (e.kinetic[k], e.potential[k]) == (ek.kinetic, ek.potential)
    # Lists and non-contiguous views work too.
    assert np.array_equal(dyn.torques(robot, p.tolist(), v.tolist(), a.tolist()), tau)
    big = np.zeros((64, 6))
    big[:, ::2] = p
    assert np.array_equal(dyn.torques(robot, big[:, ::2], v, a), tau)


def test_torque_rows_reproduce_torques(robot, dyn):
    rng = np.random.default_rng(7)
    p, dp, ddp = random_states(100, seed=7)
    sd, sdd = rng.uniform(-3, 3, (100, 1)), rng.uniform(-40, 40, (100, 1))
    rows = dyn.torque_rows(robot, p, dp, ddp)
    tau = dyn.torques(robot, p, dp * sd, ddp * sd**2 + dp * sdd)
    assert np.abs(rows.a * sdd + rows.b * sd**2 + rows.c - tau).max() < 1e-10 * np.abs(tau).max()


def test_parameters_and_payload(robot, dyn):
    assert dyn.forearm_split == pytest.approx(2 / 3) and dyn.gravity == 9.81 and dyn.payload == 0.1
    assert dyn.moving_mass == pytest.approx(0.3 + 0.1 + 0.2)
    assert dyn.arm_lumped_inertia(robot) == pytest.approx(0.025 + (0.05 + 0.2 * 2 / 3) * 0.325**2)
    heavy = dyn.with_payload(2.0)
    assert heavy.payload == 2.0 and heavy.arm_mass == dyn.arm_mass
    # At rest the payload adds exactly its share of the static torque (linear in the mass).
    p, z = np.array([0.05, -0.02, -0.8]), np.zeros(3)
    d1 = dyn.with_payload(1.0).torques(robot, p, z, z) - dyn.with_payload(0.0).torques(robot, p, z, z)
    d2 = dyn.with_payload(2.0).torques(robot, p, z, z) - dyn.with_payload(0.0).torques(robot, p, z, z)
    assert np.allclose(d2, 2 * d1, rtol=1e-12)
    assert eval(repr(dyn), {"DeltaDynamics": deltaph.DeltaDynamics}).forearm_split == dyn.forearm_split


def test_the_parameters_are_named_once():
    """``deltaph.dynamics.PARAMETERS`` is the constructor's order (its pickle's), and ``replace``
    changes only what it names."""
    dyn = deltaph.paper.assumed_dynamics(0.1)
    assert dyn.__reduce__()[1] == tuple(deltaph.dynamics.parameters(dyn).values())
    assert deltaph.DeltaDynamics(*dyn.__reduce__()[1]).forearm_split == dyn.forearm_split
    half = deltaph.dynamics.replace(dyn, forearm_split=0.5)
    assert half.forearm_split == 0.5 and {**deltaph.dynamics.parameters(half), "forearm_split": dyn.forearm_split} == (
        deltaph.dynamics.parameters(dyn)
    )
    with pytest.raises(TypeError, match="forearm_splt"):
        deltaph.dynamics.replace(dyn, forearm_splt=0.5)


@pytest.mark.parametrize("name", [n for n in deltaph.dynamics.PARAMETERS if n != "forearm_split"])
@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_parameters_are_named(name, bad):
    with pytest.raises(deltaph.InvalidInputError, match=name):
        deltaph.DeltaDynamics(**{**PARAMS, name: bad})


@pytest.mark.parametrize("split", [-0.01, 1.01, math.nan])
def test_bad_split(split):
    with pytest.raises(deltaph.InvalidInputError, match="forearm_split"):
        deltaph.DeltaDynamics(**PARAMS, forearm_split=split)


def test_bad_inputs_are_typed(robot, dyn):
    z = np.zeros(3)
    with pytest.raises(deltaph.UnreachableError):
        dyn.torques(robot, [0.0, 0.0, -2.0], z, z)
    with pytest.raises(deltaph.InvalidInputError):
        dyn.torques(robot, [0.0, math.nan, -0.8], z, z)
    with pytest.raises(deltaph.InvalidInputError, match="shape"):
        dyn.torques(robot, np.zeros((2, 2)), z, z)
    with pytest.raises(deltaph.InvalidInputError, match="dtype"):
        dyn.torques(robot, np.array([0, 0, -1], dtype=np.int64), z, z)
    with pytest.raises(deltaph.InvalidInputError, match="all"):
        dyn.torques(robot, np.zeros((2, 3)), z, z)
    with pytest.raises(deltaph.InvalidInputError, match="rows"):
        dyn.torques(robot, np.tile([0.0, 0.0, -0.8], (3, 1)), np.zeros((2, 3)), np.zeros((2, 3)))
    p = np.tile([0.0, 0.0, -0.8], (3, 1))
    p[2, 2] = -3.0
    with pytest.raises(deltaph.UnreachableError, match="row 2"):
        dyn.torques(robot, p, np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(deltaph.InvalidInputError, match="payload"):
        dyn.with_payload(-1.0)


def test_autonox_example_is_consistent():
    """examples/autonox_rl5.toml: its [dynamics] builds a DeltaDynamics, the derived values follow
    from the public figures, and its [task] is the 25/305/25 mm cycle, reachable on its robot."""
    import sys
    from pathlib import Path

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    raw = tomllib.loads((Path(__file__).resolve().parents[1] / "python" / "deltaph" / "paper" / "cells" / "autonox_rl5.toml").read_text())
    robot = deltaph.DeltaRobot(**raw["robot"])
    dyn = deltaph.DeltaDynamics(**raw["dynamics"])
    assert (robot.base_radius, robot.upper_arm, robot.lower_arm, robot.platform_radius) == (0.330, 0.420, 1.055, 0.125)
    assert dyn.arm_inertia == pytest.approx(55**2 * 2.07e-4 + 3.696 * 0.420**2 / 3, abs=1e-4)
    assert (dyn.arm_mass, dyn.arm_com, dyn.elbow_mass, dyn.forearm_mass, dyn.platform_mass) == (3.696, 0.210, 0.226, 2 * 0.525, 2.916)
    assert dyn.forearm_split == pytest.approx(2 / 3)
    limits = raw["limits"]
    assert limits["torque"] > 0 and set(limits) == {"position", "velocity", "acceleration", "torque"}
    task = deltaph.PickPlace(**raw["task"])
    assert task.horizontal_distance == pytest.approx(0.305) and task.pick[2] == task.place[2]
    traj = deltaph.plan(task, p1=0.5, robot=robot)
    top = max(ph.end_point[2] for ph in traj.phases)
    assert top - task.pick[2] == pytest.approx(0.025, abs=1e-12)
