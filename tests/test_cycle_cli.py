"""The cell, drive and cycle tables of the TOML, the `deltaph cycle` and `deltaph compare`
commands, the clearance check of `plan`/`check`, drive conventions and the CSV units line."""

import csv
import json
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph.io import DriveConvention, load_config

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

BASE = """
[robot]
base_radius = 0.150
platform_radius = 0.051
upper_arm = 0.325
lower_arm = 0.800

[task]
pick = [-0.100, 0.0, -0.800]
place = [0.100, 0.0, -0.800]
clearance_z = {zc}
transition = 0.020
vertical_accel = 15.0
horizontal_accel = 30.0

[optimize]
p1 = 0.5
"""

CELL = """
[cell]
tool_offset = [0.0, 0.0, -0.001]
margin = 0.002

[[cell.partitions]]
min = [-0.005, -0.2, -0.85]
max = [0.005, 0.2, -0.78]

[[cell.partitions]]
min = [0.3, 0.3, -0.9]
max = [0.35, 0.4, -0.7]

[cell.part]
min = [-0.01, -0.01, -0.015]
max = [0.01, 0.01, 0.0]
"""

CYCLE = """
[cycle]
dwell = 0.04
returning = {returning}

[[cycle.moves]]
pick = [-0.100, 0.0, -0.800]
place = [0.100, 0.0, -0.800]

[[cycle.moves]]
pick = [-0.100, 0.05, -0.800]
place = [0.100, 0.05, -0.800]
"""


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def cell_toml(cell):
    """A Cell written back as the [cell] table."""
    out = ["[cell]", f"tool_offset = {list(cell.tool_offset)}", f"margin = {cell.margin!r}"]
    for b in cell.partitions:
        out += ["[[cell.partitions]]", f"min = {list(b.min)}", f"max = {list(b.max)}"]
    if cell.part is not None:
        out += ["[cell.part]", f"min = {list(cell.part.min)}", f"max = {list(cell.part.max)}"]
    return "\n".join(out) + "\n"


def test_cell_table_round_trip(tmp_path):
    cfg = load_config(write(tmp_path, BASE.format(zc=-0.76) + CELL))
    cell = cfg.cell
    assert cell is not None and len(cell.partitions) == 2
    assert cell.partitions[0] == deltaph.Box(min=(-0.005, -0.2, -0.85), max=(0.005, 0.2, -0.78))
    assert cell.part == deltaph.Box(min=(-0.01, -0.01, -0.015), max=(0.01, 0.01, 0.0))
    assert cell.tool_offset == (0.0, 0.0, -0.001) and cell.margin == 0.002
    again = load_config(write(tmp_path, BASE.format(zc=-0.76) + cell_toml(cell), "d.toml")).cell
    assert again.partitions == cell.partitions and again.part == cell.part
    assert again.tool_offset == cell.tool_offset and again.margin == cell.margin


@pytest.mark.parametrize(
    ("snippet", "match"),
    [
        ("[cell]\n[[cell.partitions]]\nmin = [0, 0, 0]\n", "cell.partitions"),
        ("[cell]\n[[cell.partitions]]\nmin = [0, 0, 1]\nmax = [1, 1, 0]\n", "cell.partitions"),
        ("[cell]\nwall = 1\n", "unknown key cell.wall"),
        ("[drive]\ndirection = [1, 2, 1]\n", "drive.direction"),
        ("[cycle]\ndwell = 0.1\n", "missing key cycle.moves"),
        ("[cycle]\n[[cycle.moves]]\npick = [0, 0, -0.8]\n", "cycle.moves"),
    ],
)
def test_bad_tables_name_the_key(tmp_path, snippet, match):
    with pytest.raises(deltaph.ConfigError, match=match):
        load_config(write(tmp_path, BASE.format(zc=-0.76) + snippet))


def test_plan_exits_3_on_a_collision(tmp_path, cli):
    # clearance_z = -0.79 puts the part's bottom 25 mm below the wall's top
    cfg = write(tmp_path, BASE.format(zc=-0.79) + CELL)
    r = cli("plan", cfg)
    assert r.returncode == 3, r.stderr
    err = r.stderr
    assert err.count("\n") == 1 and "collision" in err and "partition 1" in err and "at t = " in err and "penetrates" in err
    r = cli("check", cfg)
    assert r.returncode == 3 and "partition 1" in r.stdout
    ok = write(tmp_path, BASE.format(zc=-0.76) + CELL, "ok.toml")
    r = cli("plan", ok)
    assert r.returncode == 0, r.stderr
    assert "clears every partition" in r.stdout


def test_cli_cycle(tmp_path, cli):
    cfg = write(tmp_path, BASE.format(zc=-0.76) + CELL + CYCLE.format(returning="true"))
    csv_path, json_path = tmp_path / "cy.csv", tmp_path / "cy.json"
    r = cli("cycle", cfg, "--csv", csv_path, "--json", json_path, "--joint-names", "a,b,c")
    assert r.returncode == 0, r.stderr
    assert "picks/min" in r.stdout and "return 2" in r.stdout and "dwell at place 2" in r.stdout
    res = deltaph.plan_cycle(
        deltaph.DeltaRobot.paper(),
        [((-0.1, 0, -0.8), (0.1, 0, -0.8)), ((-0.1, 0.05, -0.8), (0.1, 0.05, -0.8))],
        cell=load_config(cfg).cell,
        dwell=0.04,
    )
    assert f"{res.picks_per_minute:.1f} picks/min" in r.stdout
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("# units: t [s], x [m]") and "theta1 [rad]" in lines[0] and lines[1].startswith("t,x,y,z")
    assert len(lines) - 2 == res.trajectory.tick_count(1000.0)
    assert json.loads(json_path.read_text())["joint_trajectory"]["joint_names"] == ["a", "b", "c"]
    r = cli("cycle", write(tmp_path, BASE.format(zc=-0.76), "nocycle.toml"))
    assert r.returncode == 2 and "[cycle]" in r.stderr


@pytest.mark.slow
def test_cli_compare(tmp_path, cli):
    r = cli("compare", "--plot", tmp_path / "figs")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "ref. [4], Fig. 14" in out and "Fig. 15" in out and "Fig. 16" in out
    assert "both baselines collide, the door path clears the partition" in out
    for name in ("section_4_3.png", "cell_3d.html"):
        assert (tmp_path / "figs" / name).stat().st_size > 10_000


def test_drive_convention_round_trip():
    d = DriveConvention(offset=(0.1, -0.2, 0.3), direction=(1, -1, -1), joint_names=("a", "b", "c"))
    rng = np.random.default_rng(7)
    th = rng.uniform(-1, 1, (50, 3))
    assert np.allclose(d.position_from_drive(d.position(th)), th, atol=1e-15)
    assert np.allclose(d.rate_from_drive(d.rate(th)), th)
    assert np.allclose(d.position(th)[:, 1], -th[:, 1] - 0.2)
    with pytest.raises(deltaph.InvalidInputError):
        DriveConvention(direction=(1, 0, 1))
    with pytest.raises(deltaph.InvalidInputError):
        DriveConvention(joint_names=("a", "a", "b"))


def test_drive_applies_at_the_edge_only(robot, case1, tmp_path):
    from deltaph.io.export import to_joint_trajectory_msg, write_csv

    traj = deltaph.plan(case1, 0.5)
    d = DriveConvention(offset=(0.0, 0.5, 0.0), direction=(-1, 1, -1), joint_names=("x1", "x2", "x3"))
    js = traj.joint_trajectory(robot, 1000.0)
    # the stream in the drive's convention equals the converted joint trajectory, tick for tick
    got = np.array([th for _, th, _, _ in d.stream(traj, robot, 0.001)])
    np.testing.assert_allclose(got, d.position(js.theta), atol=1e-12)
    s, buf = d.stream(traj, robot, 0.001), np.zeros(10)
    s.next_into(buf)
    s.next_into(buf)
    np.testing.assert_allclose(buf[1:4], d.position(js.theta[1]), atol=1e-12)
    np.testing.assert_allclose(buf[4:7], d.rate(js.omega[1]), atol=1e-12)
    # export
    msg = to_joint_trajectory_msg(js, drive=d)
    assert msg["joint_names"] == ["x1", "x2", "x3"]
    np.testing.assert_allclose(msg["points"][100]["positions"], d.position(js.theta[100]))
    assert to_joint_trajectory_msg(js, joint_names=["p", "q", "r"], drive=d)["joint_names"] == ["p", "q", "r"]
    write_csv(tmp_path / "d.csv", traj, robot, 1000.0, drive=d)
    with open(tmp_path / "d.csv") as f:
        rows = [r for r in csv.reader(f) if not r[0].startswith("#")]
    data = np.array(rows[1:], float)
    np.testing.assert_allclose(data[:, 10:13], d.position(js.theta), atol=1e-9)
    # the planner is untouched: the trajectory's own joint values are deltaph's
    np.testing.assert_allclose(traj.joint_trajectory(robot, 1000.0).theta, js.theta)


def test_csv_units_line_keeps_parsers_working(robot, case1, tmp_path):
    from deltaph.io.export import CSV_COLUMNS, write_csv

    n = write_csv(tmp_path / "u.csv", deltaph.plan(case1, 0.5), robot, 500.0)
    data = np.loadtxt(tmp_path / "u.csv", delimiter=",", skiprows=2)
    assert data.shape == (n, len(CSV_COLUMNS))
    head = (tmp_path / "u.csv").read_text().splitlines()[:2]
    assert head[0].startswith("# ") and head[1].split(",") == CSV_COLUMNS


def test_cycle_3d_plot_renders(robot, tmp_path):
    pytest.importorskip("matplotlib")
    from deltaph import plots

    cfg_cell = deltaph.Cell([deltaph.Box(min=(-0.005, -0.2, -0.85), max=(0.005, 0.2, -0.78))], margin=0.002)
    r = deltaph.plan_cycle(robot, [((-0.1, 0, -0.8), (0.1, 0, -0.8))], cell=cfg_cell)
    assert plots.plot_cell_3d(r.trajectory, robot, cfg_cell, tmp_path / "cycle3d.png").stat().st_size > 10_000


@pytest.mark.slow
def test_joint_plot_labels_phases_and_marks_broken_limits(robot, case1, tmp_path):
    pytest.importorskip("matplotlib")
    from deltaph import plots

    assert plots._phase_label("2 B-C") == "B-C"
    assert plots._phase_label("move 2: 5 E-F") == "E-F"
    assert plots._phase_label("dwell 1 at pick") == "dwell"
    plt = plots._pyplot()
    fig, ax = plt.subplots()
    t = np.linspace(0, 1, 11)
    data = np.column_stack([t, -t, 0 * t])
    plots._mark_broken(ax, t, data, np.array([-1.0, -0.45, -1.0]), np.array([0.75, 1.0, 1.0]))
    red = [ln for ln in ax.lines if ln.get_color() == "r"]
    assert [len(ln.get_xdata()) for ln in red] == [3, 6]  # t in {0.8, 0.9, 1} on joint 1, t in {0.5 .. 1} on joint 2
    plots._label_phases(ax, deltaph.plan(case1, 0.5))
    assert [x.get_text() for x in ax.texts] == ["A-B", "B-C", "C-D", "D-E", "E-F", "F-G"]
    plt.close(fig)
    tight = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=20.0)
    cyc = deltaph.plan_cycle(robot, [((-0.1, 0, -0.8), (0.1, 0, -0.8))], clearance_z=-0.77)
    assert plots.plot_trajectory(cyc.trajectory, robot, tmp_path / "cyc.png", tight).stat().st_size > 10_000
