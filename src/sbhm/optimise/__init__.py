"""Design optimisation over a study's scenario set (docs/design-study.md).

* :mod:`sbhm.optimise.spec` — the ``[optimise]`` table of a study file -> :class:`Problem`.
* :mod:`sbhm.optimise.evaluate` — designs x scenarios as one batch of runs (local or Dask).
* :mod:`sbhm.optimise.aggregate` — a design's objectives and constraints over the scenarios.
* :mod:`sbhm.optimise.store` — the optimisation folder: manifest, batches written atomically.
* :mod:`sbhm.optimise.driver` — differential evolution (scipy) and NSGA-II (pymoo), resumable.
* :mod:`sbhm.optimise.results` — ``optimum.json``, evaluations, the Pareto front, verdicts.
* :mod:`sbhm.optimise.figures` — convergence, Pareto front, best against baseline forces.
* :mod:`sbhm.optimise.commands` — the ``sbhm optimise`` command.

Importing this package loads none of them (scipy, pandas, pydantic and pymoo load on use).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "Problem": "sbhm.optimise.spec",
    "read_problem": "sbhm.optimise.spec",
    "Evaluator": "sbhm.optimise.evaluate",
    "run_optimisation": "sbhm.optimise.driver",
    "Outcome": "sbhm.optimise.driver",
    "optimum": "sbhm.optimise.results",
}


def __getattr__(name: str) -> Any:
    """Load the names of :data:`_LAZY` on first use (PEP 562)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sbhm.optimise' has no attribute {name!r}")


__all__ = sorted(_LAZY)
