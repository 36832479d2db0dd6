"""Automatic knot placement: table knots where the reference cases reach.

A fit can bend a table only at its knots (docs/calibration.md). The SBHM default tables
have knots at ``delta_L x (1, 2, 4, 8)`` (docs/models.md), so a characteristic that bends
elsewhere — a real dummy's — cannot be followed, and a fit that matches the fitted cases
by compromise predicts other cases poorly. :func:`auto_knots` re-knots each fitted table
beyond its linear range from the deflections the cases actually produce:

* the **reach** of an element is its largest compression (and, for a table with a tension
  side, its largest extension) over the cases, from every solver step of a run of the
  starting model (:func:`reach_of`);
* on each side the linear range reaches, the knots strictly between the end of the
  linear range ``x_L`` and ``margin x reach`` are replaced by ``count`` knots evenly
  spaced from ``x_L`` (excluded) to ``margin x reach`` (included); knots farther out are
  kept, so the table's shape beyond the data (and its extrapolation) stays;
* the new ordinates are the starting table's values there (its characteristic is
  sampled, so the start changes only between the new knots), and the linear range is
  left exactly as it was.

``margin`` (default 1.3) leaves room for a fitted characteristic softer than the start's
(the fitted model then reaches farther). The linear range stays fixed and linear, and the
fit's monotonicity bounds (:mod:`sbhm.calibration.parametrisation`) hold on any knots.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sbhm.calibration.parametrisation import linear_block, table_of, with_table
from sbhm.elements import TabulatedForce, TabulatedStiffness
from sbhm.errors import InputError
from sbhm.model import Model

#: knots placed on each side a case reaches beyond the linear range (project's choice)
DEFAULT_COUNT = 8
#: the new knots run to this many times the reach (project's choice)
DEFAULT_MARGIN = 1.3


def reach_of(results: Sequence[object], elements: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Largest compression and extension [m] of each element over ``results`` (every
    solver step, :meth:`sbhm.Result.deflection_ranges`)."""
    out: dict[str, tuple[float, float]] = {}
    ranges = [r.deflection_ranges() for r in results]  # type: ignore[attr-defined]
    for name in elements:
        comp = max(float(d[name].max_compression_m) for d in ranges)
        ext = max(float(d[name].max_extension_m) for d in ranges)
        out[name] = (comp, ext)
    return out


def linear_ranges(model: Model, elements: Sequence[str]) -> dict[str, tuple[float, float]]:
    """The linear range ``(x_lower, x_upper)`` [m] of each element's table (the block of
    :func:`~sbhm.calibration.parametrisation.linear_block`)."""
    out = {}
    for name in elements:
        spring = table_of(model, name)
        lo, hi = linear_block(spring, name)
        out[name] = (float(spring.deflection[lo]), float(spring.deflection[hi]))
    return out


def _side(x: np.ndarray, end: float, reach: float, count: int, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """(knots kept, knots added) on one side, in magnitudes: ``end`` the linear range's
    end, ``x`` the side's knot magnitudes beyond it."""
    top = margin * reach
    new = np.linspace(end, top, count + 1)[1:]
    keep = x[x > top * (1 + 1e-9)]
    return keep, new


def auto_knots(
    model: Model,
    reach: Mapping[str, tuple[float, float]],
    *,
    count: int = DEFAULT_COUNT,
    margin: float = DEFAULT_MARGIN,
    ranges: Mapping[str, tuple[float, float]] | None = None,
) -> tuple[Model, dict[str, list[float]]]:
    """``model`` with each table in ``reach`` re-knotted where the cases reach (module
    docstring), and the knots [m] placed per element.

    ``reach`` maps element → (largest compression, largest extension) [m]; ``ranges``
    the linear range of each element (default :func:`linear_ranges` of ``model``). A
    side the cases do not reach beyond the linear range keeps its knots.
    """
    if not (isinstance(count, int) and not isinstance(count, bool) and count >= 1):
        raise InputError(f"knots: the number of knots per side must be an integer >= 1, got {count!r}")
    if not (isinstance(margin, (int, float)) and np.isfinite(margin) and margin >= 1.0):
        raise InputError(f"knot margin must be a finite number >= 1, got {margin!r}")
    ranges = dict(ranges) if ranges is not None else linear_ranges(model, list(reach))
    placed: dict[str, list[float]] = {}
    for name, (comp, ext) in reach.items():
        spring = table_of(model, name)
        x = np.asarray(spring.deflection, dtype=float)
        a, b = ranges[name]
        inside = x[(x >= a - 1e-15) & (x <= b + 1e-15)]
        pos, neg = x[x > b + 1e-15], -x[x < a - 1e-15][::-1]
        added: list[float] = []
        if b > 0 and comp > b:
            keep, new = _side(pos, b, comp, count, margin)
            pos = np.concatenate([new, keep])
            added += new.tolist()
        if x[0] < 0 and a < 0 and ext > -a:
            keep, new = _side(neg, -a, ext, count, margin)
            neg = np.concatenate([new, keep])
            added += (-new).tolist()
        if not added:
            continue
        xs = np.concatenate([-neg[::-1], inside, pos])
        ys = [_value(spring, float(v)) for v in xs]
        model = with_table(model, name, type(spring)(tuple(xs.tolist()), tuple(ys)))
        placed[name] = sorted(added)
    return model, placed


def _value(spring: TabulatedStiffness | TabulatedForce, x: float) -> float:
    """The table's ordinate at ``x`` (stiffness or force), linear interpolation and
    extrapolation as the law evaluates it."""
    xs = np.asarray(spring.deflection, dtype=float)
    ys = np.asarray(spring.ordinates, dtype=float)
    j = int(np.clip(np.searchsorted(xs, x) - 1, 0, xs.size - 2))
    return float(ys[j] + (ys[j + 1] - ys[j]) * (x - xs[j]) / (xs[j + 1] - xs[j]))


__all__ = ["DEFAULT_COUNT", "DEFAULT_MARGIN", "auto_knots", "linear_ranges", "reach_of"]
