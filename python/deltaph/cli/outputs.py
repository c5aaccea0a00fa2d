"""The files a command writes: checked before any work is done (no folder, not the config file,
no two outputs the same file) and written all or nothing (temporary files renamed at the end)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from argparse import Namespace
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from deltaph._core import CartesianLimits, Cell, DeltaDynamics, DeltaRobot, JointLimits, Margin, Trajectory
from deltaph.cli.common import EXIT_INVALID, CliError, drive_of
from deltaph.io.config import Config
from deltaph.io.drive import DriveConvention
from deltaph.optimize import OptimizeResult, TimeOptimalResult

T = TypeVar("T")


def _writable(path: Path | None, flag: str) -> None:
    """Says in one line why ``path`` cannot be an output file (a folder), without creating anything."""
    if path is None:
        return
    if path.is_dir():
        raise CliError(f"{flag} {path}: is a folder; give a file name", EXIT_INVALID)


def _is_special(path: Path) -> bool:
    """An existing file that is not a regular file (``/dev/stdout``, ``/dev/null``, a pipe): written
    in place, since it cannot be replaced by a rename."""
    return path.exists() and not path.is_file() and not path.is_dir()


def _same(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name the same file (resolved paths, or the same inode)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


#: The output flags whose files are figures drawn with matplotlib.
PLOT_FLAGS = ("--plot", "--gantt")


def need_matplotlib(flag: str, path: Path | str) -> None:
    """Raises the one-line CliError of a missing matplotlib for the figure ``flag path``, before any
    planning is done or any file written."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        from deltaph.plots import MISSING

        raise CliError(f"{flag} {path}: {MISSING}; nothing planned or written", EXIT_INVALID) from None


def check_outputs(config: str | Path | None, named: Sequence[tuple[str, Path | None]]) -> list[tuple[str, Path]]:
    """The output files of one command, checked before any work is done: none may be a folder, the
    config file itself, or the same file as another output (compared by resolved path), and a
    figure (``--plot``, ``--gantt``) needs matplotlib installed. Returns the (flag, path) pairs that
    are given."""
    given = [(flag, Path(path)) for flag, path in named if path is not None]
    for i, (flag, path) in enumerate(given):
        _writable(path, flag)
        if flag.startswith(PLOT_FLAGS):
            need_matplotlib(flag, path)
        if config is not None and _same(path, Path(config)):
            raise CliError(
                f"{flag} {path} is the config file itself: writing it would overwrite the cell; give another file name", EXIT_INVALID
            )
        for other_flag, other in given[:i]:
            if not _is_special(path) and _same(path, other):
                raise CliError(
                    f"{other_flag} {other} and {flag} {path} are the same file: give each output its own file name", EXIT_INVALID
                )
    return given


class Outputs:
    """The files one command writes, all or nothing: each is written to a temporary file next to
    it and renamed over its name only when every output has been written; on any failure the
    temporary files (and the folders made for them) are removed and nothing is left behind.
    Devices and pipes (``/dev/stdout``) are written in place. Use as a context manager::

        with Outputs(cfg.path, [("--csv", args.csv), ("--json", args.json)]) as out:
            out.write(args.csv, lambda p: write_csv(p, ...))
    """

    def __init__(self, config: str | Path | None, named: Sequence[tuple[str, Path | None]]):
        self.flags = {Path(path): flag for flag, path in check_outputs(config, named)}
        self._temps: list[tuple[Path, Path]] = []  # (temporary, final)
        self._made: list[Path] = []  # folders created for the outputs, outermost first

    def __enter__(self) -> Outputs:
        for path, flag in self.flags.items():
            missing = [d for d in (path.parent, *path.parent.parents) if not d.exists()][::-1]
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                self._abort()
                raise CliError(f"{flag} {path}: cannot create the folder {path.parent} ({e.strerror})", EXIT_INVALID) from None
            self._made.extend(missing)
        return self

    def write(self, path: Path, write: Callable[[Path], T]) -> T:
        """``write(p)`` with ``p`` the temporary file of the output ``path`` (``path`` itself for a
        device or pipe); an ``OSError`` is a one-line ``CliError`` naming the output."""
        path = Path(path)
        flag = self.flags.get(path, "output")
        try:
            if _is_special(path):
                return write(path)
            final = path.resolve()  # a symbolic link keeps pointing at the file, which is replaced
            fd, name = tempfile.mkstemp(dir=final.parent, prefix=f".{final.name}.", suffix=f".tmp{final.suffix}")
            os.close(fd)
            self._temps.append((Path(name), final))
            return write(Path(name))
        except OSError as e:
            raise CliError(f"{flag} {path}: cannot write it ({e.strerror or e})", EXIT_INVALID) from None

    def _commit(self) -> None:
        umask = os.umask(0)
        os.umask(umask)
        try:
            for tmp, final in self._temps:
                mode = final.stat().st_mode & 0o7777 if final.exists() else 0o666 & ~umask
                os.chmod(tmp, mode)
                os.replace(tmp, final)
        except OSError as e:
            self._abort()
            raise CliError(f"cannot write the outputs ({e.strerror or e})", EXIT_INVALID) from None
        self._temps = []

    def _abort(self) -> None:
        for tmp, _ in self._temps:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self._temps = []
        for folder in reversed(self._made):  # innermost first; only the empty ones go
            with contextlib.suppress(OSError):
                folder.rmdir()
        self._made = []

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None, tb: Any) -> None:
        if kind is None:
            self._commit()
        else:
            self._abort()


def outputs(
    traj: Trajectory,
    robot: DeltaRobot,
    rate: float,
    csv: Path | None,
    json_path: Path | None,
    png: Path | None,
    limits: JointLimits | None,
    res: OptimizeResult | TimeOptimalResult | None,
    violations: list[Margin] | None = None,
    dynamics: DeltaDynamics | None = None,
    drive: DriveConvention | None = None,
    tcp: CartesianLimits | None = None,
    config: str | Path | None = None,
    cell: Cell | None = None,
) -> list[str]:
    """Writes the requested CSV, JSON and plot of ``traj``, all or nothing (see :class:`Outputs`);
    none may be ``config`` or another of them. The plot is titled with the config file's stem and
    draws the partitions of ``cell``. Returns the "wrote ..." lines."""
    from deltaph.io.export import plan_summary, write_csv, write_json

    written = []
    with Outputs(config, [("--csv", csv), ("--json", json_path), ("--plot", png)]) as out:
        if csv is not None:
            n = out.write(csv, lambda p: write_csv(p, traj, robot, rate, violations=violations, dynamics=dynamics, drive=drive))
            written.append(f"wrote {csv} ({n} rows)")
        if json_path is not None:
            summary = plan_summary(traj, robot, rate, limits, res, dynamics, tcp)
            js = traj.joint_trajectory(robot, rate, dynamics)
            out.write(json_path, lambda p: write_json(p, summary, js, drive))
            written.append(f"wrote {json_path}")
        if png is not None:
            from deltaph.plots import plot_trajectory

            name = Path(config).stem if config is not None else ""
            jerk = True if isinstance(res, TimeOptimalResult) and res.jerk_limited else None  # None: when limits has jerk
            try:
                out.write(png, lambda p: plot_trajectory(traj, robot, p, limits, rate, name, dynamics, cell, jerk))
            except ModuleNotFoundError as e:
                raise CliError(str(e), EXIT_INVALID) from None
            written.append(f"wrote {png}")
    return written


def config_outputs(
    cfg: Config,
    args: Namespace,
    traj: Trajectory,
    rate: float,
    res: OptimizeResult | TimeOptimalResult | None = None,
    violations: list[Margin] | None = None,
) -> list[str]:
    """:func:`outputs` of a command's ``--csv``, ``--json``, ``--plot`` and ``--joint-names`` for
    ``traj`` planned from ``cfg``: its robot, limits, dynamics, drive, TCP limits and cell."""
    drive = drive_of(cfg, args.joint_names)
    return outputs(
        traj, cfg.robot, rate, args.csv, args.json, args.plot, cfg.limits, res, violations, cfg.dynamics, drive, cfg.tcp, cfg.path, cfg.cell
    )
