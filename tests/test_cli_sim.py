"""`deltaph sim`: the MuJoCo physics check of a config from the command line; skipped
when mujoco is not installed."""

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import deltaph
import deltaph.dynamics
import deltaph.paper
import pytest

pytest.importorskip("mujoco")
from deltaph import sim  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
# The invented masses of examples/07_physics_check.py and tests/test_sim.py on the paper's robot.
# The paper robot's assumed masses (deltaph.paper.assumed_dynamics) by parameter name, payload 0.1 kg.
PARAMS = {
    k: v
    for k, v in deltaph.dynamics.parameters(deltaph.paper.assumed_dynamics(0.1)).items()
    if k in (*deltaph.dynamics.REQUIRED, "payload")
}
DYNAMICS = "\n[dynamics]\n" + "".join(f"{k} = {v}\n" for k, v in PARAMS.items())


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    path = tmp_path_factory.mktemp("sim") / "case2_dyn.toml"
    path.write_text((EXAMPLES / "case2.toml").read_text() + DYNAMICS)
    return path


def run_subprocess(*args, env=None):
    """``python -m deltaph ARGS`` in a fresh interpreter: for what only a new process shows (an
    optional dependency hidden by ``PYTHONPATH``)."""
    return subprocess.run([sys.executable, "-m", "deltaph", *map(str, args)], capture_output=True, text=True, env=env, timeout=300)


def critically_damped(bandwidth_hz):
    """kp = I·ω², kd = 2·I·ω on the lumped arm inertia I = arm_inertia + (elbow + 2/3·forearm)·r_f²,
    written out here from the model's formula (not taken from the code under test)."""
    inertia = PARAMS["arm_inertia"] + (PARAMS["elbow_mass"] + 2 / 3 * PARAMS["forearm_mass"]) * deltaph.DeltaRobot.paper().upper_arm ** 2
    w = 2 * math.pi * bandwidth_hz
    return inertia * w * w, 2 * inertia * w


def table_row(stdout, label):
    """The numbers of one row of the printed table."""
    line = next(ln for ln in stdout.splitlines() if ln.strip().startswith(label))
    return [float(x) for x in re.findall(r"-?\d+\.\d+", line[len(label) + 2 :])]


@pytest.fixture(scope="module")
def cli_run(config, tmp_path_factory, cli):
    out = tmp_path_factory.mktemp("sim_out")
    r = cli("sim", config, "--json", out / "s.json", "--plot", out / "track.png")
    assert r.returncode == 0, r.stderr
    return r, out


@pytest.fixture(scope="module")
def direct():
    """The same check called directly: the config's plan (optimised p1, bracket, bounds [0.05, 2])
    played by deltaph.sim.track with the 10 Hz gains, with and without feed-forward."""
    cfg = deltaph.paper.cell("case2")
    opt = deltaph.optimize_p1(cfg.task, cfg.robot, cfg.limits, bounds=(0.05, 2.0), method="bracket")
    dyn = deltaph.DeltaDynamics(**PARAMS)
    kp, kd = critically_damped(10.0)
    ff = sim.track(opt.trajectory, cfg.robot, dyn, kp, kd, 1000.0)
    pd = sim.track(opt.trajectory, cfg.robot, dyn, kp, kd, 1000.0, feedforward=False)
    return opt.trajectory, kp, kd, ff, pd


@pytest.mark.slow
def test_json_equals_track_called_directly(cli_run, direct):
    (_, out), (traj, kp, kd, ff, pd) = cli_run, direct
    s = json.loads((out / "s.json").read_text())
    assert s["planner"] == traj.kind and s["config"].endswith("case2_dyn.toml")
    assert s["p1"] == pytest.approx(traj.p1, rel=1e-12) and s["duration"] == pytest.approx(traj.duration, rel=1e-12)
    assert s["kp"] == pytest.approx([kp] * 3, rel=1e-12) and s["kd"] == pytest.approx([kd] * 3, rel=1e-12)
    for key, res in (("feedforward", ff), ("pd_only", pd)):
        got = s[key]
        assert got["tcp_error_max"] == pytest.approx(res.tcp_error_max, rel=1e-9)
        assert got["tcp_error_rms"] == pytest.approx(res.tcp_error_rms, rel=1e-9)
        assert got["joint_error_max"] == pytest.approx(list(res.joint_error_max), rel=1e-9)
        assert got["joint_error_rms"] == pytest.approx(list(res.joint_error_rms), rel=1e-9)
    assert s["tcp_error_ratio"] == pytest.approx(pd.tcp_error_max / ff.tcp_error_max, rel=1e-9)
    ag = s["torque_agreement"]
    assert ag["peak_torque"] == pytest.approx(ff.agreement.peak_torque, rel=1e-9)
    assert ag["rms_error"] == pytest.approx(ff.agreement.rms_error, rel=1e-9)
    assert ag["peak_error"] == pytest.approx(ff.agreement.peak_error, rel=1e-9)


@pytest.mark.slow
def test_printed_table_matches_track(cli_run, direct):
    (r, _), (traj, kp, _, ff, pd) = cli_run, direct
    out = r.stdout
    assert f"p1 = {traj.p1:.6g}" in out and f"kp = {kp:.4g} N·m/rad" in out and "(10 Hz loop)" in out
    tcp_max = table_row(out, "TCP error max [mm]")
    assert tcp_max[:2] == pytest.approx([ff.tcp_error_max * 1e3, pd.tcp_error_max * 1e3], abs=6e-5)
    assert tcp_max[2] == pytest.approx(pd.tcp_error_max / ff.tcp_error_max, abs=0.06)
    tcp_rms = table_row(out, "TCP error RMS [mm]")
    assert tcp_rms[:2] == pytest.approx([ff.tcp_error_rms * 1e3, pd.tcp_error_rms * 1e3], abs=6e-5)
    joint_max = table_row(out, "joint error max [mrad]")
    assert joint_max[:2] == pytest.approx([ff.joint_error_max.max() * 1e3, pd.joint_error_max.max() * 1e3], abs=6e-5)
    rms_all = [math.sqrt(sum(x * x for x in res.joint_error_rms) / 3) * 1e3 for res in (ff, pd)]
    assert table_row(out, "joint error RMS [mrad]")[:2] == pytest.approx(rms_all, abs=6e-5)
    m = re.search(r"RMS error ([\d.]+)%, peak error ([\d.]+)% of the peak torque ([\d.]+) N·m", out)
    assert m is not None, out
    ag = ff.agreement
    assert [float(x) for x in m.groups()] == pytest.approx([100 * ag.rms_error, 100 * ag.peak_error, ag.peak_torque], abs=6e-3)
    # The target on this cell: feed-forward at least 5x better than PD alone.
    assert tcp_max[2] >= 5.0


@pytest.mark.slow
def test_plots_are_written(cli_run):
    pytest.importorskip("matplotlib")
    r, out = cli_run
    for name in ("track.png", "track_pd.png"):
        assert (out / name).stat().st_size > 10_000
        assert f"wrote {out / name}" in r.stdout


def test_gains_rate_and_p1_flags(config, tmp_path, cli):
    r = cli("sim", config, "--kp", 50, "--kd", 2, "--rate", 500, "--p1", 0.5, "--json", tmp_path / "s.json")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "s.json").read_text())
    assert s["kp"] == [50.0] * 3 and s["kd"] == [2.0] * 3 and s["rate_hz"] == 500.0 and s["p1"] == 0.5
    traj = deltaph.plan(deltaph.paper.cell("case2").task, 0.5)
    assert s["duration"] == pytest.approx(traj.duration, rel=1e-12)
    direct = sim.track(traj, deltaph.DeltaRobot.paper(), deltaph.DeltaDynamics(**PARAMS), 50.0, 2.0, 500.0)
    assert s["feedforward"]["tcp_error_max"] == pytest.approx(direct.tcp_error_max, rel=1e-9)
    assert "(10 Hz loop)" not in r.stdout
    r = cli("sim", config, "--bandwidth", 20, "--json", tmp_path / "b.json")
    assert r.returncode == 0, r.stderr
    kp, kd = critically_damped(20.0)
    s = json.loads((tmp_path / "b.json").read_text())
    assert s["kp"] == pytest.approx([kp] * 3, rel=1e-12) and s["kd"] == pytest.approx([kd] * 3, rel=1e-12)


def test_time_optimal_config(config, tmp_path, cli):
    path = tmp_path / "to.toml"
    path.write_text(config.read_text().replace('method = "bracket"', 'method = "time-optimal"'))
    r = cli("sim", path, "--json", tmp_path / "s.json")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "s.json").read_text())
    cfg = deltaph.paper.cell("case2")
    assert s["planner"] == "time-optimal" and s["p1"] is None
    assert s["duration"] == pytest.approx(deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits).duration, rel=1e-9)


def test_time_optimal_under_torque_limits(tmp_path, cli):
    """The Autonox example with method = "time-optimal": the plan binds on its 360 N·m torque
    limit and the simulator needs no more than the model says (within the 5 % agreement)."""
    path = tmp_path / "ax.toml"
    path.write_text((EXAMPLES / "autonox_rl5.toml").read_text() + '\n[optimize]\nmethod = "time-optimal"\n')
    r = cli("sim", path, "--json", tmp_path / "s.json")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "s.json").read_text())
    cfg = deltaph.paper.cell("autonox_rl5")
    top = deltaph.plan_time_optimal(cfg.task, cfg.robot, cfg.limits, dynamics=cfg.dynamics)
    assert top.binding.quantity == "torque"
    assert s["duration"] == pytest.approx(top.duration, rel=1e-9)
    assert s["torque_agreement"]["peak_error"] < 0.05 and s["tcp_error_ratio"] >= 5.0


def test_missing_dynamics_exits_2(cli):
    r = cli("sim", EXAMPLES / "case2.toml")
    assert r.returncode == 2 and "[dynamics]" in r.stderr and r.stderr.count("\n") == 1 and r.stdout == ""


@pytest.mark.parametrize(
    "args, expect",
    [
        (["--kp", "-1"], "--kp and --kd"),
        (["--kd", "nan"], "--kp and --kd"),
        (["--bandwidth", "0"], "--bandwidth"),
        (["--rate", "0"], "--rate"),
        (["--p1", "fast"], "--p1"),
    ],
)
def test_bad_flags_exit_2(config, args, expect, cli):
    r = cli("sim", config, *args)
    assert r.returncode == 2 and expect in r.stderr and r.stderr.count("\n") == 1


def test_without_mujoco_names_the_install(config, tmp_path):
    blocker = tmp_path / "block"
    (blocker / "mujoco").mkdir(parents=True)
    (blocker / "mujoco" / "__init__.py").write_text("raise ImportError('blocked for the test')\n")
    r = run_subprocess("sim", config, env=dict(os.environ, PYTHONPATH=str(blocker)))
    assert r.returncode == 2 and "pip install mujoco" in r.stderr and "[sim]" in r.stderr and r.stderr.count("\n") == 1
