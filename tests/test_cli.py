"""The deltaph command end to end (``deltaph.cli.main`` in this process; a subprocess where only a
fresh interpreter shows it), on the shipped configs."""

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import deltaph
import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def run_subprocess(*args, env=None):
    """``python -m deltaph ARGS`` in a fresh interpreter: for what only a new process shows (an
    optional dependency hidden by ``PYTHONPATH``)."""
    return subprocess.run([sys.executable, "-m", "deltaph", *map(str, args)], capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.slow
def test_demo_writes_its_folder(demo):
    out, folder = demo
    assert "case 1" in out and "case 2" in out and "T_all" in out and "F_joint" in out and "peak |θ̈|" in out
    assert "infeasible" in out and "horizontal_accel" in out  # Case 1 under eq. (49), eq. (2) mounting
    assert "optimal p1" in out  # Case 2 under eq. (50)
    assert "pick (-0.14, 0.0, -0.78) m: θ = (0.54724" in out
    for name in ("case1", "case2"):
        for ext in ("csv", "json", "png"):
            assert (folder / f"{name}.{ext}").stat().st_size > 0
    assert str(folder.resolve()) in out


@pytest.mark.slow
def test_plan_with_outputs(tmp_path, cli):
    csv_path, json_path, png = tmp_path / "c.csv", tmp_path / "c.json", tmp_path / "c.png"
    r = cli("plan", EXAMPLES / "case1.toml", "--csv", csv_path, "--json", json_path, "--plot", png, "--rate", 2000)
    assert r.returncode == 0, r.stderr
    assert "optimal p1 = 0.4596" in r.stdout
    with open(csv_path) as f:
        rows = [r for r in csv.reader(f) if not r[0].startswith("#")]  # the '# units:' line
    header, data = rows[0], rows[1:]
    assert header == [
        "t",
        "x",
        "y",
        "z",
        "vx",
        "vy",
        "vz",
        "ax",
        "ay",
        "az",
        "theta1",
        "theta2",
        "theta3",
        "omega1",
        "omega2",
        "omega3",
        "alpha1",
        "alpha2",
        "alpha3",
    ]
    doc = json.loads(json_path.read_text())
    T = doc["T_all"]
    assert len(data) == math.ceil(T * 2000) + 1  # rows = duration × rate (+1, the tick at or after T_all)
    assert doc["case"] == 1 and len(doc["phases"]) == 6 and doc["binding"]["quantity"] == "acceleration"
    msg = doc["joint_trajectory"]
    assert msg["joint_names"] == ["joint1", "joint2", "joint3"] and len(msg["points"]) == len(data)
    last = msg["points"][-1]
    assert set(last) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
    assert last["time_from_start"]["sec"] == 0 and last["time_from_start"]["nanosec"] == round(float(data[-1][0]) * 1e9)
    assert png.stat().st_size > 10_000


def test_plan_fixed_p1_and_infeasible_exit_code(tmp_path, cli):
    # A fixed p1 that breaks [limits]: exit 3, the margins table, nothing written.
    csv = tmp_path / "out.csv"
    r = cli("plan", EXAMPLES / "case1_eq2_mounting.toml", "--p1", "0.5", "--csv", csv)
    assert r.returncode == 3, r.stderr
    assert "p1 = 0.5" in r.stdout and "BROKEN" in r.stdout and "--allow-violations" in r.stderr
    assert r.stderr.count("\n") == 1 and not csv.exists()
    # With the override it is written, and the file says so.
    r = cli("plan", EXAMPLES / "case1_eq2_mounting.toml", "--p1", "0.5", "--csv", csv, "--allow-violations")
    assert r.returncode == 0, r.stderr
    assert csv.read_text().startswith("# WARNING: this plan breaks") and "warning" in r.stderr
    r = cli("plan", EXAMPLES / "case1_eq2_mounting.toml")
    assert r.returncode == 3
    assert r.stderr.count("\n") == 1 and "infeasible" in r.stderr and "joint 1 velocity" in r.stderr and "horizontal_accel" in r.stderr
    r = cli("plan", EXAMPLES / "case1_eq2_mounting.toml", "--p1", "-1")
    assert r.returncode == 2 and "p1" in r.stderr


def test_check_reports_margins(cli):
    r = cli("check", EXAMPLES / "case2.toml")
    assert r.returncode == 0, r.stderr
    assert "valid; case 2" in r.stdout and "workspace:" in r.stdout and "singularity:" in r.stdout and "limit margins" in r.stdout
    assert r.stdout.count("% ") >= 18


def test_check_plans_the_cycle(tmp_path, cli):
    """With a [cycle], `check` plans it too: its limits and clearance decide the exit code, not
    only the single [task] move's."""
    r = cli("check", EXAMPLES / "cycle_two_picks.toml")
    assert r.returncode == 0, r.stderr
    assert "cycle: 2 pick(s) in " in r.stdout and "cycle: all 18 limits held" in r.stdout
    assert "\nclearance: " in r.stdout and "\ncycle: clearance: the carried part clears" in r.stdout
    # A fixed p1 that the [task] move keeps within its limits, and a cycle move three times as long
    # that it does not.
    text = (EXAMPLES / "cycle_two_picks.toml").read_text()
    text = text.replace('p1 = "auto"', "p1 = 0.45").replace("place = [0.100, 0.050, -0.800]", "place = [0.300, 0.050, -0.800]")
    r = cli("check", _write(tmp_path, text))
    assert r.returncode == 3, r.stdout
    assert "cycle: breaks" in r.stdout and "velocity" in r.stdout
    r = cli("check", _write(tmp_path, text.split("[cycle]")[0]))
    assert r.returncode == 0 and "cycle:" not in r.stdout, r.stdout


def test_sweep_table(cli):
    r = cli("sweep", EXAMPLES / "case2.toml", "--p1", "0.1:0.9:0.2")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1 + 5 and "T_all" in lines[0] and "BREAKS" in r.stdout
    r = cli("sweep", EXAMPLES / "case2.toml", "--p1", "0.1-0.9")
    assert r.returncode == 2 and "START:STOP:STEP" in r.stderr


def _write(tmp_path, text):
    p = tmp_path / "cell.toml"
    p.write_text(text)
    return p


GOOD = (EXAMPLES / "case2.toml").read_text()


@pytest.mark.parametrize(
    "mutate, expect",
    [
        (lambda s: s.replace("[task]", "[tsak]"), "unknown table [tsak]"),
        (lambda s: s.replace("transition = 0.030", "transitoin = 0.030"), "unknown key task.transitoin"),
        (lambda s: s.replace("upper_arm = 0.325\n", ""), "missing key robot.upper_arm"),
        (lambda s: s.replace("clearance_z = -0.750", 'clearance_z = "high"'), "task.clearance_z must be a finite number"),
        (lambda s: s.replace("pick = [-0.025, 0.0, -0.780]", "pick = [-0.025, 0.0]"), "task.pick must be a list of 3 numbers"),
        (lambda s: s.replace("lower_arm = 0.800", "lower_arm = -0.8"), "lower_arm must be a finite number > 0"),
        (lambda s: s.replace("clearance_z = -0.750", "clearance_z = -0.790"), "at or above the clearance line"),
        (lambda s: s.replace("velocity = 3.0", "velocity = [1.0, 2.0, 3.0, 4.0]"), "limits.velocity"),
        (lambda s: s.replace('method = "bracket"', 'method = "simplex"'), "optimize.method"),
        (lambda s: s.replace("bounds = [0.05, 2.0]", "bounds = [2.0, 0.05]"), "optimize.bounds"),
        (lambda s: s.replace('p1 = "auto"', "p1 = true"), "optimize.p1"),
        (lambda s: s.split("[limits]")[0], "needs a [limits] table"),
        (lambda s: s + "\n[extra]\n", "unknown table [extra]"),
        (lambda s: s.replace("[robot]", "[robot"), "not valid TOML"),
    ],
)
def test_malformed_configs(tmp_path, mutate, expect, cli):
    path = _write(tmp_path, mutate(GOOD))
    with pytest.raises(deltaph.ConfigError) as info:
        deltaph.load_config(path)
    assert expect in str(info.value) and str(path) in str(info.value)
    r = cli("check", path)
    assert r.returncode == 2 and expect in r.stderr and r.stderr.count("\n") == 1


def test_missing_file():
    with pytest.raises(deltaph.ConfigError, match="no such file"):
        deltaph.load_config("/nonexistent/cell.toml")


def test_load_config_round_trip():
    cfg = deltaph.load_config(EXAMPLES / "case1_eq2_mounting.toml")
    assert cfg.task.case == 1 and cfg.limits.velocity == ((-4.0, 4.0),) * 3
    assert cfg.robot.arm_angles[0] == 0.0 and cfg.optimize.p1 == "auto" and cfg.optimize.method == "bracket"


@pytest.mark.slow
def test_plot_without_matplotlib_names_the_extra(tmp_path):
    blocker = tmp_path / "block"
    (blocker / "matplotlib").mkdir(parents=True)
    (blocker / "matplotlib" / "__init__.py").write_text("raise ImportError('blocked for the test')\n")
    env = dict(os.environ, PYTHONPATH=str(blocker))
    r = run_subprocess("plan", EXAMPLES / "case2.toml", "--plot", tmp_path / "x.png", env=env)
    assert r.returncode == 2
    assert "pip install matplotlib" in r.stderr and "deltaph[plot]" not in r.stderr  # deltaph is on no index
    r = run_subprocess("demo", "--out", tmp_path / "d", env=env)
    assert r.returncode == 0 and "no plot" in r.stdout and (tmp_path / "d" / "case2.csv").exists()


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("0*.py")))
@pytest.mark.slow
def test_numbered_examples_run(script, tmp_path):
    r = subprocess.run([sys.executable, str(EXAMPLES / script), str(tmp_path)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_console_script_is_installed():
    import sysconfig

    exe = Path(sysconfig.get_path("scripts")) / "deltaph"
    assert exe.exists(), f"{exe} missing: the [project.scripts] entry point was not installed"
    r = subprocess.run([str(exe), "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"deltaph {deltaph.__version__}"
