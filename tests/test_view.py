"""``deltaph view``: the page draws the robot's real geometry (platform centre by forward
kinematics, arm and forearm lengths, the config's boxes, station origins), holds everything it
needs inline (no network), and renders in a real browser (headless Chromium) without a script
error, with the robot visible."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph.io.config import load_config
from deltaph.view import BeltItem, PartTrack, Scene, scene_of_config, scene_of_trajectory, write_html
from deltaph.view.scene import COLORS, FRAME_DENSITY, MAX_FRAMES, frame_count

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def page_data(html: str) -> dict:
    """The scene data the page draws, read back from its <script type="application/json">."""
    m = re.search(r'<script type="application/json" id="deltaph-scene">(.*?)</script>', html, re.S)
    assert m is not None
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def cycle_page(tmp_path_factory):
    """The page of the two-pick cycle with its partition and carried part, and its data."""
    out = tmp_path_factory.mktemp("view") / "cycle.html"
    scene = scene_of_config(EXAMPLES / "cycle_two_picks.toml")
    write_html(scene, out)
    html = out.read_text(encoding="utf-8")
    return out, scene, page_data(html)


def _move():
    cfg = load_config(EXAMPLES / "case2.toml")
    traj = deltaph.plan(cfg.task, 0.5, robot=cfg.robot)
    return cfg, traj


# --- geometry ---------------------------------------------------------------------------------


def test_platform_centre_is_the_forward_kinematics_of_the_drawn_joint_angles():
    cfg, traj = _move()
    robot = cfg.robot
    scene = scene_of_trajectory(traj, robot, limits=cfg.limits)
    track = scene.robots[0]
    t = scene.frame_times()
    pose = track.pose(t)
    # the drawn pose is the robot's forward kinematics of the drawn joint angles ...
    assert np.allclose(pose["platform"], robot.forward(pose["theta"]), rtol=0, atol=1e-12)
    # ... and those angles are the planned motion's: the platform is where the plan puts it
    assert np.allclose(pose["platform"], traj.sample(t)[0], rtol=0, atol=1e-9)
    data = page_data(scene.html())
    r = data["robots"][0]
    assert len(data["t"]) == len(t) == frame_count(traj.duration)
    assert np.allclose(r["p"], traj.sample(data["t"])[0], rtol=0, atol=1e-9)
    assert np.allclose(r["theta"], robot.inverse(traj.sample(data["t"])[0]), rtol=0, atol=1e-9)


def test_each_arm_and_forearm_has_the_robots_length(cycle_page):
    _, scene, data = cycle_page
    robot = scene.robots[0].robot
    r = data["robots"][0]
    base, elbows, joints = np.asarray(r["base"]), np.asarray(r["elbows"]), np.asarray(r["joints"])
    upper = np.linalg.norm(elbows - base[None, :, :], axis=2)
    fore = np.linalg.norm(joints - elbows, axis=2)
    assert upper.shape == fore.shape == (len(data["t"]), 3)
    assert np.allclose(upper, robot.upper_arm, rtol=0, atol=2e-9)
    assert np.allclose(fore, robot.lower_arm, rtol=0, atol=2e-9)
    # the platform joints sit at radius r from the drawn platform centre, along the arm angles
    phi = np.asarray(robot.arm_angles)
    radial = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(3)])
    assert np.allclose(joints - np.asarray(r["p"])[:, None, :], robot.platform_radius * radial, rtol=0, atol=2e-9)
    # and the motors at radius R in the base plane
    assert np.allclose(base, robot.base_radius * radial, rtol=0, atol=1e-9)
    # the frames move: the page is an animation of the plan, not one pose repeated
    assert np.ptp(np.asarray(r["p"])[:, 0]) > 0.15


def test_boxes_are_the_configs_partitions_and_the_part_rides_with_the_tool(cycle_page):
    _, scene, data = cycle_page
    cfg = load_config(EXAMPLES / "cycle_two_picks.toml")
    assert [(b["min"], b["max"]) for b in data["boxes"]] == [(list(b.min), list(b.max)) for b in cfg.cell.partitions]
    part = data["parts"][0]
    assert part["min"] == list(cfg.cell.part.min) and part["max"] == list(cfg.cell.part.max)
    k = next(i for i, q in enumerate(part["pos"]) if q is not None)
    tool = np.asarray(data["robots"][0]["p"][k]) + np.asarray(cfg.cell.tool_offset)
    assert np.allclose(part["pos"][k], tool, atol=1e-9)


def test_a_robot_origin_shifts_everything_drawn():
    cfg = load_config(EXAMPLES / "cycle_two_picks.toml")
    traj = deltaph.plan(cfg.cell.task(cfg.task.pick, cfg.task.place, transition=0.02, vertical_accel=15, horizontal_accel=30), 0.5)
    o = np.array([1.5, -0.25, 0.1])
    a = page_data(scene_of_trajectory(traj, cfg.robot, cfg.cell, limits=cfg.limits).html())
    b = page_data(scene_of_trajectory(traj, cfg.robot, cfg.cell, limits=cfg.limits, origin=tuple(o)).html())
    for key in ("base", "plate", "elbows", "joints", "p"):
        assert np.allclose(np.asarray(b["robots"][0][key]), np.asarray(a["robots"][0][key]) + o, atol=1e-9), key
    for x, y in zip(a["boxes"], b["boxes"], strict=True):
        assert np.allclose(y["min"], np.asarray(x["min"]) + o) and np.allclose(y["max"], np.asarray(x["max"]) + o)
    for x, y in zip(a["paths"], b["paths"], strict=True):
        assert np.allclose(y["points"], np.asarray(x["points"]) + o, atol=1e-9)
    for x, y in zip(a["markers"], b["markers"], strict=True):
        assert np.allclose(y["pos"], np.asarray(x["pos"]) + o, atol=1e-9)
    # the unshifted values are the robot's own: joint angles do not change with the origin
    assert np.allclose(a["robots"][0]["theta"], b["robots"][0]["theta"], atol=1e-12)


def test_a_line_of_stations_with_a_belt_and_parts():
    """Several robots at their origins, a belt with a speed and parts given as (position, time)."""
    cfg, traj = _move()
    stations = [scene_of_trajectory(traj, cfg.robot, origin=(x, 0.0, 0.0), name=f"station {k + 1}") for k, x in enumerate((0.0, 1.0))]
    t = np.linspace(0.0, 1.0, 11)
    belt = BeltItem(start=(-0.5, -0.3, -0.8), direction=(1.0, 0.0, 0.0), length=2.0, width=0.2, speed=0.4)
    part = PartTrack(t, np.column_stack([-0.5 + 0.4 * t, np.full_like(t, -0.3), np.full_like(t, -0.8)]))
    scene = Scene.combine(stations, title="a line")
    scene.belts.append(belt)
    scene.parts.append(part)
    data = page_data(scene.html())
    assert [r["name"] for r in data["robots"]] == ["station 1", "station 2"]
    assert np.allclose(np.asarray(data["robots"][1]["p"]) - np.asarray(data["robots"][0]["p"])[0 : len(data["robots"][1]["p"])], [1, 0, 0])
    assert data["t"][-1] == pytest.approx(1.0) and len(data["t"]) == frame_count(1.0)
    assert np.allclose(data["belts"][0]["corners"], [[-0.5, -0.4, -0.8], [1.5, -0.4, -0.8], [1.5, -0.2, -0.8], [-0.5, -0.2, -0.8]])
    pos = np.asarray(data["parts"][0]["pos"], dtype=float)
    assert np.allclose(pos[:, 0], -0.5 + 0.4 * np.asarray(data["t"]))


def test_frames_are_sampled_at_a_modest_capped_rate():
    assert frame_count(0.0) == 1
    assert frame_count(2.0) == int(2.0 * FRAME_DENSITY) + 1
    assert frame_count(1000.0) == MAX_FRAMES


def test_the_binding_limit_is_marked_where_and_when_it_binds():
    cfg, traj = _move()
    ms = deltaph.margins(traj, cfg.robot, cfg.limits)
    data = page_data(scene_of_trajectory(traj, cfg.robot, margins=ms).html())
    binding = [m for m in data["markers"] if m["label"].startswith("binding")]
    assert len(binding) == 1
    assert binding[0]["time"] == pytest.approx(ms[0].time)
    assert np.allclose(binding[0]["pos"], traj.at_time(ms[0].time)[0], atol=1e-9)
    assert ms[0].quantity in binding[0]["label"]


# --- a self-contained page --------------------------------------------------------------------


def test_the_page_is_self_contained(cycle_page):
    out, _, _ = cycle_page
    html = out.read_text(encoding="utf-8")
    assert "http://" not in html and "https://" not in html
    assert not re.search(r"<(script|img|iframe|link)[^>]*\s(src|href)\s*=", html, re.I)
    for call in ("fetch(", "XMLHttpRequest", "import(", "WebSocket", "@import", "url("):
        assert call not in html, call
    assert html.count("<script") == 3  # the error hook, the data, the viewer: all inline
    assert out.stat().st_size < 400_000


def test_cli_view_writes_the_page(tmp_path):
    out = tmp_path / "cell.html"
    r = subprocess.run(
        [sys.executable, "-m", "deltaph", "view", str(EXAMPLES / "case2.toml"), "-o", str(out)], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout and "binding limit" in r.stdout
    data = page_data(out.read_text(encoding="utf-8"))
    assert data["title"].startswith("case2.toml")
    r = subprocess.run([sys.executable, "-m", "deltaph", "view", str(EXAMPLES / "case2.toml"), "--cycle"], capture_output=True, text=True)
    assert r.returncode == 2 and "[cycle]" in r.stderr


# --- a real browser ---------------------------------------------------------------------------


def chromium(*args: str) -> subprocess.CompletedProcess:
    """Headless Chromium with ``args``, its logging on stderr."""
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def screenshot(html: Path, png: Path, hash_: str = "", size: str = "1000,800") -> subprocess.CompletedProcess:
    """A screenshot of the page ``html`` (opened at ``#hash_``) into ``png``."""
    return chromium(f"--screenshot={png}", f"--window-size={size}", "--virtual-time-budget=5000", html.resolve().as_uri() + hash_)


def page_state(html: Path) -> dict[str, str]:
    """The page's <html> attributes after its scripts ran: data-deltaph-errors (the number of
    script errors the inline hook recorded) and data-deltaph-ready (frames, set once drawn)."""
    r = chromium("--dump-dom", "--virtual-time-budget=3000", html.resolve().as_uri())
    m = re.search(r"<html([^>]*)>", r.stdout)
    assert m is not None, r.stderr[-2000:]
    return dict(re.findall(r'(data-deltaph-[a-z]+)="([^"]*)"', m.group(1))) | {"stderr": r.stderr}


def colour_pixels(img: np.ndarray, hex_: str, tol: int = 12) -> int:
    rgb = np.array([int(hex_[i : i + 2], 16) for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(img[:, :, :3].astype(int) - rgb) <= tol, axis=2)))


needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (CI installs it: apt-get install chromium)")


@needs_chromium
def test_the_browser_draws_the_robot_without_a_script_error(cycle_page, tmp_path):
    Image = pytest.importorskip("PIL.Image")
    out, _, data = cycle_page
    state = page_state(out)
    assert state.get("data-deltaph-errors") == "0", state["stderr"][-2000:]
    assert state.get("data-deltaph-ready") == str(len(data["t"]))
    assert "Uncaught" not in state["stderr"]
    png = tmp_path / "shot.png"
    r = screenshot(out, png, "#t=0.15")
    assert r.returncode == 0 and png.exists(), r.stderr[-2000:]
    assert "Uncaught" not in r.stderr
    img = np.asarray(Image.open(png).convert("RGB"))
    assert img.shape[:2] == (800, 1000)
    assert img.std() > 10  # not blank
    # the upper arms' colour is used by nothing else: the three arms are drawn, 6 px wide
    assert colour_pixels(img, COLORS["upper_arm"]) > 600
    assert colour_pixels(img, COLORS["platform"]) > 100
    assert colour_pixels(img, COLORS["partition"], tol=60) > 100


@needs_chromium
def test_the_browser_check_sees_a_script_error(cycle_page, tmp_path):
    """The error hook is live: a page whose viewer throws reports it (so a 0 above means none)."""
    out, _, _ = cycle_page
    broken = tmp_path / "broken.html"
    html = out.read_text(encoding="utf-8").replace("var S = JSON.parse(", 'var S = JSON.parse("{" + ', 1)
    broken.write_text(html, encoding="utf-8")
    state = page_state(broken)
    assert state.get("data-deltaph-errors") not in (None, "0")
    assert "data-deltaph-ready" not in state
