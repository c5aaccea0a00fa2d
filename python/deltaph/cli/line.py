"""``deltaph line``: simulate a config's [line] of stations on its [conveyor] belt, with parts
from [arrivals] (or the belt's own parts); print the per-station table and write a Gantt chart;
``--speeds``/``--rates`` sweep belt speed and arrival rate and plot the misses."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.intercept import intercept_kwargs
from deltaph.cli.outputs import Outputs, check_outputs
from deltaph.io.config import Config, load_config
from deltaph.line import Line, LineResult, Station, arrivals


def line_of(cfg: Config) -> Line:
    """The ``Line`` a config describes: its robot, [limits], [task] door and [conveyor] grip at
    each station's origin."""
    if cfg.conveyor is None or cfg.line is None:
        raise CliError(f"{cfg.path}: `deltaph line` needs [conveyor] and [line] with [[line.stations]]", EXIT_INVALID)
    if cfg.limits is None:
        raise CliError(f"{cfg.path}: `deltaph line` needs [limits]: every pick is planned to them", EXIT_INVALID)
    t = cfg.task
    # The door, limits, grip, release, planner (with the paper planner's p1 and accelerations),
    # cell, dynamics and TCP limits as `deltaph intercept` plans them.
    kw = intercept_kwargs(cfg)
    stations = [
        Station(
            robot=cfg.robot,
            origin=s.origin,
            place=s.place if s.place is not None else tuple(a + b for a, b in zip(t.place, s.origin, strict=True)),
            **kw,  # type: ignore[arg-type]
        )
        for s in cfg.line.stations
    ]
    line = Line(
        infeed=cfg.conveyor.belt,
        stations=stations,
        strategy=cfg.line.strategy,
        shares=cfg.line.shares,
        avoid_collisions=cfg.line.avoid_collisions,
    )
    return line if cfg.line.link_clearance is None else replace(line, link_clearance=cfg.line.link_clearance)


def _duration(cfg: Config) -> float:
    for d in (cfg.line.duration if cfg.line else None, cfg.arrivals.duration if cfg.arrivals else None):
        if d is not None:
            return d
    return 60.0


def _progress(label: str):  # type: ignore[no-untyped-def]
    """A progress callback on stderr (tqdm when installed), or None when stderr is not a terminal."""
    try:
        from tqdm import tqdm  # type: ignore[import-untyped]
    except ModuleNotFoundError:  # pragma: no cover
        return None, lambda: None
    bar = tqdm(desc=label, unit="part", file=sys.stderr, disable=None, leave=False)

    def step(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    return step, bar.close


def table(res: LineResult) -> str:
    """The per-station table: picks per minute, utilisation, worst limit use; then the misses."""
    rows = [f"{'station':>7} {'picks':>6} {'picks/min':>10} {'utilisation':>12} {'worst limit use':>16}"]
    for k, s in enumerate(res.stations):
        rows.append(f"{k:>7} {len(s.jobs):>6} {s.picks_per_minute:>10.1f} {100 * s.utilisation:>11.1f}% {s.worst_use:>16.6f}")
    rows.append(
        f"line: {len(res.parts)} parts in {res.duration:g} s, {res.picks_per_minute:.1f} picks/min, "
        f"{res.missed} missed ({100 * res.miss_rate:.2f} %)"
    )
    for c in res.clearances:
        i, j = c.stations
        verdict = "clear" if c.clear else "COLLISION"
        rows.append(
            f"stations {i} and {j}: {verdict}: {1e3 * c.lower_bound:.1f} mm between links at least (required "
            f"{1e3 * c.required:.1f} mm); closest {1e3 * c.distance:.1f} mm at t = {c.time:.3f} s "
            f"({c.links[0]} of {i}, {c.links[1]} of {j})"
        )
    return "\n".join(rows)


def cmd_line(args: argparse.Namespace) -> int:
    check_outputs(args.config, [("--gantt", args.gantt), ("--plot", args.plot), ("--view", args.view)])
    cfg = load_config(args.config)
    line = line_of(cfg)
    duration = _duration(cfg)
    speeds, rates = args.speeds, args.rates
    if speeds is not None or rates is not None:
        return _sweep(cfg, line, duration, speeds, rates, args.plot)
    if cfg.arrivals is not None:
        a = cfg.arrivals
        parts = arrivals(
            rate_per_min=a.rate_per_min,
            start=a.start,
            duration=duration,
            conveyor=line.infeed,
            lateral=(a.lateral[0], a.lateral[1]),
            seed=a.seed,
        )
    else:
        assert cfg.conveyor is not None
        parts = cfg.conveyor.parts
    step, close = _progress("planning picks")
    try:
        res = line.simulate(parts, duration=duration, progress=step)
    finally:
        close()
    print(table(res))
    for r in res.parts:
        if r.picked_by is None:
            print(f"missed part {r.index} (seen at t = {r.part.time:.3f} s): {r.reason}")
    files = [(flag, p) for flag, p in (("--gantt", args.gantt), ("--view", args.view)) if p is not None]
    if files:
        with Outputs(cfg.path, files) as out:
            if args.gantt is not None:
                from deltaph.plots import plot_line_gantt

                out.write(args.gantt, lambda p: plot_line_gantt(res, p, title=cfg.path.name))
            if args.view is not None:
                from deltaph.view.build import write_line_html

                out.write(args.view, lambda p: write_line_html(line, res, p, title=cfg.path.name))
        for _, p in files:
            print(f"wrote {p}")
    if res.collisions:
        pairs = ", ".join(f"{c.stations[0]} and {c.stations[1]}" for c in res.collisions)
        print(
            f"error: stations {pairs} come closer than link_clearance: move them apart (origin in [[line.stations]]) "
            "or, if the links are thinner, lower [line] link_clearance",
            file=sys.stderr,
        )
        return EXIT_INFEASIBLE
    return EXIT_OK


def _sweep(cfg: Config, line: Line, duration: float, speeds: list[float] | None, rates: list[float] | None, plot: Path | None) -> int:
    from deltaph.study import line_sweep

    a = cfg.arrivals
    if a is None:
        raise CliError(f"{cfg.path}: a sweep (--speeds, --rates) needs [arrivals] (where the parts are seen, their spread)", EXIT_INVALID)
    speeds = speeds or [line.infeed.speed]
    rates = rates or [a.rate_per_min]
    sw = line_sweep(
        line,
        belt_speed=speeds,
        rate_per_min=rates,
        duration=duration,
        start=a.start,
        lateral=(a.lateral[0], a.lateral[1]),
        seed=a.seed or 0,
    )
    print(f"{'belt (m/s)':>10} {'parts/min':>10} {'missed':>7} {'of':>5} {'picks/min':>10}")
    for i, v in enumerate(sw.belt_speed):
        for j, r in enumerate(sw.rate_per_min):
            print(f"{v:>10.3f} {r:>10.1f} {int(sw.missed[i, j]):>7} {int(sw.parts[i, j]):>5} {sw.picks_per_minute[i, j]:>10.1f}")
    if plot is not None:
        from deltaph.plots import plot_line_sweep

        with Outputs(cfg.path, [("--plot", plot)]) as out:
            out.write(plot, lambda p: plot_line_sweep(sw, p, title=cfg.path.name))
        print(f"wrote {plot}")
    return EXIT_OK
