"""The one unit table: every reader and command converts to SI through it.

Inside sbhm every value is SI (m, s, kg, N; docs/physics.md §1). Files and command lines
may give other units; :func:`convert` turns them into SI and refuses, with one sentence, a
unit it does not know or a unit of the wrong quantity (a force column in ``g``).

=============  ==============================================================
quantity       units (the first is the SI unit; factor to SI)
=============  ==============================================================
force          ``N``, ``kN`` (1e3), ``lbf`` (4.4482216152605, exact [1])
acceleration   ``m/s2``, ``g`` (standard gravity 9.80665 m/s², exact [2])
velocity       ``m/s``, ``mm/s`` (1e-3), ``km/h`` (1/3.6)
length         ``m``, ``mm`` (1e-3), ``cm`` (1e-2)
time           ``s``, ``ms`` (1e-3)
stiffness      ``N/m``, ``kN/m`` (1e3), ``N/mm`` (1e3)
damping        ``N s/m``, ``kN s/m`` (1e3)
mass           ``kg``
frequency      ``Hz``
=============  ==============================================================

Spellings: case does not matter (``KN`` is ``kN``, ``G`` is ``g``); ``m/s^2``, ``m/s²``, ``m_s2``, ``ms-2``, ``mps2`` are ``m/s2``; ``m_s`` and
``mps`` are ``m/s``; ``lb`` is ``lbf``; ``sec`` is ``s``; spaces are ignored except that
``N s/m`` may be written ``Ns/m`` or ``N.s/m``. The quantities ``displacement`` and
``deflection`` are names for ``length``.

References
----------
[1] NIST Special Publication 811 (2008), Guide for the Use of the International System
    of Units, Appendix B.8: 1 lbf = 4.448 221 615 260 5 N (exact, by definition).
[2] 3rd CGPM (1901): standard acceleration of gravity g_n = 9.806 65 m/s² (exact).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import overload

import numpy as np

from sbhm.errors import InputError
from sbhm.model import GRAVITY

#: N per pound-force (exact by definition, reference [1])
LBF = 4.4482216152605

#: quantity -> {canonical unit: factor to SI}; the first unit of each is the SI unit
UNITS: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "force": MappingProxyType({"N": 1.0, "kN": 1e3, "lbf": LBF}),
    "acceleration": MappingProxyType({"m/s2": 1.0, "g": GRAVITY}),
    "velocity": MappingProxyType({"m/s": 1.0, "mm/s": 1e-3, "km/h": 1.0 / 3.6}),
    "length": MappingProxyType({"m": 1.0, "mm": 1e-3, "cm": 1e-2}),
    "time": MappingProxyType({"s": 1.0, "ms": 1e-3}),
    "stiffness": MappingProxyType({"N/m": 1.0, "kN/m": 1e3, "N/mm": 1e3}),
    "damping": MappingProxyType({"N s/m": 1.0, "kN s/m": 1e3}),
    "mass": MappingProxyType({"kg": 1.0}),
    "frequency": MappingProxyType({"Hz": 1.0}),
})

#: other names of a quantity -> the quantity of :data:`UNITS`
QUANTITY_ALIASES: Mapping[str, str] = MappingProxyType({"displacement": "length", "deflection": "length"})

#: spelling (case folded, spaces removed) -> canonical unit, for the spellings that are
#: not a canonical unit already
_SPELLINGS: Mapping[str, str] = MappingProxyType({
    "n": "N", "kn": "kN", "lbf": "lbf", "lb": "lbf",
    "m/s2": "m/s2", "m/s^2": "m/s2", "m/s²": "m/s2", "m_s2": "m/s2", "ms-2": "m/s2", "m.s-2": "m/s2", "mps2": "m/s2",
    "g": "g",
    "m/s": "m/s", "m_s": "m/s", "mps": "m/s", "mm/s": "mm/s", "mm_s": "mm/s", "km/h": "km/h", "kmh": "km/h",
    "m": "m", "mm": "mm", "cm": "cm",
    "s": "s", "sec": "s", "ms": "ms",
    "n/m": "N/m", "n_m": "N/m", "kn/m": "kN/m", "kn_m": "kN/m", "n/mm": "N/mm", "n_mm": "N/mm",
    "ns/m": "N s/m", "n.s/m": "N s/m", "n*s/m": "N s/m", "n_s_m": "N s/m",
    "kns/m": "kN s/m", "kn.s/m": "kN s/m", "kn*s/m": "kN s/m",
    "kg": "kg", "hz": "Hz",
})

#: canonical unit -> its quantity
_QUANTITY_OF: Mapping[str, str] = MappingProxyType({u: q for q, units in UNITS.items() for u in units})


def quantity(name: str) -> str:
    """The quantity of :data:`UNITS` that ``name`` stands for (``"displacement"`` → ``"length"``)."""
    q = QUANTITY_ALIASES.get(str(name), str(name))
    if q not in UNITS:
        known = ", ".join(sorted(set(UNITS) | set(QUANTITY_ALIASES)))
        raise InputError(f"quantity must be one of {known}, got {name!r}")
    return q


def si_unit(name: str) -> str:
    """The SI unit of a quantity (``"force"`` → ``"N"``)."""
    return next(iter(UNITS[quantity(name)]))


def canonical(unit: str, what: str | None = None) -> str:
    """``'KN'`` → ``'kN'``, ``'m/s^2'`` → ``'m/s2'``; InputError for a unit not in the table
    (the message starts with ``what`` when given)."""
    text = str(unit).strip()
    if text in _QUANTITY_OF:
        return text
    key = text.replace(" ", "").casefold()
    if key in _SPELLINGS:
        return _SPELLINGS[key]
    known = "; ".join(f"{q} {', '.join(units)}" for q, units in UNITS.items())
    prefix = f"{what}: " if what else ""
    raise InputError(f"{prefix}unknown unit {unit!r}; known units: {known}")


def is_unit(unit: str) -> bool:
    """Whether ``unit`` is a spelling of a unit in the table."""
    try:
        canonical(unit)
    except InputError:
        return False
    return True


def unit_quantity(unit: str) -> str:
    """The quantity a unit measures (``'kN'`` → ``'force'``)."""
    return _QUANTITY_OF[canonical(unit)]


def factor(unit: str, quantity_name: str, what: str = "the value") -> float:
    """Factor from ``unit`` to the SI unit of ``quantity_name``.

    InputError (naming ``what``) for an unknown unit or a unit of another quantity."""
    q = quantity(quantity_name)
    canon = canonical(unit, what)
    table = UNITS[q]
    if canon not in table:
        raise InputError(f"{what} holds {q} values but its unit is {unit!r}; use {' or '.join(table)}")
    return table[canon]


@overload
def convert(values: float, unit: str, quantity_name: str, what: str = ...) -> float: ...
@overload
def convert(values: np.ndarray, unit: str, quantity_name: str, what: str = ...) -> np.ndarray: ...
def convert(values: float | np.ndarray, unit: str, quantity_name: str, what: str = "the value") -> float | np.ndarray:
    """``values`` in ``unit`` → SI (``convert(5.0, "kN", "force") == 5000.0``).

    A float stays a float; anything else becomes a float array. InputError for an unknown
    unit or a unit of another quantity (the message names ``what``)."""
    f = factor(unit, quantity_name, what)
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        return float(values) * f
    return np.asarray(values, dtype=float) * f


def from_si(values: float | np.ndarray, unit: str, quantity_name: str, what: str = "the value") -> float | np.ndarray:
    """The inverse of :func:`convert`: SI ``values`` expressed in ``unit``."""
    f = factor(unit, quantity_name, what)
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        return float(values) / f
    return np.asarray(values, dtype=float) / f


__all__ = [
    "LBF",
    "QUANTITY_ALIASES",
    "UNITS",
    "canonical",
    "convert",
    "factor",
    "from_si",
    "is_unit",
    "quantity",
    "si_unit",
    "unit_quantity",
]
