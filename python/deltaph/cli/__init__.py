"""The ``deltaph`` command: demo, init, plan, check, sweep, payload, cycle, compare, map, sim.

Exit codes: 0 ok, 1 an internal error (a bug in deltaph: please report it with the config),
2 invalid input (bad config, bad task, unreachable path, missing matplotlib, unwritable output),
3 infeasible (no p1 meets the joint limits, the planned cycle breaks them, or the carried part
hits a partition of the configured ``[cell]``).
Errors go to stderr, one readable line each, never a traceback. Nothing that breaks a configured
limit is written unless ``--allow-violations`` is given, and then the files say so.

Layout: :mod:`deltaph.cli.parser` builds the parser, one module per command (``plan``, ``check``,
``sweep``, ``payload``, ``cycle``, ``compare``, ``map``, ``sim``, ``init``, ``demo``) runs it,
:mod:`deltaph.cli.tables` formats what they print and :mod:`deltaph.cli.outputs` writes their
files. The planning, the studies and the simulation they call live in the domain modules.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np

from deltaph._core import DeltaphError
from deltaph.cli.common import EXIT_INFEASIBLE, EXIT_INTERNAL, EXIT_INVALID, EXIT_OK, CliError
from deltaph.cli.parser import build_parser
from deltaph.optimize import InfeasibleError

__all__ = ["EXIT_INFEASIBLE", "EXIT_INTERNAL", "EXIT_INVALID", "EXIT_OK", "CliError", "build_parser", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the ``deltaph`` command on ``argv`` (``sys.argv[1:]`` when None) and returns its exit code."""
    args = build_parser().parse_args(argv)
    if args.command in ("plan", "cycle", "sim") and args.rate is not None and not (np.isfinite(args.rate) and 0 < args.rate <= 1e6):
        print(f"deltaph: error: --rate must be a number in (0, 1e6] Hz, got {args.rate}", file=sys.stderr)
        return EXIT_INVALID
    try:
        return int(args.func(args))
    except CliError as e:
        print(f"deltaph: error: {e}", file=sys.stderr)
        return e.code
    except InfeasibleError as e:
        print(f"deltaph: error: infeasible: {e}", file=sys.stderr)
        return EXIT_INFEASIBLE
    except DeltaphError as e:
        print(f"deltaph: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return EXIT_OK
    except MemoryError:
        print("deltaph: error: out of memory: ask for less (a lower --rate, a coarser grid, fewer steps)", file=sys.stderr)
        return EXIT_INVALID
    except RecursionError:
        print("deltaph: error: an input nested too deeply to process", file=sys.stderr)
        return EXIT_INVALID
    except OSError as e:  # a file that cannot be read or written
        print(f"deltaph: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INVALID
    except (ValueError, TypeError, ArithmeticError, LookupError, AttributeError) as e:  # the last line of defence: one line
        # Bad input is refused above with a typed error; anything else is deltaph's own fault.
        print(
            f"deltaph: internal error: {type(e).__name__}: {e} (a bug in deltaph, not in your input: please report it with the config)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
