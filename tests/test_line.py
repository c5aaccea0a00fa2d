"""A line of stations on one belt (``deltaph.Line``), its config tables and the ``intercept`` and
``line`` commands.

Oracles: the parts themselves (each given part accounted for exactly once, claimed by at most
one station), a rerun with the same seed, the same arrivals with a station more, each station's
motion against its limits (exact extremes, re-computed here with ``deltaph.margins``) and its cell,
and the local sweep against the same sweep on a Dask cluster.
"""

from __future__ import annotations

import math
import pickle

import deltaph
import numpy as np
import pytest
from deltaph.io.config import ConfigError, load_config
from deltaph.study import line_sweep

ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
DOOR = {"clearance_z": -0.75, "transition": 0.02}


def stations(n: int, spacing: float = 0.6, cell: deltaph.Cell | None = None) -> list[deltaph.Station]:
    return [
        deltaph.Station(
            robot=ROBOT, origin=(spacing * i, 0.0, 0.0), limits=LIMITS, place=(spacing * i + 0.15, -0.12, -0.78), cell=cell, **DOOR
        )
        for i in range(n)
    ]


def belt(speed: float = 0.25) -> deltaph.Conveyor:
    return deltaph.Conveyor(direction=(1.0, 0.0, 0.0), speed=speed)


def parts_of(seed: int, rate: float, duration: float, conveyor: deltaph.Conveyor) -> list[deltaph.Part]:
    return deltaph.arrivals(
        rate_per_min=rate, lateral=(-0.06, 0.06), start=(-0.6, 0.0, -0.8), duration=duration, conveyor=conveyor, seed=seed
    )


def check_accounted(res: deltaph.types.LineResult, parts: list[deltaph.Part], n_stations: int) -> None:
    """Every part once, in order; a picked part by one station whose job picks it; a missed part
    with every station's reason; each station's jobs in time order and within its limits."""
    assert [r.index for r in res.parts] == list(range(len(parts)))
    assert [r.part for r in res.parts] == parts
    picked = [r for r in res.parts if r.picked_by is not None]
    assert len(picked) + res.missed == len(parts)
    assert sum(len(s.jobs) for s in res.stations) == len(picked)
    for r in res.parts:
        if r.picked_by is None:
            assert r.reason and all(f"station {k}:" in r.reason for k in range(n_stations))
        else:
            jobs = [j for j in res.stations[r.picked_by].jobs if j.pick_time == r.pick_time]
            assert len(jobs) == 1 and r.pick_time >= r.part.time
    for k, s in enumerate(res.stations):
        for a, b in zip(s.jobs, s.jobs[1:], strict=False):
            assert b.start_time == pytest.approx(a.end_time, abs=1e-12)
        if s.trajectory is not None:
            ms = deltaph.margins(s.trajectory, ROBOT, LIMITS, 1000.0)
            assert max(m.used for m in ms) <= 1 + 1e-6, f"station {k}"
            assert s.worst_use <= 1 + 1e-6


@pytest.mark.slow
@pytest.mark.parametrize(
    ("seed", "n", "spacing", "speed", "rate", "duration"),
    # The 4-station line is loaded beyond what it can take (900 parts a minute on a 0.5 m/s belt),
    # with its stations close enough that parts reach the last one within the run: every station
    # picks, and some parts are missed by all four.
    [(1, 1, 0.6, 0.25, 160.0, 3.0), (2, 2, 0.6, 0.25, 160.0, 3.0), (3, 3, 0.6, 0.25, 160.0, 3.0), (4, 4, 0.45, 0.5, 900.0, 3.5)],
)
def test_every_part_is_picked_once_or_missed_with_a_reason(
    seed: int, n: int, spacing: float, speed: float, rate: float, duration: float
) -> None:
    conveyor = belt(speed)
    parts = parts_of(seed, rate, duration, conveyor)
    res = deltaph.Line(infeed=conveyor, stations=stations(n, spacing)).simulate(parts, duration=duration)
    check_accounted(res, parts, n)
    if n == 4:
        assert all(s.jobs for s in res.stations) and res.missed > 0, [len(s.jobs) for s in res.stations]
    again = deltaph.Line(infeed=conveyor, stations=stations(n, spacing)).simulate(
        parts_of(seed, rate, duration, conveyor), duration=duration
    )
    assert [(r.picked_by, r.pick_time) for r in again.parts] == [(r.picked_by, r.pick_time) for r in res.parts]


@pytest.mark.slow
def test_a_station_more_downstream_never_misses_more() -> None:
    conveyor = belt(0.4)
    parts = parts_of(7, 240.0, 2.5, conveyor)
    one = deltaph.Line(infeed=conveyor, stations=stations(1)).simulate(parts, duration=2.5)
    two = deltaph.Line(infeed=conveyor, stations=stations(2)).simulate(parts, duration=2.5)
    assert one.missed > 0, "the case must load one station beyond what it can take"
    assert two.missed <= one.missed
    # Upstream choices do not change: station 0 picks the same parts.
    assert [r.picked_by == 0 for r in one.parts] == [r.picked_by == 0 for r in two.parts]
    check_accounted(two, parts, 2)


def test_a_paper_station_is_slowed_to_its_limits() -> None:
    """The paper's phase laws know no joint limits: a station timed by them (accelerations the
    joints cannot follow) still picks, each move slowed to the limits (jerk included)."""
    conveyor = belt(0.3)
    parts = parts_of(5, 150.0, 2.0, conveyor)
    paper = [
        deltaph.Station(
            robot=ROBOT,
            limits=LIMITS,
            place=(0.15, -0.12, -0.78),
            method="paper",
            p1=0.5,
            vertical_accel=100.0,
            horizontal_accel=200.0,
            **DOOR,
        )
    ]
    res = deltaph.Line(infeed=conveyor, stations=paper).simulate(parts, duration=2.0)
    assert res.missed < len(parts), [r.reason for r in res.parts]
    check_accounted(res, parts, 1)


def test_share_and_nearest_share_the_parts() -> None:
    conveyor = belt()
    parts = parts_of(3, 120.0, 2.0, conveyor)
    share = deltaph.Line(infeed=conveyor, stations=stations(2), strategy="share", shares=[1, 1]).simulate(parts, duration=2.0)
    check_accounted(share, parts, 2)
    counts = [len(s.jobs) for s in share.stations]
    assert abs(counts[0] - counts[1]) <= 1
    nearest = deltaph.Line(infeed=conveyor, stations=stations(2), strategy="nearest").simulate(parts, duration=2.0)
    check_accounted(nearest, parts, 2)


def test_stations_clear_their_partitions() -> None:
    wall = deltaph.Box(min=(-0.02, 0.25, -0.9), max=(0.02, 0.3, -0.7))
    cell = deltaph.Cell([wall])
    conveyor = belt()
    parts = [deltaph.Part(position=(-0.5, y, -0.8), time=t, conveyor=conveyor) for t, y in ((0.0, 0.03), (0.7, -0.03))]
    res = deltaph.Line(infeed=conveyor, stations=stations(1, cell=cell)).simulate(parts, duration=3.0)
    assert res.missed == 0
    traj = res.stations[0].trajectory
    assert traj is not None and cell.check(traj).is_clear


def test_arrivals_are_poisson_and_repeatable() -> None:
    conveyor = belt()
    a = parts_of(11, 600.0, 60.0, conveyor)
    assert a == parts_of(11, 600.0, 60.0, conveyor) and a != parts_of(12, 600.0, 60.0, conveyor)
    gaps = np.diff([p.time for p in a])
    assert abs(len(a) - 600) < 4 * math.sqrt(600) and abs(gaps.mean() - 0.1) < 0.01
    ys = np.array([p.position[1] for p in a])
    assert ys.min() >= -0.06 and ys.max() <= 0.06
    assert pickle.loads(pickle.dumps(a[0])) == a[0]


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: deltaph.Line(infeed=belt(), stations=[]), "non-empty"),
        (lambda: deltaph.Line(infeed=belt(), stations=stations(1), strategy="random"), "strategy"),
        (lambda: deltaph.Line(infeed=belt(), stations=stations(2), strategy="share"), "shares"),
        (lambda: deltaph.arrivals(rate_per_min=-1.0, start=(0, 0, -0.8), duration=1.0, conveyor=belt()), "rate_per_min"),
        (lambda: deltaph.arrivals(rate_per_min=1e9, start=(0, 0, -0.8), duration=1e3, conveyor=belt()), "parts expected"),
        (lambda: deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0, 0), **DOOR), "three numbers"),
        (lambda: deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0.15, -0.12, -0.78), method="paper", **DOOR), "vertical_accel"),
        (lambda: deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0.15, -0.12, -0.78), method="fast", **DOOR), "method"),
    ],
)
def test_bad_lines_are_named(make, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(deltaph.InvalidInputError, match=match):
        make()


def test_a_bad_station_argument_is_raised_not_missed() -> None:
    """An argument every pick refuses (a grid too coarse for the planner) is the caller's error,
    raised naming the station, not every part reported missed with it."""
    conveyor = belt()
    bad = [*stations(1), deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0.75, -0.12, -0.78), origin=(0.6, 0, 0), nodes=5, **DOOR)]
    parts = parts_of(1, 400.0, 2.0, conveyor)
    with pytest.raises(deltaph.InvalidInputError, match="station 1: .*nodes"):
        deltaph.Line(infeed=conveyor, stations=bad).simulate(parts, duration=2.0)


@pytest.mark.slow
def test_a_sweep_on_dask_equals_the_local_sweep() -> None:
    distributed = pytest.importorskip("distributed")
    line = deltaph.Line(infeed=belt(), stations=stations(1))
    args = {"belt_speed": [0.1, 0.3], "rate_per_min": [90.0], "duration": 1.5, "start": (-0.6, 0.0, -0.8), "seed": 2}
    local = line_sweep(line, **args)
    with (
        distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = line_sweep(line, client=client, **args)
    for name in ("missed", "parts", "picks_per_minute"):
        np.testing.assert_array_equal(getattr(remote, name), getattr(local, name))
    assert local.parts.shape == (2, 1) and (local.parts > 0).all()


LINE_TOML = """
[robot]
base_radius = 0.150
platform_radius = 0.051
upper_arm = 0.325
lower_arm = 0.800

[task]
pick = [-0.140, 0.0, -0.780]
place = [0.15, -0.12, -0.78]
clearance_z = -0.750
transition = 0.020
vertical_accel = 15.0
horizontal_accel = 30.0

[limits]
position = 1.5
velocity = 8.0
acceleration = 300.0
jerk = 8000.0

[conveyor]
direction = [1.0, 0.0, 0.0]
speed = 0.25
{parts}

[line]
duration = 2.0
[[line.stations]]
origin = [0.0, 0.0, 0.0]
[[line.stations]]
origin = [0.6, 0.0, 0.0]

[arrivals]
rate_per_min = 120.0
start = [-0.6, 0.0, -0.8]
lateral = [-0.05, 0.05]
seed = 5
"""

PARTS = """[[conveyor.parts]]
position = [-0.3, 0.02, -0.8]
time = 0.0
[[conveyor.parts]]
position = [-0.3, -0.03, -0.8]
time = 0.3
"""


def test_the_config_reads_belts_parts_lines_and_detections(tmp_path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "cell.toml").write_text(LINE_TOML.format(parts=PARTS))
    cfg = load_config(tmp_path / "cell.toml")
    assert cfg.conveyor is not None and cfg.conveyor.belt.speed == 0.25 and len(cfg.conveyor.parts) == 2
    assert cfg.line is not None and [s.origin for s in cfg.line.stations] == [(0.0, 0.0, 0.0), (0.6, 0.0, 0.0)]
    assert cfg.arrivals is not None and cfg.arrivals.seed == 5
    (tmp_path / "parts.csv").write_text("time,x,y,z\n0.0,-0.3,0.0,-0.8\n0.5,-0.3,0.01,-0.8\n")
    (tmp_path / "csv.toml").write_text(LINE_TOML.format(parts='detections = "parts.csv"'))
    parts = load_config(tmp_path / "csv.toml").conveyor.parts  # type: ignore[union-attr]
    assert [p.time for p in parts] == [0.0, 0.5] and parts[1].position == (-0.3, 0.01, -0.8)
    (tmp_path / "bad.toml").write_text(LINE_TOML.format(parts='detections = "missing.csv"'))
    with pytest.raises(ConfigError, match="missing.csv"):
        load_config(tmp_path / "bad.toml")
    (tmp_path / "mm.toml").write_text(LINE_TOML.format(parts="").replace("speed = 0.25", "speed = 250"))
    with pytest.raises(ConfigError, match="mm/s"):
        load_config(tmp_path / "mm.toml")
    (tmp_path / "nobelt.toml").write_text(LINE_TOML.format(parts="").replace("[conveyor]\ndirection = [1.0, 0.0, 0.0]\nspeed = 0.25\n", ""))
    with pytest.raises(ConfigError, match=r"\[conveyor\]"):
        load_config(tmp_path / "nobelt.toml")


def test_intercept_and_line_commands(cli, tmp_path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "cell.toml").write_text(LINE_TOML.format(parts=PARTS))
    r = cli("intercept", tmp_path / "cell.toml", "--csv", tmp_path / "run.csv", "--json", tmp_path / "run.json")
    assert r.returncode == 0, r.stderr
    assert "2 picked, 0 missed" in r.stdout and (tmp_path / "run.csv").exists() and (tmp_path / "run.json").exists()
    r = cli("line", tmp_path / "cell.toml", "--view", tmp_path / "line.html")
    assert r.returncode == 0, r.stderr
    assert "station" in r.stdout and "picks/min" in r.stdout
    html = (tmp_path / "line.html").read_text()
    assert "https://" not in html and "http://" not in html
    r = cli("line", tmp_path / "cell.toml", "--rates", "60", "--speeds", "0.2")
    assert r.returncode == 0, r.stderr
    assert "0.200" in r.stdout
    (tmp_path / "plain.toml").write_text(LINE_TOML.format(parts=PARTS).split("[conveyor]")[0])
    r = cli("intercept", tmp_path / "plain.toml")
    assert r.returncode == 2 and "[conveyor]" in r.stderr
