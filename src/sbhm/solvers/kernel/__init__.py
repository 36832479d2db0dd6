"""The compiled integration kernel (numba, cached on disk), one module per job: ``laws``
(element forces, absorber sets, switching functions), ``motion`` (base motion),
``channels`` (peaks, deflection ranges, samples), ``fixed`` (Euler, RK4), ``adaptive``
(Dormand-Prince), ``batch`` (runs in parallel) and ``newton`` (static equilibrium).

The model arrives packed into plain arrays (:mod:`sbhm.solvers.packing`):

* ``minv[i]``: inverse mass [1/kg] of node ``i``; node 0 is the driven base (``minv = 0``).
* ``ei[e]`` and ``ep[e]``: integer and float columns of element ``e``, by the names of
  :mod:`sbhm.solvers.layout`.
* ``tx, ty``: all lookup tables, concatenated.
* ``S[s, e]``: section membership (section force = ``S @ F``).
* excitation: ``exc_code`` (0 piecewise-linear acceleration, 1 half-sine, 2 sine),
  ``exc_p`` parameters and the piecewise knots ``ex_t, ex_a, ex_s, ex_v, ex_u``.

Nothing is compiled at import; the first call compiles and caches to disk. Every
function uses ``error_model="numpy"``: Python's zero-division checks (a raise path
on every division) made the element loop 3-4x slower; no division here can meet a
zero (tables strictly increasing, stiffnesses > 0, inverse masses precomputed), and a
non-finite state is caught by the divergence check.
Physics and signs: docs/physics.md. Element laws mirror :mod:`sbhm.elements`.

numba's on-disk cache watches each function's own file only, so an edit of one kernel
module (or of :mod:`sbhm.solvers.layout`) would leave the others' compiled code stale
(they inline each other). Before the modules load, :func:`_invalidate_stale_cache`
compares a hash of all their sources with the one stored beside the cache and removes
the package's cache files when it changed; on an install that is not edited it only
reads one small file.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_SOURCES = sorted(_HERE.glob("*.py")) + [_HERE.parent / "layout.py"]


def _invalidate_stale_cache(here: Path = _HERE, sources: list[Path] = _SOURCES) -> None:
    """Remove the numba cache files in ``here/__pycache__`` when any of ``sources`` changed."""
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()
    cache = here / "__pycache__"
    stamp = cache / "sbhm_kernel_sources.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for pattern in ("*.nbi", "*.nbc"):
            for stale in cache.glob(pattern):
                stale.unlink()
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only install: numba keeps its cache elsewhere, and nothing is edited
        pass


_invalidate_stale_cache()

from sbhm.model import GRAVITY as G  # noqa: E402
from sbhm.solvers.kernel.adaptive import run_adaptive  # noqa: E402
from sbhm.solvers.kernel.batch import run_adaptive_batch, run_fixed_batch  # noqa: E402
from sbhm.solvers.kernel.fixed import run_euler, run_rk4  # noqa: E402
from sbhm.solvers.kernel.laws import element_force, rhs, update_sets  # noqa: E402
from sbhm.solvers.kernel.motion import base_motion  # noqa: E402
from sbhm.solvers.kernel.newton import static_newton, static_newton_batch  # noqa: E402
from sbhm.solvers.layout import (  # noqa: E402
    EXC_HALF_SINE,
    EXC_PIECEWISE,
    EXC_SINE,
    KIND_ABSORBER,
    KIND_CONTACT,
    KIND_SPRING_DAMPER,
    KIND_STRAP,
    SPRING_FORCE_TABLE,
    SPRING_LINEAR,
    SPRING_STIFFNESS_TABLE,
    STATUS_DIVERGED,
    STATUS_OK,
)

__all__ = [
    "EXC_HALF_SINE",
    "EXC_PIECEWISE",
    "EXC_SINE",
    "G",
    "KIND_ABSORBER",
    "KIND_CONTACT",
    "KIND_SPRING_DAMPER",
    "KIND_STRAP",
    "SPRING_FORCE_TABLE",
    "SPRING_LINEAR",
    "SPRING_STIFFNESS_TABLE",
    "STATUS_DIVERGED",
    "STATUS_OK",
    "base_motion",
    "element_force",
    "rhs",
    "run_adaptive",
    "run_adaptive_batch",
    "run_euler",
    "run_fixed_batch",
    "run_rk4",
    "static_newton",
    "static_newton_batch",
    "update_sets",
]
