"""The pictures read right: the plan plot shows the cell's partitions, a jerk panel when jerk is
limited, every joint, and the config's name; the cycle plot names its steps and gives the picks
per minute; a 1-D map is a line plot with its legend off the data; the simulator plots show the
settling after the plan's end T and the torque limits. Tested through the figure objects."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import deltaph  # noqa: E402
from deltaph import plots  # noqa: E402
from deltaph.cli import main  # noqa: E402
from deltaph.cycle import step_names  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import AxesImage  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture
def figures(monkeypatch):
    """Every figure a command saves, in order (saved as usual)."""
    saved: list[Figure] = []
    original = Figure.savefig

    def savefig(self, *args, **kwargs):
        saved.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", savefig)
    return saved


@pytest.fixture
def jerk_cell(tmp_path):
    """The two-picks cell (a partition in [cell]) with a joint jerk limit, planned time-optimally."""
    text = (EXAMPLES / "cycle_two_picks.toml").read_text()
    text = text.replace("acceleration = 120.0\n", "acceleration = 120.0\njerk = 8000.0\n", 1)
    text = text.replace('method = "bracket"', 'method = "time-optimal"', 1)
    path = tmp_path / "walled_jerky.toml"
    path.write_text(text)
    return path


def _axis(fig, ylabel):
    found = [a for a in fig.axes if ylabel in a.get_ylabel()]
    assert len(found) == 1, [a.get_ylabel() for a in fig.axes]
    return found[0]


def _renderer(fig):
    """A renderer of ``fig`` laid out as saved (a closed figure has lost its Agg canvas)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    return renderer


def _overlaps(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_plan_plot_draws_the_partitions_the_jerk_every_joint_and_the_name(jerk_cell, tmp_path, figures):
    assert main(["plan", str(jerk_cell), "--plot", str(tmp_path / "plan.png")]) == 0
    (fig,) = figures
    assert "walled_jerky" in fig.get_suptitle() and "Case" not in fig.get_suptitle()
    jerk = _axis(fig, "jerk")
    assert max(np.abs(ln.get_ydata()).max() for ln in jerk.lines[:3]) > 1000.0  # the jerk itself, rad/s³
    assert any(ln.get_ydata()[0] == pytest.approx(8000.0) for ln in jerk.lines[3:])  # its limit drawn
    # The partition min (-0.005, -0.2, -0.85), max (0.005, 0.2, -0.78) in the plane of the move along +x
    # from the pick at x = -0.1: ξ from 0.095 to 0.105 m, z from -0.85 to -0.78 m.
    path = _axis(fig, "z [m]")
    (box,) = [p for p in path.patches if isinstance(p, Rectangle)]
    assert box.get_xy() == pytest.approx((0.095, -0.85))
    assert (box.get_width(), box.get_height()) == pytest.approx((0.010, 0.070))
    assert "partition" in [t.get_text() for t in path.get_legend().get_texts()]
    theta = _axis(fig, "joint position")
    styles = [(ln.get_linestyle(), ln.get_linewidth()) for ln in theta.lines[:3]]
    assert [ln.get_label() for ln in theta.lines[:3]] == ["θ1", "θ2", "θ3"]
    assert len(set(styles)) == 3  # θ2 drawn exactly under θ3 still shows


def test_jerk_panel_only_when_jerk_is_limited_or_asked_for():
    cfg = deltaph.load_config(EXAMPLES / "case1.toml")
    traj = deltaph.plan(cfg.task, 0.5)
    plain = plots.trajectory_figure(traj, cfg.robot, cfg.limits)
    asked = plots.trajectory_figure(traj, cfg.robot, cfg.limits, jerk=True)
    limited = plots.trajectory_figure(traj, cfg.robot, cfg.limits.replace(jerk=9000.0))
    assert not any("jerk" in a.get_ylabel() for a in plain.axes)
    assert all(any("jerk" in a.get_ylabel() for a in f.axes) for f in (asked, limited))
    assert plain.get_suptitle().startswith("T_all = ") and "Case" not in plain.get_suptitle()


def test_cycle_plot_names_its_steps_and_gives_the_picks_per_minute():
    robot = deltaph.load_config(EXAMPLES / "cycle_two_picks.toml").robot
    moves = [((-0.1, 0, -0.8), (0.1, 0, -0.8)), ((-0.1, 0.05, -0.8), (0.1, 0.05, -0.8))]
    cyc = deltaph.plan_cycle(robot, moves, clearance_z=-0.77)
    fig = plots.trajectory_figure(cyc.trajectory, robot, title="two")
    names = step_names(cyc.trajectory)
    assert len(names) >= 6 and "move 2" in names
    for a in fig.axes[:5]:  # every time panel
        assert [t.get_text() for t in a.texts] == names
    assert fig.get_suptitle().startswith("two: ")
    assert f"{cyc.picks_per_minute:.1f} picks/min" in fig.get_suptitle()


def test_cycle_command_titles_its_plot_with_the_config_and_picks_per_minute(tmp_path, figures, capsys):
    config = EXAMPLES / "cycle_two_picks.toml"
    assert main(["cycle", str(config), "--plot", str(tmp_path / "c.png")]) == 0
    ppm = re.search(r"([\d.]+) picks/min", capsys.readouterr().out).group(1)
    (fig,) = figures
    assert fig.get_suptitle().startswith("cycle_two_picks: ") and f"{ppm} picks/min" in fig.get_suptitle()
    assert any(isinstance(p, Rectangle) for p in _axis(fig, "z [m]").patches)  # its [cell] partition


def test_a_1d_map_is_a_line_plot_with_its_legend_off_the_data(tmp_path, figures):
    picks, places = "--picks=-0.15:-0.05:5,0,-0.78", "--places=0.05:0.15:5,0,-0.78"  # `deltaph map --help`'s example
    assert main(["map", str(EXAMPLES / "case1.toml"), picks, places, "--plot", str(tmp_path / "m.png")]) == 0
    (fig,) = figures
    axes = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(axes) == 2
    renderer = _renderer(fig)
    for a, xs in zip(axes, (np.linspace(-0.15, -0.05, 5), np.linspace(0.05, 0.15, 5)), strict=True):
        assert not any(isinstance(im, AxesImage) for im in a.get_images()) and not a.collections[1:]
        (mean,) = [ln for ln in a.lines if len(ln.get_xdata()) == 5]
        np.testing.assert_allclose(mean.get_xdata(), xs)
        assert np.all((mean.get_ydata() > 10.0) & (mean.get_ydata() < 200.0))  # picks per minute
        assert not _overlaps(a.get_legend().get_window_extent(renderer), a.get_window_extent(renderer))


def test_a_2d_map_keeps_its_heatmap_with_the_legend_off_the_data():
    from deltaph.study import cycle_time_map

    robot = deltaph.load_config(EXAMPLES / "case1.toml").robot
    grid = np.array([(x, y, -0.78) for x in (-0.15, -0.1) for y in (-0.02, 0.02)])
    res = cycle_time_map(robot, None, grid, grid + [0.25, 0.0, 0.0])
    fig = plots.cycle_time_map_figure(res, robot)
    renderer = _renderer(fig)
    for a in fig.axes[:2]:
        assert a.collections and not [ln for ln in a.lines if len(ln.get_xdata()) > 1]
        assert not _overlaps(a.get_legend().get_window_extent(renderer), a.get_window_extent(renderer))


def test_sim_plots_show_the_settling_after_t_and_the_torque_limits(tmp_path, figures):
    pytest.importorskip("mujoco")
    out = tmp_path / "track.png"
    assert main(["sim", str(EXAMPLES / "autonox_rl5.toml"), "--plot", str(out), "--json", str(tmp_path / "s.json")]) == 0
    T = json.loads((tmp_path / "s.json").read_text())["duration"]
    assert len(figures) == 2 and out.exists() and (tmp_path / "track_pd.png").exists()
    for fig in figures:
        for a in fig.axes:
            t = a.lines[0].get_xdata()
            assert t[-1] >= T + 0.09 and a.get_xlim()[1] >= T + 0.09  # the simulation's own samples past T
            assert [ln.get_xdata()[0] for ln in a.lines if ln.get_label() == "end of the plan T"] == pytest.approx([T])
        for a in fig.axes[2:]:  # τ1, τ2, τ3: the limit of examples/autonox_rl5.toml, 360 N·m
            levels = sorted(ln.get_ydata()[0] for ln in a.lines if ln.get_color() == "m")
            assert levels == pytest.approx([-360.0, 360.0])
