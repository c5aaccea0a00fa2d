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
from deltaph.cli.intercept import intercept_kwargs
from deltaph.cli.line import line_of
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


def parts_of(seed: int, rate: float, duration: float, conveyor: deltaph.Conveyor, seen_at: float = -0.6) -> list[deltaph.Part]:
    return deltaph.arrivals(
        rate_per_min=rate, lateral=(-0.06, 0.06), start=(seen_at, 0.0, -0.8), duration=duration, conveyor=conveyor, seed=seed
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
    # The 4-station line (1 m apart: their reaches do not overlap much) is loaded beyond what it
    # can take (900 parts a minute on a 0.6 m/s belt), the parts seen at the first station so that
    # they reach the last one within the run: every station picks, and some parts are missed by
    # all four.
    [(1, 1, 0.6, 0.25, 160.0, 3.0), (2, 2, 0.6, 0.25, 160.0, 3.0), (3, 3, 0.6, 0.25, 160.0, 3.0), (4, 4, 1.0, 0.6, 900.0, 5.0)],
)
def test_every_part_is_picked_once_or_missed_with_a_reason(
    seed: int, n: int, spacing: float, speed: float, rate: float, duration: float
) -> None:
    conveyor = belt(speed)
    parts = parts_of(seed, rate, duration, conveyor, seen_at=0.0 if n == 4 else -0.6)
    res = deltaph.Line(infeed=conveyor, stations=stations(n, spacing)).simulate(parts, duration=duration)
    check_accounted(res, parts, n)
    if n == 4:
        assert all(s.jobs for s in res.stations) and res.missed > 0, [len(s.jobs) for s in res.stations]
    again = deltaph.Line(infeed=conveyor, stations=stations(n, spacing)).simulate(
        parts_of(seed, rate, duration, conveyor, seen_at=0.0 if n == 4 else -0.6), duration=duration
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


def paper_station(**kw: float) -> deltaph.Station:
    """A station at the line's origin timed by the paper's phase laws, with ``kw``."""
    return deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0.15, -0.12, -0.78), method="paper", **DOOR, **kw)


def test_a_paper_station_is_slowed_to_its_limits() -> None:
    """The paper's phase laws know no joint limits: a station timed by them (accelerations the
    joints cannot follow) still picks, each move slowed to the limits (jerk included)."""
    conveyor = belt(0.3)
    parts = parts_of(5, 150.0, 2.0, conveyor)
    paper = [paper_station(p1=0.5, vertical_accel=100.0, horizontal_accel=200.0)]
    res = deltaph.Line(infeed=conveyor, stations=paper).simulate(parts, duration=2.0)
    assert res.missed < len(parts), [r.reason for r in res.parts]
    check_accounted(res, parts, 1)


def test_share_and_nearest_share_the_parts() -> None:
    conveyor = belt()
    parts = parts_of(3, 120.0, 2.0, conveyor)
    # As if alone (the stations 0.6 m apart would refuse each other's parts at times): the shares.
    share = deltaph.Line(infeed=conveyor, stations=stations(2), strategy="share", shares=[1, 1], avoid_collisions=False).simulate(
        parts, duration=2.0
    )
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


def _links_by_hand(robot: deltaph.DeltaRobot, p: np.ndarray, origin: tuple[float, float, float]) -> np.ndarray:
    """The nine links (M, 9, 2, 3) (upper arms, forearms, platform edges; start and end) at platform
    centres ``p`` (M, 3) in the base frame, built here from the robot's dimensions and its inverse
    kinematics alone (an oracle for deltaph.mechanism)."""
    p = np.asarray(p, dtype=float).reshape(-1, 3)
    theta = np.asarray(robot.inverse(p), dtype=float).reshape(-1, 3)
    o = np.asarray(origin)
    out = np.empty((len(p), 9, 2, 3))
    for i, phi in enumerate(robot.arm_angles):
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        b = robot.base_radius * u + o
        c, s = np.cos(theta[:, i]), np.sin(theta[:, i])
        e = b + robot.upper_arm * np.column_stack([math.cos(phi) * c, math.sin(phi) * c, -s])
        out[:, i, 0], out[:, i, 1] = b, e
        out[:, 3 + i, 0], out[:, 3 + i, 1] = e, p + o + robot.platform_radius * u
    for i in range(3):
        out[:, 6 + i, 0], out[:, 6 + i, 1] = out[:, 3 + i, 1], out[:, 3 + (i + 1) % 3, 1]
    return out


def test_the_mechanism_has_the_robots_links() -> None:
    """The segments deltaph.mechanism builds are the links built by hand, every forearm is r_e
    long (the loop closure of eq. 3) and every upper arm r_f."""
    from deltaph import mechanism

    rng = np.random.default_rng(3)
    p = np.column_stack([rng.uniform(-0.2, 0.2, 40), rng.uniform(-0.2, 0.2, 40), rng.uniform(-0.9, -0.7, 40)])
    theta = np.asarray(ROBOT.inverse(p), dtype=float)
    start, end = mechanism.segments(ROBOT, theta, p, (0.3, -0.2, 0.1))
    length = np.linalg.norm(end - start, axis=2)
    np.testing.assert_allclose(length[:, :3], ROBOT.upper_arm, rtol=1e-12)
    np.testing.assert_allclose(length[:, 3:6], ROBOT.lower_arm, rtol=1e-12)
    hand = _links_by_hand(ROBOT, p, (0.3, -0.2, 0.1))
    np.testing.assert_allclose(start, hand[:, :, 0], atol=1e-12)
    np.testing.assert_allclose(end, hand[:, :, 1], atol=1e-12)


def test_segment_distance_against_dense_points() -> None:
    """The exact segment distance is never above the least distance between 801 points on each
    segment and at most the points' spacing below it; points, parallel and crossing segments too."""
    from deltaph.mechanism import segment_distance

    rng = np.random.default_rng(11)
    u = np.linspace(0.0, 1.0, 801)
    for k in range(600):
        p0, p1, q0, q1 = (rng.normal(size=3) for _ in range(4))
        kind = k % 6
        if kind == 1:
            p1 = p0.copy()
        elif kind == 2:
            q1 = q0.copy()
        elif kind == 3:
            q1 = q0 + (p1 - p0) * rng.normal()  # parallel
        elif kind == 4:
            q0, q1 = p0 + 0.3 * (p1 - p0) - (q1 - q0), p0 + 0.3 * (p1 - p0) + (q1 - q0)  # crossing at s = 0.3
        elif kind == 5:
            p1, q1 = p0.copy(), q0.copy()
        d = float(segment_distance(p0, p1, q0, q1))
        a, b = p0 + u[:, None] * (p1 - p0), q0 + u[:, None] * (q1 - q0)
        dense = float(np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)))
        slack = (np.linalg.norm(p1 - p0) + np.linalg.norm(q1 - q0)) / 800
        assert d <= dense + 1e-12 and dense - d <= slack + 1e-12, (k, d, dense)
        if kind == 4:
            assert d < 1e-12


def _dense_clearance(res: deltaph.types.LineResult, line: deltaph.Line, pair: tuple[int, int] = (0, 1)) -> np.ndarray:
    """The least distance between two stations' links (built by hand) at 20 kHz, (M,)."""
    from deltaph.mechanism import segment_distance

    t = np.linspace(0.0, res.duration, int(round(res.duration * 20_000)) + 1)
    links = []
    for k in pair:
        tr = res.stations[k].trajectory
        start = line.stations[k].local_start()
        p = np.tile(start, (len(t), 1)) if tr is None else np.asarray(tr.sample(np.minimum(t, tr.duration))[0])
        links.append(_links_by_hand(ROBOT, p, tuple(line.stations[k].origin)))  # type: ignore[arg-type]
    la, lb = links
    return segment_distance(la[:, :, None, 0], la[:, :, None, 1], lb[:, None, :, 0], lb[:, None, :, 1]).reshape(len(t), -1).min(axis=1)


def test_stations_that_would_collide_are_reported() -> None:
    """Two stations 0.6 m apart sharing parts seen between them, planned as if alone: both reach the
    middle and their platforms meet. The closest approach's lower bound holds on a 20 kHz resample
    of the links built by hand, its distance is reached at its time, between the links named."""
    from deltaph import mechanism
    from deltaph.mechanism import segment_distance

    conveyor = belt(0.2)
    line = deltaph.Line(infeed=conveyor, stations=stations(2, 0.6), strategy="share", shares=[1.0, 1.0], avoid_collisions=False)
    parts = deltaph.arrivals(rate_per_min=200.0, lateral=(-0.06, 0.06), start=(0.05, 0.0, -0.8), duration=2.5, conveyor=conveyor, seed=1)
    res = line.simulate(parts, duration=2.5)
    assert all(len(s.jobs) > 0 for s in res.stations), [len(s.jobs) for s in res.stations]
    (c,) = res.clearances
    assert c.stations == (0, 1) and c.required == 0.05
    d = _dense_clearance(res, line)
    assert d.min() >= c.lower_bound - 1e-9
    assert d.min() <= c.distance + 1e-12
    assert c.lower_bound <= c.distance and c.distance - c.lower_bound < 0.01
    assert not c.clear and res.collisions == [c] and c.distance < 0.01
    at = []
    for k in (0, 1):
        tr = res.stations[k].trajectory
        assert tr is not None
        at.append(_links_by_hand(ROBOT, np.asarray(tr.sample(np.array([c.time]))[0]), tuple(line.stations[k].origin)))  # type: ignore[arg-type]
    i, j = mechanism.LINKS.index(c.links[0]), mechanism.LINKS.index(c.links[1])
    assert float(segment_distance(at[0][0, i, 0], at[0][0, i, 1], at[1][0, j, 0], at[1][0, j, 1])) == pytest.approx(c.distance, abs=1e-12)
    # The 3-D view marks it there, on the timeline at its time.
    from deltaph.view.build import scene_of_line

    (mark,) = [m for m in scene_of_line(line, res).markers if m.label.startswith("stations 0-1 collide")]
    cp, cq = mechanism.closest_points(at[0][0, i, 0], at[0][0, i, 1], at[1][0, j, 0], at[1][0, j, 1])
    assert mark.time == c.time and np.allclose(mark.position, 0.5 * (cp + cq), atol=1e-9)


def test_stations_avoid_each_other() -> None:
    """The same line with avoid_collisions (the default): no pair comes closer than link_clearance
    on the 20 kHz resample either, every part is still accounted for, and the parts a station
    refused name the station it would have met. Stations that stand too close at their start
    poses are refused; 1.6 m apart they cannot meet and are not checked."""
    conveyor = belt(0.2)
    line = deltaph.Line(infeed=conveyor, stations=stations(2, 0.6), strategy="share", shares=[1.0, 1.0])
    parts = deltaph.arrivals(rate_per_min=200.0, lateral=(-0.06, 0.06), start=(0.05, 0.0, -0.8), duration=2.5, conveyor=conveyor, seed=1)
    res = line.simulate(parts, duration=2.5)
    check_accounted(res, parts, 2)
    (c,) = res.clearances
    assert c.clear and res.collisions == []
    d = _dense_clearance(res, line)
    assert d.min() >= c.lower_bound - 1e-9 and d.min() >= line.link_clearance - 1e-6
    refused = [r for r in res.parts if r.refused_by]
    assert refused and all(r.picked_by not in r.refused_by for r in refused)
    for r in refused:
        if r.picked_by is None:
            assert r.reason and all(f"station {k}: its move would come within" in r.reason for k in r.refused_by)
    single = deltaph.Line(infeed=conveyor, stations=stations(1)).simulate(parts, duration=2.5)
    assert single.clearances == [] and not any(r.refused_by for r in single.parts)
    with pytest.raises(deltaph.InvalidInputError, match="start poses"):
        deltaph.Line(infeed=conveyor, stations=stations(2, 0.3)).simulate(parts, duration=2.5)
    far = deltaph.Line(infeed=conveyor, stations=stations(2, 1.6)).simulate(parts[:2], duration=1.0)
    assert far.clearances == []


@pytest.mark.slow
@pytest.mark.parametrize(
    ("seed", "strategy", "spacing", "speed"), [(5, "first-come", 0.7, 0.3), (6, "nearest", 0.65, 0.2), (7, "share", 0.75, 0.4)]
)
def test_three_stations_never_come_too_close(seed: int, strategy: str, spacing: float, speed: float) -> None:
    """Three stations close enough to meet, under every strategy: no two come within
    link_clearance on a 20 kHz resample of the links built by hand, every part is accounted for."""
    conveyor = belt(speed)
    shares = [1.0, 1.0, 1.0] if strategy == "share" else None
    line = deltaph.Line(infeed=conveyor, stations=stations(3, spacing), strategy=strategy, shares=shares)
    parts = parts_of(seed, 240.0, 4.0, conveyor, seen_at=-0.2)
    res = line.simulate(parts, duration=4.0)
    check_accounted(res, parts, 3)
    assert res.collisions == [] and {c.stations for c in res.clearances} >= {(0, 1), (1, 2)}
    for c in res.clearances:
        assert _dense_clearance(res, line, c.stations).min() >= line.link_clearance - 1e-6, c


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
        (lambda: deltaph.Line(infeed=belt(), stations=stations(2), link_clearance=-0.01), "link_clearance"),
        (lambda: deltaph.Line(infeed=belt(), stations=stations(2), link_clearance=float("nan")), "link_clearance"),
        (lambda: deltaph.Line(infeed=belt(), stations=stations(2), link_clearance=True), "link_clearance"),
        (lambda: deltaph.arrivals(rate_per_min=-1.0, start=(0, 0, -0.8), duration=1.0, conveyor=belt()), "rate_per_min"),
        (lambda: deltaph.arrivals(rate_per_min=1e9, start=(0, 0, -0.8), duration=1e3, conveyor=belt()), "parts expected"),
        (lambda: deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0, 0), **DOOR), "three numbers"),
        (lambda: paper_station(), "vertical_accel"),
        (lambda: deltaph.Station(robot=ROBOT, limits=LIMITS, place=(0.15, -0.12, -0.78), method="fast", **DOOR), "method"),
        (lambda: paper_station(vertical_accel=10.0, horizontal_accel=20.0, nodes=100), "nodes is the time-optimal planner's grid"),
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
    for name in ("missed", "parts", "picks_per_minute", "closest"):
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
    keyed = LINE_TOML.format(parts="").replace("[line]\n", "[line]\nlink_clearance = 0.03\navoid_collisions = false\n", 1)
    (tmp_path / "keys.toml").write_text(keyed)
    spec = load_config(tmp_path / "keys.toml").line
    assert spec is not None and spec.link_clearance == 0.03 and spec.avoid_collisions is False
    (tmp_path / "yes.toml").write_text(keyed.replace("avoid_collisions = false", 'avoid_collisions = "yes"'))
    with pytest.raises(ConfigError, match="avoid_collisions must be true or false"):
        load_config(tmp_path / "yes.toml")
    # [optimize] nodes is every station's grid (with the time-optimal planner), and an intercept's.
    (tmp_path / "grid.toml").write_text(LINE_TOML.format(parts="") + "\n[optimize]\nnodes = 120\n")
    grid = load_config(tmp_path / "grid.toml")
    assert [s.nodes for s in line_of(grid).stations] == [120, 120] and intercept_kwargs(grid)["nodes"] == 120
    assert [s.nodes for s in line_of(load_config(tmp_path / "keys.toml")).stations] == [None, None]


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
    assert "stations 0 and 1: clear" in r.stdout
    close = LINE_TOML.format(parts=PARTS).replace("origin = [0.6, 0.0, 0.0]", "origin = [0.3, 0.0, 0.0]")
    assert close != LINE_TOML.format(parts=PARTS)
    (tmp_path / "close.toml").write_text(close)
    r = cli("line", tmp_path / "close.toml")
    assert r.returncode == 2 and "start poses" in r.stderr, r.stdout + r.stderr
    (tmp_path / "alone.toml").write_text(close.replace("[line]\n", "[line]\navoid_collisions = false\n", 1))
    r = cli("line", tmp_path / "alone.toml")
    assert r.returncode == 3 and "COLLISION" in r.stdout and "link_clearance" in r.stderr, r.stdout + r.stderr
    r = cli("line", tmp_path / "cell.toml", "--rates", "60", "--speeds", "0.2")
    assert r.returncode == 0, r.stderr
    assert "0.200" in r.stdout
    (tmp_path / "plain.toml").write_text(LINE_TOML.format(parts=PARTS).split("[conveyor]")[0])
    r = cli("intercept", tmp_path / "plain.toml")
    assert r.returncode == 2 and "[conveyor]" in r.stderr
