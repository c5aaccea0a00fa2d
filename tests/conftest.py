"""Shared fixtures: the paper's robot, tasks and cells; the ``deltaph`` command run in this process
(``cli``); and one run of ``deltaph demo`` for every test that reads it (``demo``)."""

from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

import deltaph
import deltaph.cli
import pytest
from deltaph import paper


@pytest.fixture
def robot():
    return deltaph.DeltaRobot.paper()


@pytest.fixture
def case1():
    """Section 4.1, Case 1 (SI units), from its one source (deltaph/paper/cells/case1.toml)."""
    return paper.cell("case1").task


@pytest.fixture
def case2():
    """Section 4.1, Case 2 (SI units), from its one source (deltaph/paper/cells/case2.toml)."""
    return paper.cell("case2").task


@pytest.fixture(scope="module", params=["case1", "case2"])
def cell(request):
    """Each of the paper's two cells (robot, task, limits)."""
    return paper.cell(request.param)


def limits_with(cfg, jerk):
    """The cell's joint limits with the joint jerk limit ``jerk`` (rad/s³, or None)."""
    lim = cfg.limits
    return lim.replace(jerk=jerk)


@dataclass(frozen=True)
class CliRun:
    """What one ``deltaph`` command did: its exit code and what it printed (as a subprocess's)."""

    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: object, cwd: str | Path | None = None) -> CliRun:
    """``deltaph ARGS`` through ``deltaph.cli.main`` in this process (no interpreter start-up, no
    import of deltaph per call), with its stdout and stderr captured. argparse's own exits
    (``--help``, a usage error) are exit codes here as they are for the command."""
    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = deltaph.cli.main([str(a) for a in args])
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else int(e.code is not None)
    finally:
        os.chdir(before)
    return CliRun(code, out.getvalue(), err.getvalue())


@pytest.fixture(scope="session")
def cli():
    """Runs ``deltaph ARGS`` in this process: ``cli("plan", path, "--csv", out)`` -> ``CliRun``."""
    return run_cli


@pytest.fixture(scope="session")
def demo(tmp_path_factory):
    """One run of ``deltaph demo`` (it plans and writes every paper cell, tens of seconds) shared by
    every test that reads it: (stdout, output folder)."""
    out = tmp_path_factory.mktemp("demo")
    r = run_cli("demo", "--out", out)
    assert r.returncode == 0, r.stderr
    return r.stdout, out
