"""``deltaph init``: write the commented template config a new cell starts from."""

from __future__ import annotations

import argparse
from pathlib import Path

from deltaph.cli.common import EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.outputs import Outputs


def cmd_init(args: argparse.Namespace) -> int:
    from deltaph.io.template import write_template

    path = Path(args.path)
    if path.is_dir():
        raise CliError(f"{path}: is a folder; give a file name, e.g. {path / 'cell.toml'}", EXIT_INVALID)
    if path.exists() and not args.force:
        raise CliError(f"{path} exists; pass --force to overwrite it, or give another PATH", EXIT_INVALID)
    # Written whole or not at all (a full disk leaves no half template).
    with Outputs(None, [("PATH", path)]) as out:
        out.write(path, lambda p: write_template(p, force=True))
    print(f"wrote {path}: the paper's Case 1 cell, every key commented; next: deltaph check {path}")
    return EXIT_OK
