"""Design studies (docs/studies.md): a study file, occupant populations, resumable sweeps.

* :mod:`sbhm.studies.spec` — the study file (TOML, validated) -> :class:`Study`.
* :mod:`sbhm.studies.paths` — model-parameter paths (``elements.<name>.law.damping``).
* :mod:`sbhm.studies.population` — occupant scaling, presets and the limits that follow.
* :mod:`sbhm.studies.plan` — the run list with stable integer ids (grid, lhs, sobol).
* :mod:`sbhm.studies.runner` — chunks through the batch kernel, local or on Dask.
* :mod:`sbhm.studies.store` — the study folder: manifest, atomic chunks, results.
* :mod:`sbhm.studies.summary` — pass rates, worst cases, tornado, Sobol indices.
* :mod:`sbhm.studies.commands` — the ``sbhm study`` command group.

Importing this package loads none of them (scipy, pandas and pydantic load on use).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "OCCUPANT_PRESETS": "sbhm.studies.population",
    "Occupant": "sbhm.studies.population",
    "scale_occupant": "sbhm.studies.population",
    "occupant_limits": "sbhm.studies.population",
    "Study": "sbhm.studies.spec",
    "read_study_file": "sbhm.studies.spec",
    "load_study": "sbhm.studies.store",
    "run_study": "sbhm.studies.runner",
    "summarise": "sbhm.studies.summary",
}


def __getattr__(name: str) -> Any:
    """Load the names of :data:`_LAZY` on first use (PEP 562)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sbhm.studies' has no attribute {name!r}")


__all__ = sorted(_LAZY)
