"""The MuJoCo physics check (deltaph.sim); skipped when mujoco is not installed."""

import deltaph
import deltaph.dynamics
import deltaph.paper
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
from deltaph import sim  # noqa: E402

# The paper robot's assumed masses (deltaph.paper.assumed_dynamics) by parameter name, payload 0.1 kg.
PARAMS = {
    k: v
    for k, v in deltaph.dynamics.parameters(deltaph.paper.assumed_dynamics(0.1)).items()
    if k in (*deltaph.dynamics.REQUIRED, "payload")
}
KP, KD = 175.0, 5.6  # a 10 Hz critically damped joint loop on the arm inertia


@pytest.fixture(scope="module")
def case2_traj():
    robot = deltaph.DeltaRobot.paper()
    task = deltaph.paper.cell("case2").task
    return robot, deltaph.plan(task, p1=0.45, robot=robot)


def states(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.12, 0.12, (n, 3)) + [0.0, 0.0, -0.8], rng.uniform(-2, 2, (n, 3)), rng.uniform(-30, 30, (n, 3))


def test_model_builds_and_the_chain_closes(robot):
    model = sim.build_model(robot, deltaph.DeltaDynamics(**PARAMS))
    assert (model.nq, model.nv, model.neq, model.nu) == (12, 12, 3, 3)
    data = mujoco.MjData(model)
    p, v, a = states(20)
    st = sim.plan_state(model, robot, p, v, a)
    for k in range(20):
        data.qpos[:] = st.qpos[k]
        mujoco.mj_kinematics(model, data)
        assert sim.loop_violation(model, data) < 1e-12
        assert np.allclose(data.body("platform").xpos, p[k], atol=1e-15)


def test_plan_state_derivatives_by_finite_differences(robot):
    model = sim.build_model(robot, deltaph.DeltaDynamics(**PARAMS))
    p, v, a = states(5, seed=1)
    st = sim.plan_state(model, robot, p, v, a)
    h = 1e-5
    fwd = sim.plan_state(model, robot, p + v * h + 0.5 * a * h * h, v + a * h, a)
    bwd = sim.plan_state(model, robot, p - v * h + 0.5 * a * h * h, v - a * h, a)
    assert np.abs((fwd.qpos - bwd.qpos) / (2 * h) - st.qvel).max() < 1e-6
    assert np.abs((fwd.qvel - bwd.qvel) / (2 * h) - st.qacc).max() < 1e-5


def test_massless_forearms_make_the_lumped_model_exact(robot):
    """With no forearm mass nothing is lumped: arms about fixed axes, point elbows, a translating
    platform. The simulator's inverse dynamics must then equal the model's torques (to the 1e-6 kg
    the simulator gives a massless rod)."""
    dyn = deltaph.DeltaDynamics(**{**PARAMS, "forearm_mass": 0.0})
    p, v, a = states(50, seed=2)
    tau = dyn.torques(robot, p, v, a)
    err = np.abs(sim.inverse_dynamics(sim.build_model(robot, dyn), robot, p, v, a) - tau).max()
    assert err < 1e-5 * np.abs(tau).max()


def test_static_torques_agree_with_the_half_split(robot):
    """At rest only gravity acts, and a uniform rod's weight is shared equally by its two ends: the
    simulator's static torques equal the lumped model's with forearm_split = 0.5."""
    dyn = deltaph.DeltaDynamics(**PARAMS, forearm_split=0.5)
    p, _, _ = states(20, seed=3)
    z = np.zeros_like(p)
    tau = dyn.torques(robot, p, z, z)
    assert np.abs(sim.inverse_dynamics(sim.build_model(robot, dyn), robot, p, z, z) - tau).max() < 1e-9 * np.abs(tau).max()


def test_feedforward_alone_follows_the_plan(case2_traj):
    """Zero PD gains: with (almost) massless forearms the model is exact and the open-loop
    simulation follows the plan to a few hundredths of a mm; with real rods it drifts by a few mm
    over the 0.31 s cycle (the 2/3 split's torque error), still far better than nothing."""
    robot, traj = case2_traj
    light = deltaph.DeltaDynamics(**{**PARAMS, "forearm_mass": 1e-3})
    res = sim.track(traj, robot, light, 0.0, 0.0)
    assert res.tcp_error_max < 1e-4
    assert res.loop_violation_max < 1e-6
    rods = sim.track(traj, robot, deltaph.DeltaDynamics(**PARAMS), 0.0, 0.0)
    assert rods.tcp_error_max < 1e-2
    assert rods.loop_violation_max < 1e-7


def test_feedforward_beats_pd_alone_and_torques_agree(case2_traj):
    robot, traj = case2_traj
    dyn = deltaph.DeltaDynamics(**PARAMS)
    ff = sim.track(traj, robot, dyn, KP, KD)
    pd = sim.track(traj, robot, dyn, KP, KD, feedforward=False)
    assert ff.tcp_error_max * 5 < pd.tcp_error_max
    assert ff.tcp_error.shape == ff.t.shape and ff.tau_sim.shape == (ff.t.size, 3)
    # The target: the lumped model within 5 % of the peak torque of the simulator's.
    assert ff.agreement.peak_error < 0.05
    # ... and the 2/3 split beats both 1/2 and 1 on this cell.
    for split in (0.5, 1.0):
        other = sim.torque_agreement(traj, robot, deltaph.DeltaDynamics(**PARAMS, forearm_split=split))
        assert other.rms_error > ff.agreement.rms_error
    # Tight tracking: what the controller applied is close to what the simulator needed.
    assert np.sqrt(np.mean((ff.tau_applied[:-1] - ff.tau_sim[:-1]) ** 2)) < 0.05 * ff.agreement.peak_torque


@pytest.mark.slow
def test_plot_tracking(tmp_path, case2_traj):
    pytest.importorskip("matplotlib")
    robot, traj = case2_traj
    res = sim.track(traj, robot, deltaph.DeltaDynamics(**PARAMS), KP, KD)
    out = sim.plot_tracking(res, tmp_path / "track.png")
    assert out.exists() and out.stat().st_size > 10_000


def test_bad_arm_inertia_is_refused(robot):
    with pytest.raises(ValueError, match="arm_inertia"):
        sim.build_model(robot, deltaph.DeltaDynamics(**{**PARAMS, "arm_inertia": 0.001}))


def test_the_simulators_own_inverse_dynamics_tracks_it(case2_traj):
    """inverse_dynamics is what the simulator needs: as feed-forward (sampled at the middle of each
    servo tick) it keeps the simulation on the plan open-loop to a few hundredths of a mm, and to a
    few µm with the PD, far tighter than the lumped model's feed-forward."""
    robot, traj = case2_traj
    dyn = deltaph.DeltaDynamics(**PARAMS)
    t = traj.joint_trajectory(robot, 1000.0).t
    pm, vm, am = traj.sample(t[:-1] + 0.0005)
    ff = sim.inverse_dynamics(sim.build_model(robot, dyn), robot, pm, vm, am)
    assert sim.track(traj, robot, dyn, 0.0, 0.0, feedforward_torque=ff).tcp_error_max < 1e-4
    tight = sim.track(traj, robot, dyn, KP, KD, feedforward_torque=ff)
    lumped = sim.track(traj, robot, dyn, KP, KD)
    assert tight.tcp_error_max < 2e-5 and tight.tcp_error_max * 10 < lumped.tcp_error_max
    with pytest.raises(ValueError, match="feedforward_torque"):
        sim.track(traj, robot, dyn, KP, KD, feedforward_torque=ff[:-1])
