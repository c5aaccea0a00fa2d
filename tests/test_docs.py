"""Documentation a user can trust: every public name has a docstring, every Python block
of README.md and docs/*.md runs, every CLI option has help, the template config works, and the
documented kinematic round trips hold."""

from __future__ import annotations

import argparse
import ast
import doctest
import inspect
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import deltaph
import deltaph._core as core
import numpy as np
import pytest
from deltaph.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
DOC_FILES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("**/*.md"))]
CONSTANTS = {"__version__"}
# Entry points whose docstring must carry an example (the classes a user builds and the functions).
NEEDS_EXAMPLE = {
    "Box",
    "Cell",
    "DeltaDynamics",
    "DeltaRobot",
    "JointLimits",
    "OptimizeOptions",
    "PickPlace",
    "Trajectory",
    "compare_section_4_3",
    "Conveyor",
    "Part",
    "plan_intercept",
    "load_config",
    "margins",
    "optimize_p1",
    "plan",
    "plan_summary",
    "sweep_p1",
    "to_joint_trajectory_msg",
    "write_csv",
    "write_json",
}


def _public(name: str) -> object:
    """A public name: of ``deltaph`` (``__all__``), of ``deltaph.types``, or of ``deltaph.paper``."""
    for module in (deltaph, deltaph.types, deltaph.paper):
        if name in module.__all__:
            return getattr(module, name)
    raise AssertionError(f"{name} is not public")


#: Every public name: ``deltaph.__all__``, the result types and the paper's comparison.
PUBLIC = sorted(set(deltaph.__all__) | set(deltaph.types.__all__) | {"compare_section_4_3"})


def test_the_surface_is_readable():
    """At most 40 names in ``deltaph.__all__``, every one of them there; the result types in
    ``deltaph.types``; the studies, the paper and the simulator as attributes of ``deltaph``."""
    assert len(deltaph.__all__) <= 40 and len(set(deltaph.__all__)) == len(deltaph.__all__)
    assert all(hasattr(deltaph, n) for n in deltaph.__all__)
    assert not set(deltaph.__all__) & set(deltaph.types.__all__)
    assert {"Trajectory", "Margin", "TimeOptimalResult", "CycleResult", "BatchResult", "OptimizeResult"} <= set(deltaph.types.__all__)
    for name in ("study", "paper", "plots", "dynamics", "cycle", "io", "types"):
        assert getattr(deltaph, name).__name__ == f"deltaph.{name}"
    belts = {"Conveyor", "Part", "plan_intercept", "plan_intercept_sequence", "MissedPartError", "Station", "Line", "arrivals"}
    assert belts <= set(deltaph.__all__)


def test_import_deltaph_imports_no_optional_dependency():
    """``import deltaph`` leaves mujoco, matplotlib and dask alone; ``deltaph.sim`` imports mujoco
    when first used."""
    code = (
        "import sys, deltaph; heavy = [m for m in ('mujoco', 'matplotlib', 'dask') if m in sys.modules]; "
        "assert not heavy, heavy; deltaph.study; assert 'dask' not in sys.modules"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def _public_members(cls: type) -> list[str]:
    return [
        n for n, v in vars(cls).items() if not n.startswith("_") and (callable(v) or isinstance(v, property) or inspect.isdatadescriptor(v))
    ]


def _native_classes() -> list[type]:
    return [v for n, v in vars(core).items() if inspect.isclass(v) and not n.startswith("_") and v.__module__ == "deltaph"]


def test_every_public_name_has_a_docstring():
    missing = []
    for name in PUBLIC:
        if name in CONSTANTS:
            continue
        obj = _public(name)
        if not (inspect.getdoc(obj) or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for m in _public_members(obj):
                if not (getattr(obj, m).__doc__ or "").strip() and not (vars(obj)[m].__doc__ or "").strip():
                    missing.append(f"{name}.{m}")
    for cls in _native_classes():
        if not (cls.__doc__ or "").strip():
            missing.append(f"_core.{cls.__name__}")
        for m in _public_members(cls):
            if not (vars(cls)[m].__doc__ or "").strip():
                missing.append(f"_core.{cls.__name__}.{m}")
    for name in ("plan", "peak_usage_grid"):
        if not (getattr(core, name).__doc__ or "").strip():
            missing.append(f"_core.{name}")
    assert not sorted(set(missing)), f"public names without a docstring: {sorted(set(missing))}"


def test_every_name_of_the_stub_has_a_runtime_docstring():
    """Walks python/deltaph/_core.pyi: each public class, function, method and property it declares
    has a ``__doc__`` on the native module (from the Rust doc comments)."""
    tree = ast.parse((ROOT / "python" / "deltaph" / "_core.pyi").read_text(encoding="utf-8"))
    missing, seen = [], 0
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and not node.name.startswith("_"):
            obj = getattr(core, node.name)
            seen += 1
            if not (obj.__doc__ or "").strip():
                missing.append(node.name)
            if isinstance(node, ast.ClassDef) and not issubclass(obj, BaseException):
                for item in node.body:
                    if isinstance(item, ast.FunctionDef) and not item.name.startswith("_"):
                        seen += 1
                        if not (vars(obj)[item.name].__doc__ or "").strip():
                            missing.append(f"{node.name}.{item.name}")
    assert seen > 150 and not missing, f"stub names without a docstring: {missing}"


@pytest.mark.parametrize("name", sorted(NEEDS_EXAMPLE))
def test_entry_points_document_parameters_raises_and_an_example(name):
    doc = inspect.getdoc(_public(name)) or ""
    assert "Example" in doc and ">>>" in doc, f"{name}: no example"
    assert "Raises" in doc, f"{name}: does not say what it raises"


def test_help_shows_the_docstring():
    text = subprocess.run(
        [sys.executable, "-c", "import deltaph; help(deltaph.PickPlace)"],
        capture_output=True,
        text=True,
        env={**os.environ, "PAGER": "cat"},
    ).stdout
    assert "keyword-only" in text and "clearance_z" in text and "see the README" not in text


def _docstring_examples() -> list[tuple[str, object]]:
    seen: dict[int, tuple[str, object]] = {}
    for name in sorted(set(PUBLIC) - CONSTANTS):
        obj = _public(name)
        seen.setdefault(id(obj), (name, obj))
    return list(seen.values())


@pytest.mark.parametrize("name,obj", _docstring_examples(), ids=lambda x: x if isinstance(x, str) else "")
def test_docstring_examples_run(name, obj, tmp_path, monkeypatch):
    """The ``>>>`` examples of the docstrings run and print what they say (doctest)."""
    monkeypatch.chdir(tmp_path)
    finder = doctest.DocTestFinder(recurse=inspect.isclass(obj) and obj.__module__ != "deltaph")
    tests = finder.find(obj, name, globs={"deltaph": deltaph, "np": np}) if (obj.__doc__ or "") else []
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0, f"{name}: {runner.failures} docstring example(s) failed"


# --- the Markdown's Python blocks ------------------------------------------------------------

BLOCK = re.compile(r"(<!-- no-run -->\s*\n)?```python\n(.*?)```", re.S)


def _blocks() -> list[tuple[str, str]]:
    out = []
    for f in DOC_FILES:
        for i, m in enumerate(BLOCK.finditer(f.read_text(encoding="utf-8"))):
            if not m.group(1):
                out.append((f"{f.relative_to(ROOT)}#{i + 1}", m.group(2)))
    return out


def test_there_are_python_blocks_to_run():
    names = [n for n, _ in _blocks()]
    assert any(n.startswith("README.md") for n in names) and any(n.startswith("docs") for n in names)


#: Blocks that run a study or the optimiser over many moves (seconds each).
SLOW_BLOCK = re.compile(r"cycle_time_map|design_sweep|payload_table|standard_cycle")


@pytest.mark.parametrize(
    "where,code", [pytest.param(n, c, id=n, marks=[pytest.mark.slow] if SLOW_BLOCK.search(c) else []) for n, c in _blocks()]
)
def test_markdown_python_block_runs(where, code, tmp_path, monkeypatch):
    """Each ```python block runs on its own, in a fresh folder (blocks that write files write there)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # A servo loop's body `...` would spin once per tick: fine, the stream ends.
    exec(compile(code, where, "exec"), {"__name__": "__main__"})


# --- the CLI ---------------------------------------------------------------------------------


def _subparsers(ap: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_subcommand_and_option_has_help():
    ap = build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    assert all((c.help or "").strip() for c in sub._choices_actions)
    missing = []
    for name, p in _subparsers(ap).items():
        assert (p.description or "").strip(), f"deltaph {name}: no description"
        for a in p._actions:
            if not isinstance(a, argparse._HelpAction) and not (a.help or "").strip():
                missing.append(f"{name} {a.option_strings or a.dest}")
    assert not missing, f"options without help: {missing}"


@pytest.mark.parametrize("command", sorted(_subparsers(build_parser())))
def test_command_help_describes_every_option(command, cli):
    r = cli(command, "--help")
    assert r.returncode == 0
    p = _subparsers(build_parser())[command]
    squeezed = "".join(r.stdout.split())  # argparse re-wraps the help text
    assert "".join((p.description or "").split()) in squeezed
    for a in p._actions:
        for opt in a.option_strings:
            assert opt in r.stdout
        assert "".join((a.help or "").split()) in squeezed, f"{command}: help of {a.option_strings or a.dest} not shown"


def test_init_writes_a_template_that_loads_and_checks(tmp_path, cli):
    path = tmp_path / "cell.toml"
    r = cli("init", path)
    assert r.returncode == 0, r.stderr
    text = path.read_text()
    assert text.count("#") > 20  # commented
    for table in ("[robot]", "[task]", "[limits]", "[optimize]", "[dynamics]"):
        assert table in text
    cfg = deltaph.load_config(path)
    assert cfg.task.case in (1, 2)
    r = cli("check", path)
    assert r.returncode == 0, r.stdout + r.stderr
    again = cli("init", path)
    assert again.returncode == 2 and "--force" in again.stderr


# --- the round-trip claims of README.md / docs/conventions.md ---------------------------------


def test_inverse_then_forward_in_the_documented_range(robot):
    """p → θ → p to 1e-12 m wherever inverse(p) has every θ_i in [−1.3, π/2) (docs/conventions.md)."""
    rng = np.random.default_rng(14)
    n = 20_000
    p = np.column_stack([rng.uniform(-0.7, 0.7, n), rng.uniform(-0.7, 0.7, n), rng.uniform(-1.4, -0.01, n)])
    checked = 0
    for row in p:
        try:
            theta = robot.inverse(row)
        except deltaph.DeltaphError:
            continue
        if np.all((theta >= -1.3) & (theta < math.pi / 2)):
            checked += 1
            assert np.abs(robot.forward(theta) - row).max() < 1e-12, (row, theta)
    assert checked > n // 4


def test_forward_then_inverse_in_the_documented_range(robot):
    """θ_i in [−1.3, π/2) rad on the paper's robot: forward then inverse returns θ to 1e-12."""
    rng = np.random.default_rng(15)
    theta = rng.uniform(-1.3, math.pi / 2, (20_000, 3))
    assert np.abs(robot.inverse(robot.forward(theta)) - theta).max() < 1e-12


def test_outside_the_documented_range_the_round_trip_can_fail(robot):
    """The claim is tight in the sense that matters: with arms raised further (θ_i near −1.5, elbow in)
    forward lands in a pose whose elbow-out inverse is another θ."""
    theta = np.array([-1.45, 0.3, 0.3])
    try:
        back = robot.inverse(robot.forward(theta))
    except deltaph.DeltaphError:
        return
    rng = np.random.default_rng(16)
    sample = rng.uniform(-1.5, -1.37, (2_000, 3))
    fails = 0
    for row in sample:
        try:
            fails += np.abs(robot.inverse(robot.forward(row)) - row).max() > 1e-9
        except deltaph.DeltaphError:
            fails += 1
    assert fails > 0 or np.abs(back - theta).max() > 1e-9
