"""How much memory a request may take: the estimate of a study's arrays is checked against what the
machine (and an address-space limit such as ``ulimit -v``) leaves this process, before any of them
is made, so that an oversized request is a ``ResourceError`` naming the size and the fix rather
than a ``MemoryError`` traceback or an abort."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TypeVar

from deltaph._core import ResourceError

T = TypeVar("T")

#: The share of the available memory one request may plan to use.
SHARE = 0.8


def _proc_field(path: str, key: str) -> float | None:
    """The first number after ``key`` on its line of ``/proc/...``, or None."""
    try:
        with open(path, encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith(key):
                    return float(line[len(key) :].split()[0])
    except (OSError, ValueError, IndexError):
        return None
    return None


def available_bytes() -> float | None:
    """Bytes of memory this process can still get, or None when the system does not say: the
    memory available (``MemAvailable``, else ``os.sysconf``'s free physical pages), and under an
    address-space limit (``RLIMIT_AS``) what is left of it."""
    avail = _proc_field("/proc/meminfo", "MemAvailable:")
    mem = avail * 1024.0 if avail is not None else None
    if mem is None:
        try:
            mem = float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            mem = None
    headroom = None
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        used = _proc_field("/proc/self/status", "VmSize:")
        if soft != resource.RLIM_INFINITY and used is not None:
            headroom = max(float(soft) - used * 1024.0, 0.0)
    except (ImportError, OSError, ValueError):
        headroom = None
    known = [x for x in (mem, headroom) if x is not None]
    return min(known) if known else None


def check_memory(nbytes: float, what: str, fix: str) -> None:
    """Raises ``ResourceError`` when ``nbytes`` (what ``what`` needs) exceed the share of the
    available memory a request may use; ``fix`` says what to ask for instead."""
    avail = available_bytes()
    if avail is not None and nbytes > SHARE * avail:
        raise ResourceError(f"{what} need {nbytes / 1e9:.3g} GB, more than the {avail / 1e9:.3g} GB of memory available; {fix}")


def allocating(make: Callable[[], T], what: str, fix: str) -> T:
    """``make()``, with a ``MemoryError`` (numpy's failed allocation) turned into a
    ``ResourceError`` naming ``what`` and ``fix``."""
    try:
        return make()
    except MemoryError as e:
        raise ResourceError(f"{what}: not enough memory ({e}); {fix}") from None
