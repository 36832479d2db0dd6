"""How an element law declares its numbers, and the lookup tables the laws share.

* :class:`Parameter` — one number of a law (name, unit, bounds, the kernel column it packs
  into, its model-file default); :func:`check_parameters` validates a law's numbers.
* :func:`validate_table` — a lookup table's checks (finite, at least 2 points, strictly
  increasing abscissae, ordinates above a floor); :func:`interpolate` — the piecewise-linear
  lookup with linear extrapolation (docs/physics.md §2), and :func:`table_segment`, the
  segment the compiled kernel picks; :func:`read_table` / :func:`write_table` — table files.
* :data:`DAMPING` — the damping parameter every law has.

The laws themselves are in :mod:`sbhm.elements` (springs, spring-damper, contact, strap)
and :mod:`sbhm.absorbers` (crush absorbers); both build on this module.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbhm._checks import finite
from sbhm.errors import InputError
from sbhm.solvers import layout as L


@dataclass(frozen=True)
class Parameter:
    """One number of a law, as declared by the law.

    ``name`` is the attribute, the model-file key and the variant/study name; ``label``
    and ``unit`` are shown to people; ``minimum`` (``None``: any finite value) and
    ``strict`` bound it; ``column`` is the ``ep`` column (:mod:`sbhm.solvers.layout`) it
    packs into; ``default`` is its documented model-file default (``None``: required).
    """

    name: str
    label: str
    unit: str
    minimum: float | None = 0.0
    strict: bool = False
    column: int | None = None
    default: float | None = None
    aliases: tuple[str, ...] = ()

    def check(self, value: Any, path: str) -> float:
        """``value`` as a validated float; ``path`` names it in the error."""
        if isinstance(value, bool):
            raise InputError(f"{path} must be a number [{self.unit}], got {value!r}")
        return finite(f"{path} [{self.unit}]", value, minimum=self.minimum, strict=self.strict)

    def read(self, data: dict[str, Any], path: str) -> float:
        """The parameter from a model-file object, required unless it has a default."""
        if self.name not in data:
            if self.default is None:
                raise InputError(f"{path}.{self.name} is missing: give the {self.label} [{self.unit}]")
            return self.default
        return self.check(data[self.name], f"{path}.{self.name}")


def check_parameters(law: Any) -> None:
    """Validate a law's declared parameters in place, naming each ``<law>.<parameter>``."""
    kind = getattr(law, "TYPE", None) or law.LAW
    for p in law.PARAMETERS:
        object.__setattr__(law, p.name, p.check(getattr(law, p.name), f"{kind}.{p.name} ({p.label})"))


def validate_table(
    path: str, x: Any, y: Any, y_name: str, y_minimum: float | None, x_name: str = "deflection"
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Validate a lookup table: finite, at least 2 points, strictly increasing abscissa,
    ordinates at or above ``y_minimum`` where given."""
    try:
        xa = np.asarray(x, dtype=float).ravel()
        ya = np.asarray(y, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"{path}: table values must be numbers") from None
    if xa.size != ya.size:
        raise InputError(f"{path}: {x_name} has {xa.size} points but {y_name} has {ya.size}")
    if xa.size < 2:
        raise InputError(f"{path}: a table needs at least 2 points, got {xa.size}")
    for name, arr in ((x_name, xa), (y_name, ya)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise InputError(f"{path}.{name}[{bad[0]}] must be finite, got {arr[bad[0]]}")
    falls = np.flatnonzero(np.diff(xa) <= 0)
    if falls.size:
        j = int(falls[0]) + 1
        raise InputError(f"{path}.{x_name}[{j}] must be above {x_name}[{j - 1}] (strictly increasing), got {xa[j]:g}")
    if y_minimum is not None:
        low = np.flatnonzero(ya < y_minimum)
        if low.size:
            j = int(low[0])
            raise InputError(f"{path}.{y_name}[{j}] must be >= {y_minimum:g}, got {ya[j]:g}")
    return tuple(xa.tolist()), tuple(ya.tolist())


def interpolate(x: float, xs: tuple[float, ...], ys: tuple[float, ...]) -> float:
    """Piecewise-linear interpolation with linear extrapolation beyond both ends.

    This is the Simulink 1-D Lookup Table default (``Linear point-slope`` inside,
    ``Linear`` extrapolation), which the paper's K(U) blocks use.
    """
    n = len(xs)
    if not math.isfinite(x):
        return math.nan
    if x <= xs[0]:
        j = 0
    elif x >= xs[-1]:
        j = n - 2
    else:
        j = int(np.searchsorted(xs, x, side="right")) - 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return ys[j] + slope * (x - xs[j])


def table_segment(x: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Segment index of each ``x`` as the kernel's lookup chooses it (the right segment at
    a knot, the end segments extrapolated)."""
    return np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)


def read_table(path: Path, y_name: str) -> tuple[list[float], list[float]]:
    if not path.is_file():
        raise InputError(f"table file {path} does not exist")
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(path.read_text())
            return data["deflection"], data[y_name]
        except (json.JSONDecodeError, KeyError, TypeError):
            raise InputError(f"table file {path} must be JSON with lists 'deflection' and '{y_name}'") from None
    rows: list[list[float]] = []
    for number, line in enumerate(path.read_text(encoding="utf-8-sig").splitlines(), start=1):
        cells = [c.strip() for c in line.split(",")]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not rows:  # a header row
                continue
            raise InputError(f"table file {path} line {number}: values must be numbers") from None
        if len(values) != 2:
            raise InputError(f"table file {path} line {number}: expected 2 columns, got {len(values)}")
        rows.append(values)
    if not rows:
        raise InputError(f"table file {path} has no data rows")
    arr = np.asarray(rows)
    return arr[:, 0].tolist(), arr[:, 1].tolist()


def write_table(path: Path, x: tuple[float, ...], y: tuple[float, ...], y_name: str, unit: str) -> None:
    if path.suffix.lower() == ".json":
        path.write_text(json.dumps({"deflection": list(x), y_name: list(y)}, indent=2) + "\n")
        return
    lines = [f"deflection_m,{y_name}_{unit.replace('/', '_per_')}"]
    lines += [f"{a!r},{b!r}" for a, b in zip(x, y)]
    path.write_text("\n".join(lines) + "\n")


#: the linear damping every law has, in parallel with its spring or crush characteristic
DAMPING = Parameter("damping", "damping c", "N s/m", column=L.DAMPING)


__all__ = ["DAMPING", "Parameter", "check_parameters", "interpolate", "read_table", "table_segment", "validate_table", "write_table"]
