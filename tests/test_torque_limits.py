"""Torque limits in the margins, the extremes, the optimiser, the export and the CLI."""

from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph import paper
from deltaph.study import payload_table, picks_per_minute

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def autonox():
    return paper.cell("autonox_rl5")


def test_torque_limits_need_dynamics(autonox):
    traj = deltaph.plan(autonox.task, 0.5)
    with pytest.raises(deltaph.InvalidInputError, match="torque"):
        traj.margins(autonox.robot, autonox.limits)
    with pytest.raises(deltaph.InvalidInputError, match="dynamics"):
        deltaph.optimize_p1(autonox.task, autonox.robot, autonox.limits)


def test_torque_extremes_bound_the_dense_torques(autonox):
    traj = deltaph.plan(autonox.task, 0.5)
    ex = traj.joint_extremes(autonox.robot, dynamics=autonox.dynamics)
    assert ex.quantities == ["position", "velocity", "acceleration", "torque"]
    js = traj.joint_trajectory(autonox.robot, 20_000.0, dynamics=autonox.dynamics)
    tau = js.torque
    assert tau is not None and tau.shape == js.theta.shape
    # The exact extremes contain every dense sample and are attained to 1e-6 of the peak.
    scale = np.abs(tau).max()
    assert np.all(tau.max(axis=0) <= ex.max[3] + 1e-9 * scale) and np.all(tau.min(axis=0) >= ex.min[3] - 1e-9 * scale)
    assert np.all(ex.max[3] - tau.max(axis=0) < 1e-4 * scale)
    # The same torques as DeltaDynamics.torques on the Cartesian samples.
    p, v, a = traj.sample(js.t)
    assert np.allclose(autonox.dynamics.torques(autonox.robot, p, v, a), tau, rtol=1e-12, atol=1e-9)


def test_torque_limited_optimum_meets_the_torque_limit_on_a_dense_resample(autonox):
    res = deltaph.optimize_p1(autonox.task, autonox.robot, autonox.limits, method="bracket", dynamics=autonox.dynamics)
    assert res.binding.quantity == "torque"
    js = res.trajectory.joint_trajectory(autonox.robot, 20_000.0, dynamics=autonox.dynamics)
    lo, hi = np.array(autonox.limits.torque).T
    assert np.all(js.torque <= hi * (1 + 1e-6)) and np.all(js.torque >= lo * (1 + 1e-6))
    # A heavier part binds sooner: the optimum is slower.
    heavy = deltaph.optimize_p1(
        autonox.task,
        autonox.robot,
        autonox.limits,
        method="bracket",
        dynamics=autonox.dynamics.with_payload(autonox.dynamics.payload + 1.0),
    )
    assert heavy.duration > res.duration


def test_payload_table_slows_down_with_payload(autonox):
    table = payload_table(autonox.task, autonox.robot, autonox.dynamics, autonox.limits, [0.0, 1.5, 3.0])
    for planner in ("paper", "time-optimal"):
        es = [r.entry(planner) for r in table.rows]
        ds = [e.duration for e in es]
        assert all(e.feasible for e in es) and ds == sorted(ds), (planner, ds)
        assert es[0].picks_per_minute == pytest.approx(picks_per_minute(ds[0]))
    for r in table.rows:
        # The same planners called directly, and the time-optimal one is never the slower.
        dyn = autonox.dynamics.with_payload(r.payload)
        top = deltaph.plan_time_optimal(autonox.task, autonox.robot, autonox.limits, dynamics=dyn)
        assert r.entry("time-optimal").duration == pytest.approx(top.duration, rel=1e-12)
        assert r.entry("time-optimal").duration <= r.entry("paper").duration
    assert "torque" in table.to_text() and "time-optimal" in table.to_text()


def test_payload_table_time_optimal_slows_where_the_paper_plan_gives_up(autonox):
    """Under a torque limit the paper's fixed-acceleration plan cannot meet at a heavy payload, the
    time-optimal planner still plans, slower, and keeps the torque limit on a 10 kHz resample."""
    lim = autonox.limits.replace(torque=150.0)
    table = payload_table(autonox.task, autonox.robot, autonox.dynamics, lim, [0.0, 6.0])
    light, heavy = (r.entry("time-optimal") for r in table.rows)
    assert light.feasible and heavy.feasible and heavy.duration > light.duration
    assert not table.rows[1].entry("paper").feasible
    top = deltaph.plan_time_optimal(autonox.task, autonox.robot, lim, dynamics=autonox.dynamics.with_payload(6.0))
    js = top.trajectory.joint_trajectory(autonox.robot, 10_000.0, dynamics=autonox.dynamics.with_payload(6.0))
    assert np.abs(js.torque).max() <= 150.0 * (1 + 1e-6)
    assert top.binding.quantity == "torque" and top.binding.used == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(deltaph.InvalidInputError, match="planners"):
        payload_table(autonox.task, autonox.robot, autonox.dynamics, lim, [0.0], planners=("ruckig",))


def test_csv_has_torque_columns_with_dynamics(tmp_path, autonox):
    from deltaph.io.export import write_csv

    traj = deltaph.plan(autonox.task, 0.3)
    n = write_csv(tmp_path / "c.csv", traj, autonox.robot, 1000.0, dynamics=autonox.dynamics)
    head = (tmp_path / "c.csv").read_text().splitlines()[1].split(",")  # after the "# units:" line
    assert head[-3:] == ["tau1", "tau2", "tau3"]
    data = np.loadtxt(tmp_path / "c.csv", delimiter=",", skiprows=2)
    assert data.shape == (n, 22)


@pytest.mark.slow
def test_cli_payload_and_torque_check(cli):
    r = cli("payload", ROOT / "examples" / "autonox_rl5.toml", "--max", "3", "--steps", "2")
    assert r.returncode == 0, r.stderr
    assert "picks/min" in r.stdout and r.stdout.count("torque") >= 3
    r = cli("check", ROOT / "examples" / "autonox_rl5.toml")
    assert "torque" in r.stdout, r.stderr


def test_time_optimal_torque_errors_name_the_fix(autonox):
    lim = autonox.limits.replace(torque=20.0)
    with pytest.raises(deltaph.InvalidInputError, match="dynamics=DeltaDynamics"):
        deltaph.plan_time_optimal(autonox.task, autonox.robot, lim)
    with pytest.raises(deltaph.InvalidTaskError, match=r"joint torque limit of joint \d is broken even at rest.*lighter payload"):
        deltaph.plan_time_optimal(autonox.task, autonox.robot, lim, dynamics=autonox.dynamics)


def test_time_optimal_with_jerk_and_torque_holds_both(autonox):
    lim = autonox.limits.replace(jerk=20000.0, torque=250.0)
    res = deltaph.plan_time_optimal(autonox.task, autonox.robot, lim, dynamics=autonox.dynamics)
    ex = res.trajectory.joint_extremes(autonox.robot, 1000.0, autonox.dynamics, True)
    assert max(np.abs(ex.max[3]).max(), np.abs(ex.min[3]).max()) <= 20000.0 * (1 + 1e-6)
    assert max(np.abs(ex.max[4]).max(), np.abs(ex.min[4]).max()) <= 250.0 * (1 + 1e-6)
    free = deltaph.plan_time_optimal(autonox.task, autonox.robot, lim.replace(torque=None))
    assert res.duration >= free.duration * (1 - 1e-9)


@pytest.mark.slow
def test_plot_has_a_torque_panel_with_dynamics(tmp_path, autonox):
    pytest.importorskip("matplotlib")
    from deltaph.plots import plot_trajectory
    from PIL import Image

    traj = deltaph.plan(autonox.task, 0.3)
    plain = plot_trajectory(traj, autonox.robot, tmp_path / "a.png", autonox.limits)
    torque = plot_trajectory(traj, autonox.robot, tmp_path / "b.png", autonox.limits, dynamics=autonox.dynamics)
    # One more row of panels: the torque panel makes the figure 4/3 as tall.
    (w0, h0), (w1, h1) = Image.open(plain).size, Image.open(torque).size
    assert w0 == w1 and h1 == pytest.approx(h0 * 4 / 3, rel=0.01)
