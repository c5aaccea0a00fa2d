"""`deltaph payload`: the binding limit named on each row is the one that sets the move time (checked
by relaxing each limit and replanning), and the table stays readable (short rows, the explanation of
the percentages once)."""

import dataclasses
import re
from pathlib import Path

import pytest
from deltaph.cli import main
from deltaph.io import load_config
from deltaph.optimize import OptimizeOptions, optimize_p1, plan_time_optimal

ROOT = Path(__file__).resolve().parent.parent

# A user's cell: R 0.2 m, r 0.05 m, arms 0.35/0.9 m, joint limits 6 rad/s, 120 rad/s², 5000 rad/s³
# and a 25 N·m torque limit that binds from the first kilogram. The task's accelerations are low
# enough for the paper planner up to 3 kg (jerk binds at 0 kg, torque at 3 kg); the jerk-limited
# time-optimal plan rides the jerk and the torque limit at once.
USER_CELL = """
[robot]
base_radius = 0.200
platform_radius = 0.050
upper_arm = 0.350
lower_arm = 0.900
arm_angles = [1.5707963267948966, 3.6651914291880923, 5.759586531581288]

[task]
pick = [-0.150, 0.0, -0.850]
place = [0.150, 0.0, -0.850]
clearance_z = -0.820
transition = 0.020
vertical_accel = 6.0
horizontal_accel = 12.0

[limits]
position = [-0.6, 1.4]
velocity = 6.0
acceleration = 120.0
jerk = 5000.0
torque = 25.0

[dynamics]
arm_inertia = 0.05
arm_mass = 1.0
arm_com = 0.175
elbow_mass = 0.1
forearm_mass = 0.3
platform_mass = 0.6
payload = 1.0
forearm_split = 0.6666666666666666
gravity = 9.81

# bracket finds the paper's p1 to 1e-3; the default interior-point stops up to ~1 % short of the
# binding limit, where relaxing a limit that does not bind can still move its iterate (by ~2e-4).
[optimize]
method = "bracket"
"""

ROW = re.compile(r"^\s*(?:(?P<payload>\d+\.\d+)\s+)?(?P<planner>paper|time-optimal)\s+(?P<rest>.*)$")
#: A relaxed limit that binds shortens these moves by 0.08 % or more; one that does not changes them by < 1e-6.
DROP = 2e-4


def run(capsys, *argv):
    assert main(["payload", *map(str, argv)]) == 0
    return capsys.readouterr().out


def rows(out):
    """(payload, planner, duration or None, binding column) per table row."""
    found, payload = [], None
    for line in out.splitlines()[1:]:
        m = ROW.match(line)
        if m is None and found and line.startswith(" " * 56) and line.strip():
            # More binding limits than fit on the row, under its binding column.
            found[-1] = (*found[-1][:3], f"{found[-1][3]} {line.strip()}")
            continue
        if m is None:
            break
        if m["payload"] is not None:
            payload = float(m["payload"])
        cols = m["rest"].split(None, 3)
        found.append((payload, m["planner"], None if cols[0] == "—" else float(cols[0]), cols[3]))
    return found


def replan(cfg, payload, planner, limits):
    dyn = cfg.dynamics.with_payload(payload)
    if planner == "paper":
        opt = cfg.optimize or OptimizeOptions(method="bracket")
        if opt.method == "time-optimal":
            opt = dataclasses.replace(opt, method="bracket")
        return optimize_p1(cfg.task, cfg.robot, limits, options=opt, dynamics=dyn).duration
    return plan_time_optimal(cfg.task, cfg.robot, limits, dynamics=dyn).duration


def relaxed(limits, quantity, factor=1.1):
    return limits.replace(**{quantity: [(lo * factor, hi * factor) for lo, hi in getattr(limits, quantity)]})


@pytest.fixture(scope="module")
def user_cell(tmp_path_factory):
    path = tmp_path_factory.mktemp("payload") / "user.toml"
    path.write_text(USER_CELL)
    return path


def test_binding_matches_relax_and_replan(user_cell, capsys):
    out = run(capsys, user_cell, "--max", 3, "--steps", 1)
    table = rows(out)
    assert [(p, pl) for p, pl, _, _ in table] == [(0.0, "paper"), (0.0, "time-optimal"), (3.0, "paper"), (3.0, "time-optimal")]
    cfg = load_config(user_cell)
    tied = 0
    for payload, planner, duration, binding in table:
        assert duration is not None, binding
        named = set(re.findall(r"joint \d (\w+) \d+\.\d %", binding))
        assert named, binding
        tied += len(named) > 1
        base = replan(cfg, payload, planner, cfg.limits)
        assert base == pytest.approx(duration, abs=1e-5)
        drops = set()
        for q in cfg.limits.quantities:
            t = replan(cfg, payload, planner, relaxed(cfg.limits, q))
            if t < base * (1 - DROP):
                drops.add(q)
            else:
                assert t == pytest.approx(base, rel=1e-5), (payload, planner, q, t, base)
        assert named == drops, (payload, planner, binding)
    # The user's report: jerk alone was named while the torque set the time; both bind here.
    assert tied >= 2
    assert all("torque" in b for p, pl, _, b in table if pl == "time-optimal")


def test_short_rows_and_the_explanation_once(user_cell, capsys):
    out = run(capsys, user_cell, "--max", 4, "--steps", 2)
    assert max(len(line) for line in out.splitlines()) <= 140, out
    assert out.count("fraction of the way") == 1, out
    # The 4 kg paper entry is infeasible: a short reason on the row, the diagnosis once below.
    infeasible = [line for line in out.splitlines() if "infeasible [" in line]
    assert len(infeasible) == 1 and "joint 2 torque" in infeasible[0] and "try horizontal_accel" in infeasible[0]
    assert " ".join(out.split()).count("no p1 in [0.05, 2] meets every joint limit") == 1


def test_autonox_table(capsys):
    out = run(capsys, ROOT / "examples" / "autonox_rl5.toml", "--max", 6, "--steps", 2)
    lines = out.splitlines()
    assert max(len(line) for line in lines) <= 140, out
    assert out.count("fraction of the way") == 1, out
    table = rows(out)
    assert len(table) == 6
    assert all(re.fullmatch(r"joint \d torque \d+\.\d % \([A-G]-[A-G]\)", b) for _, _, d, b in table if d is not None), out
    # 6 kg needs more torque than the paper's fixed accelerations allow; the time-optimal plan slows down instead.
    assert table[4][2] is None and table[4][3].startswith("infeasible [1]: joint 1 torque")
    assert table[5][2] is not None


def test_the_python_table_is_the_cli_table(user_cell, capsys):
    """``deltaph.study.payload_table`` is the one home of the study: its entries name the binding
    limits the CLI rows name, with the same move times, and ``to_text()`` is what the CLI prints."""
    import numpy as np
    from deltaph.study import binding_margins, payload_table, short_margin

    out = run(capsys, user_cell, "--max", 4, "--steps", 2)
    cfg = load_config(user_cell)
    table = payload_table(cfg.task, cfg.robot, cfg.dynamics, cfg.limits, np.linspace(0.0, 4.0, 3), cfg.optimize)
    text = table.to_text()
    assert max(len(line) for line in text.splitlines()) <= 140, text
    assert text + "\n" == out
    entries = [(r.payload, e) for r in table.rows for e in r.entries]
    cli = rows(out)
    assert [(p, e.planner) for p, e in entries] == [(p, pl) for p, pl, _, _ in cli]
    for (_, e), (_, _, duration, binding) in zip(entries, cli, strict=True):
        if e.feasible:
            assert e.duration == pytest.approx(duration, abs=1e-5)
            assert e.binding_margins == binding_margins(list(e.margins)) and e.binding_margins
            assert binding == ", ".join(short_margin(m) for m in e.binding_margins)
        else:
            assert duration is None and e.error is not None and str(e.error) == e.binding
            assert binding.startswith("infeasible [1]: " + short_margin(e.error.margin))
