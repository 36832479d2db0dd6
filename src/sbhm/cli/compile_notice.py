"""Say "compiling the solver (once)…" on stderr before a run that will compile the kernel.

The first run after an install compiles the numba kernel (up to ~15 s on a small
machine) and caches it on disk; later runs load it at once (README.md). Whether the cache
is cold is decided without compiling anything: a solver's entry point is warm when it has
been compiled in this process already, or when numba's on-disk index for it exists and
matches the current source (the index is a few hundred bytes; reading it costs
microseconds). Anything unexpected (another numba, a kernel without that entry point)
counts as warm: the notice is a courtesy and never stops a run.
"""

from __future__ import annotations

import sys
from typing import Any

#: entry points of the compiled kernel a run of each solver calls first, besides the
#: static solve that every run starts from (module sbhm.solvers.kernel)
ENTRY_POINTS: dict[str, tuple[str, ...]] = {
    "euler": ("run_euler", "static_newton"),
    "rk4": ("run_rk4", "static_newton"),
    "adaptive": ("run_adaptive", "static_newton"),
}

MESSAGE = "compiling the solver (once)…"


def is_cached(dispatcher: Any) -> bool:
    """Whether the numba ``dispatcher`` can run without compiling: it holds a compiled
    overload already, or its on-disk cache index is present and current."""
    try:
        if dispatcher.overloads:
            return True
        cache = dispatcher._cache  # numba's FunctionCache of a cache=True function
        return bool(cache._cache_file._load_index())  # {} when missing or stale
    except Exception:  # noqa: BLE001 - another numba: never fail a run over a notice
        return True


def cold_entry_points(solver: str) -> list[str]:
    """The entry points of ``solver`` that would compile on their first call."""
    try:
        from sbhm.solvers import kernel
    except Exception:  # noqa: BLE001 - the run itself will report a broken install
        return []
    return [name for name in ENTRY_POINTS.get(solver, ()) if hasattr(kernel, name) and not is_cached(getattr(kernel, name))]


def announce_compile(solver: str) -> bool:
    """Print :data:`MESSAGE` on stderr when a run of ``solver`` will compile; return
    whether it did."""
    if not cold_entry_points(solver):
        return False
    sys.stderr.write(MESSAGE + "\n")
    sys.stderr.flush()
    return True


__all__ = ["ENTRY_POINTS", "MESSAGE", "announce_compile", "cold_entry_points", "is_cached"]
