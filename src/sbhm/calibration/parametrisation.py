"""The unknowns of a table fit, and the map from their values to a model.

For each element chosen for fitting, the unknowns are the ordinates of its table **beyond
its linear range**. The linear range is the block of knots around ``delta = 0`` with equal
stiffness (a stiffness table) or collinear points (a force table); it stays fixed, so the
characteristic stays exactly linear there with its slope (R = 1), unless
``free_linear=True`` scales the whole block by one factor (still linear).

*Stiffness tables* ``k(delta)`` (force ``k(delta)*delta``, docs/physics.md §2): the
unknown at knot ``j`` beyond the linear range is the ratio ``r_j = k_j / k_{j-1}`` to the
knot nearer zero (mirrored on the tension side). Between knots the force is quadratic in
``delta``, so force increments >= 0 at the knots would not make it monotonic; it is
monotonic on the whole segment exactly when ``r_j >= |x_j| / (2|x_j| - |x_{j-1}|)``
(dF/ddelta >= 0 at both ends of the segment), and past the outermost knot (linear
extrapolation of ``k``) exactly when that knot's ``r >= 1``. These are the lower bounds;
the upper bound is ``max_ratio`` (default 10). Every fitted table is therefore
non-decreasing in force everywhere, by construction.

*Force tables* ``F(delta)``: the unknown is the slope of each segment beyond the linear
range relative to the linear slope, bounded to ``[0, 100]``: non-decreasing.

*Damping* of the elements named in ``damping=``: ``c`` [N s/m] in ``[0, max(10 c0, 4000)]``.

``literature_bounds=True`` applies the ranges the source paper quotes for optimising such
models (Kazarian: lumbar 100–300 kN/m, thoracic 150–200 kN/m — the linear-range
stiffness, so only with ``free_linear``; Mertens: damping 500–4 000 N s/m).

The law type never changes: a contact (the SBHM buttock) stays a compression-only
contact, a bilateral spring stays bilateral. :func:`check_constraints` verifies all this
on a fitted model. See docs/calibration.md.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm.elements import TabulatedForce, TabulatedStiffness
from sbhm.errors import InputError
from sbhm.model import Model

Table = TabulatedStiffness | TabulatedForce

#: Kazarian (cadaver tests), as quoted by the source paper: linear-range stiffness [N/m]
LITERATURE_STIFFNESS = {"lumbar": (100e3, 300e3), "thoracic": (150e3, 200e3)}
#: Mertens, as quoted by the source paper: damping coefficients [N s/m]
LITERATURE_DAMPING = (500.0, 4000.0)
LITERATURE_SOURCE = (
    "source paper §2: Kazarian (lumbar 100-300 kN/m, thoracic 150-200 kN/m), "
    "Mertens (damping 500-4000 N s/m)"
)
#: force tables: segment slope bounded to this many times the linear slope
MAX_FORCE_SLOPE = 100.0
#: relative tolerance for "equal stiffness" / "collinear" when finding the linear range
_LINEAR_RTOL = 1e-9


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Parameter:
    """One unknown of the fit.

    ``kind``: ``knot_ratio`` (stiffness table: ``k_j / k_inner``), ``force_slope`` (force
    table: segment slope / linear slope), ``linear_scale`` (factor on the linear range) or
    ``damping`` [N s/m]. ``knot`` is the table index and ``deflection`` its deflection [m].
    """

    name: str
    element: str
    kind: str
    knot: int | None
    deflection: float | None
    lower: float
    upper: float
    start: float
    description: str

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def table_of(model: Model, element: str) -> Table:
    """The table (``TabulatedStiffness`` or ``TabulatedForce``) inside ``element``'s law;
    InputError when the law has none."""
    el = model.element(element)  # InputError for an unknown element
    spring = getattr(el.law, "spring", None)
    if not isinstance(spring, (TabulatedStiffness, TabulatedForce)):
        raise InputError(
            f"element {element!r} of model {model.name!r} has no table to fit ({type(el.law).__name__} with "
            f"{type(spring if spring is not None else el.law).__name__}); fit its damping with damping=[{element!r}]"
        )
    return spring


def with_table(model: Model, element: str, table: Table) -> Model:
    """``model`` with the table inside ``element``'s law replaced (law type kept)."""
    el = model.element(element)
    law = dataclasses.replace(el.law, spring=table)  # type: ignore[call-arg, arg-type]
    return model.with_element(dataclasses.replace(el, law=law))


@dataclass(frozen=True)
class TableUnknowns:
    """One fitted table: its knots ``x`` [m] and starting ordinates ``y0`` (stiffness
    [N/m] or force [N], as ``law`` says), the linear block ``lo..hi`` (inclusive) and its
    slope [N/m]."""

    element: str
    law: str  # "stiffness" | "force"
    x: np.ndarray
    y0: np.ndarray
    lo: int  # linear block [lo, hi], inclusive
    hi: int
    slope: float  # linear slope (k for stiffness tables, dF/dx for force tables)


def linear_block(spring: TabulatedStiffness | TabulatedForce, element: str = "element") -> tuple[int, int]:
    """Indices ``(lo, hi)`` of the knots of the table's linear range around ``delta = 0``.

    Stiffness table: the largest run of neighbouring knots with equal stiffness whose span
    contains 0. Force table: the largest run of collinear knots whose span contains 0.
    InputError when there is none (two knots at least).
    """
    x = np.asarray(spring.deflection, dtype=float)
    n = x.size
    if not (x[0] <= 0.0 <= x[-1]):
        raise InputError(f"element {element!r}: its table must span zero deflection to have a linear range to keep")
    # segment(s) touching 0
    i = int(np.searchsorted(x, 0.0, side="right")) - 1
    i = min(max(i, 0), n - 2)
    candidates = [(i, i + 1)]
    if x[i] == 0.0 and i > 0:
        candidates.append((i - 1, i))
    best: tuple[int, int] | None = None
    for a, b in candidates:
        if not _in_line(spring, a, b, a, b):
            continue
        while a > 0 and _in_line(spring, a - 1, b, a, b):
            a -= 1
        while b < n - 1 and _in_line(spring, a, b + 1, a, b):
            b += 1
        if best is None or b - a > best[1] - best[0]:
            best = (a, b)
    if best is None:
        raise InputError(
            f"element {element!r}: its table has no linear range around zero deflection (neighbouring knots of "
            "equal stiffness, or collinear force points, spanning 0), which the calibration keeps fixed"
        )
    return best


def block_in(spring: Table, element: str, lower: float, upper: float) -> tuple[int, int]:
    """Indices ``(lo, hi)`` of the table's knots in ``[lower, upper]`` [m], which must be
    a linear block spanning 0 (InputError otherwise)."""
    x = np.asarray(spring.deflection, dtype=float)
    tol = 1e-12 * max(abs(lower), abs(upper), 1e-300)
    idx = np.flatnonzero((x >= lower - tol) & (x <= upper + tol))
    if idx.size < 2 or not (x[idx[0]] <= 0.0 <= x[idx[-1]]):
        raise InputError(
            f"element {element!r}: its linear range [{lower:g}, {upper:g}] m must hold two table knots at least and span 0"
        )
    lo, hi = int(idx[0]), int(idx[-1])
    if not _in_line(spring, lo, hi, lo, hi):
        raise InputError(f"element {element!r}: the table is not linear on its linear range [{lower:g}, {upper:g}] m")
    return lo, hi


def _in_line(spring: Table, a: int, b: int, a0: int, b0: int) -> bool:
    """Are knots a..b in the linear relation of the block a0..b0?"""
    x = np.asarray(spring.deflection, dtype=float)
    if isinstance(spring, TabulatedStiffness):
        k = np.asarray(spring.stiffness, dtype=float)
        ref = k[a0]
        return bool(np.all(np.abs(k[a : b + 1] - ref) <= _LINEAR_RTOL * max(abs(ref), 1e-300)))
    f = np.asarray(spring.force_values, dtype=float)
    if b0 == a0:
        return True
    s = (f[b0] - f[a0]) / (x[b0] - x[a0])
    pred = f[a0] + s * (x[a : b + 1] - x[a0])
    scale = max(np.max(np.abs(f[a0 : b0 + 1])), abs(s) * (x[b0] - x[a0]), 1e-300)
    return bool(np.all(np.abs(f[a : b + 1] - pred) <= _LINEAR_RTOL * scale))


def _ratio_floor(x_out: float, x_in: float) -> float:
    """Least k_out/k_in that keeps k(d)*d non-decreasing on the segment (same side of 0)."""
    ao, ai = abs(x_out), abs(x_in)
    return ao / (2.0 * ao - ai)


class Parametrisation:
    """The unknowns of a fit and the map from their values to a :class:`Model`.

    Parameters
    ----------
    model : Model
        The starting model (its tables and damping are the start).
    elements : sequence of str, optional
        Elements whose tables are fitted; default every element with a table that has
        knots beyond its linear range.
    damping : sequence of str
        Elements whose damping is fitted too.
    free_linear : bool
        Also fit one factor on each table's linear range (default: fixed).
    literature_bounds : bool
        Bound the linear-range stiffness of ``lumbar``/``thoracic`` and every fitted
        damping by the literature ranges (module docstring).
    max_ratio : float
        Upper bound of each knot's stiffness ratio to its inner neighbour (> 1).
    linear_ranges : mapping, optional
        Element → ``(x_lower, x_upper)`` [m]: its linear range, given instead of found
        from the table (:func:`linear_block`). A table re-knotted beyond its linear range
        (:func:`sbhm.calibration.knots.auto_knots`) can have new knots that continue the
        linear characteristic (a tension side extrapolated at the linear stiffness); they
        are unknowns, not part of the fixed range. The knots inside must be linear.
    """

    def __init__(
        self,
        model: Model,
        elements: Sequence[str] | None = None,
        damping: Sequence[str] = (),
        *,
        free_linear: bool = False,
        literature_bounds: bool = False,
        max_ratio: float = 10.0,
        linear_ranges: Mapping[str, tuple[float, float]] | None = None,
    ) -> None:
        if not isinstance(model, Model):
            raise InputError(f"model must be a sbhm Model (see sbhm.load_model), got {type(model).__name__}")
        if not (isinstance(max_ratio, (int, float)) and math.isfinite(max_ratio) and max_ratio > 1.0):
            raise InputError(f"max_ratio must be a finite number > 1, got {max_ratio!r}")
        if isinstance(elements, str):
            elements = [e.strip() for e in elements.split(",") if e.strip()]
        if isinstance(damping, str):
            damping = [e.strip() for e in damping.split(",") if e.strip()]
        self.model = model
        self.free_linear = bool(free_linear)
        self.literature_bounds = bool(literature_bounds)
        self.max_ratio = float(max_ratio)
        self.notes: list[str] = []
        tabulated = [e.name for e in model.elements if isinstance(getattr(e.law, "spring", None), (TabulatedStiffness, TabulatedForce))]
        if elements is None:
            chosen = []
            for name in tabulated:
                table = table_of(model, name)
                lo, hi = linear_block(table, name)
                if free_linear or lo > 0 or hi < len(table.deflection) - 1:
                    chosen.append(name)
        else:
            chosen = list(dict.fromkeys(elements))
            for name in chosen:
                table_of(model, name)  # InputError for an unknown element or one without a table
        for name in damping:
            el = model.element(name)
            if not hasattr(el.law, "damping"):
                raise InputError(f"element {name!r} has no damping to fit")
        self.tables: list[TableUnknowns] = []
        params: list[Parameter] = []
        self.linear_ranges: dict[str, tuple[float, float]] = {}
        for name in chosen:
            spring = table_of(model, name)
            if linear_ranges is not None and name in linear_ranges:
                lo, hi = block_in(spring, name, *linear_ranges[name])
            else:
                lo, hi = linear_block(spring, name)
            x = np.asarray(spring.deflection, dtype=float)
            self.linear_ranges[name] = (float(x[lo]), float(x[hi]))
            if isinstance(spring, TabulatedStiffness):
                y = np.asarray(spring.stiffness, dtype=float)
                slope, law = float(y[lo]), "stiffness"
                if not slope > 0:
                    raise InputError(f"element {name!r}: the linear-range stiffness must be > 0 N/m, got {slope:g}")
            else:
                y = np.asarray(spring.force_values, dtype=float)
                slope, law = float((y[hi] - y[lo]) / (x[hi] - x[lo])), "force"
                if not slope > 0:
                    raise InputError(f"element {name!r}: the linear-range slope must be > 0 N/m, got {slope:g}")
            self.tables.append(TableUnknowns(name, law, x, y, lo, hi, slope))
            if free_linear:
                lower, upper = 0.1, 10.0
                source = "0.1-10 x the start"
                if literature_bounds and name in LITERATURE_STIFFNESS:
                    a, b = LITERATURE_STIFFNESS[name]
                    lower, upper, source = a / slope, b / slope, f"{a / 1e3:g}-{b / 1e3:g} kN/m (literature)"
                params.append(Parameter(
                    f"{name}.linear_scale", name, "linear_scale", None, None, lower, upper, 1.0,
                    f"factor on the linear-range stiffness {slope:.6g} N/m ({source})",
                ))
            outer = [j for j in range(hi + 1, x.size)] + [j for j in range(lo - 1, -1, -1)]
            for j in outer:
                inner = j - 1 if j > hi else j + 1
                outermost = j == x.size - 1 or j == 0
                if law == "stiffness":
                    start = y[j] / y[inner]
                    lower = max(_ratio_floor(x[j], x[inner]), 1.0 if outermost else 0.0)
                    upper = self.max_ratio
                    params.append(Parameter(
                        f"{name}.k_ratio[{j}]", name, "knot_ratio", j, float(x[j]), lower, upper, float(start),
                        f"k({x[j] * 1e3:.4g} mm) / k({x[inner] * 1e3:.4g} mm)",
                    ))
                else:
                    start = (y[j] - y[inner]) / (x[j] - x[inner]) / slope
                    params.append(Parameter(
                        f"{name}.slope[{j}]", name, "force_slope", j, float(x[j]), 0.0,
                        max(MAX_FORCE_SLOPE, 2.0 * start), float(start),
                        f"slope {x[inner] * 1e3:.4g}..{x[j] * 1e3:.4g} mm / linear slope",
                    ))
        for name in dict.fromkeys(damping):
            c0 = float(model.element(name).law.damping)
            lower, upper = 0.0, max(10.0 * c0, LITERATURE_DAMPING[1])
            if literature_bounds:
                lower, upper = LITERATURE_DAMPING
            params.append(Parameter(
                f"{name}.damping", name, "damping", None, None, lower, upper, c0,
                f"damping [N s/m]{' (literature bounds)' if literature_bounds else ''}",
            ))
        if not params:
            raise InputError(
                f"nothing to fit in model {model.name!r}: no element has table knots beyond its linear range "
                "(choose elements=, damping= or free_linear=True)"
            )
        self.parameters: tuple[Parameter, ...] = tuple(params)
        self.lower = np.array([p.lower for p in params])
        self.upper = np.array([p.upper for p in params])
        start = np.array([p.start for p in params])
        clipped = np.clip(start, self.lower, self.upper)
        for p, a, b in zip(params, start, clipped):
            if a != b:
                self.notes.append(
                    f"{p.name} started at {a:.6g}, outside its bounds [{p.lower:.6g}, {p.upper:.6g}]; "
                    f"the fit starts from {b:.6g}"
                )
        self.x0 = clipped
        self._index = {p.name: i for i, p in enumerate(params)}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def elements(self) -> tuple[str, ...]:
        """Elements whose table is fitted."""
        return tuple(t.element for t in self.tables)

    def spring_at(self, x: np.ndarray, element: str) -> TabulatedStiffness | TabulatedForce:
        """The element's table for parameter values ``x``."""
        table = next((t for t in self.tables if t.element == element), None)
        if table is None:
            raise InputError(f"element {element!r} is not fitted")
        get = lambda name, default: float(x[self._index[name]]) if name in self._index else default  # noqa: E731
        mu = get(f"{element}.linear_scale", 1.0)
        y = table.y0.copy()
        lo, hi, xs = table.lo, table.hi, table.x
        y[lo : hi + 1] = table.y0[lo : hi + 1] * mu
        if table.law == "stiffness":
            for j in range(hi + 1, xs.size):
                y[j] = y[j - 1] * get(f"{element}.k_ratio[{j}]", table.y0[j] / table.y0[j - 1])
            for j in range(lo - 1, -1, -1):
                y[j] = y[j + 1] * get(f"{element}.k_ratio[{j}]", table.y0[j] / table.y0[j + 1])
            return TabulatedStiffness(tuple(xs.tolist()), tuple(y.tolist()))
        s = table.slope * mu
        for j in range(hi + 1, xs.size):
            y[j] = y[j - 1] + get(f"{element}.slope[{j}]", 1.0) * s * (xs[j] - xs[j - 1])
        for j in range(lo - 1, -1, -1):
            y[j] = y[j + 1] - get(f"{element}.slope[{j}]", 1.0) * s * (xs[j + 1] - xs[j])
        return TabulatedForce(tuple(xs.tolist()), tuple(y.tolist()))

    def model_at(self, x: np.ndarray) -> Model:
        """The model with parameter values ``x`` (law types unchanged)."""
        x = np.asarray(x, dtype=float)
        model = self.model
        for t in self.tables:
            model = with_table(model, t.element, self.spring_at(x, t.element))
        for p, value in zip(self.parameters, x):
            if p.kind == "damping":
                el = model.element(p.element)
                law = dataclasses.replace(el.law, damping=float(value))  # type: ignore[call-arg]
                model = model.with_element(dataclasses.replace(el, law=law))
        return model

    def typical(self) -> np.ndarray:
        """Typical magnitude of each parameter (finite-difference steps)."""
        return np.array([max(abs(p.start), 100.0 if p.kind == "damping" else 0.1) for p in self.parameters])

    def roughness(self, x: np.ndarray) -> np.ndarray:
        """The roughness of the tables at ``x``: one row per pair of neighbouring knots
        beyond a linear range, on the same side of the same table (see ``smoothing`` in
        :func:`sbhm.calibration.fit`).

        For a stiffness table the row is the change of the growth rate of ``log k`` per
        linear-range length between the two segments, ``g_j = log(r_j) x_L / (x_j -
        x_inner)``, ``x_L`` the end of the linear range on that side: 0 where ``k``
        grows exponentially at one rate, e.g. on a straight line in ``log k``. For a
        force table it is the change of the segment slope ratio. Dimensionless."""
        x = np.asarray(x, dtype=float)
        rows: list[float] = []
        for a, b, ha, hb, law in self._rough_pairs():
            if law == "stiffness":
                rows.append(math.log(max(x[b], 1e-300)) / hb - math.log(max(x[a], 1e-300)) / ha)
            else:
                rows.append(float(x[b] - x[a]))
        return np.array(rows)

    def _rough_pairs(self) -> list[tuple[int, int, float, float, str]]:
        """(index a, index b, scaled segment a, scaled segment b, law) per roughness row."""
        pairs = []
        for t in self.tables:
            kind = "k_ratio" if t.law == "stiffness" else "slope"
            for side in (range(t.hi + 1, t.x.size), range(t.lo - 1, -1, -1)):
                chain = []
                for j in side:
                    name = f"{t.element}.{kind}[{j}]"
                    if name not in self._index:
                        continue
                    inner = j - 1 if j > t.hi else j + 1
                    end = abs(t.x[t.hi] if j > t.hi else t.x[t.lo]) or abs(t.x[j] - t.x[inner])
                    chain.append((self._index[name], abs(t.x[j] - t.x[inner]) / end))
                for (ia, ha), (ib, hb) in zip(chain, chain[1:]):
                    pairs.append((ia, ib, ha, hb, t.law))
        return pairs


def refine_table(model: Model, element: str, deflections: Sequence[float]) -> Model:
    """``model`` with ``element``'s table resampled on more knots (the unknowns of a fit
    are the knots beyond the linear range, so more knots where the data reach give the fit
    more freedom there).

    ``deflections`` [m] are added to the table's own knots (the linear range's knots are
    kept, and none may fall inside it); the new ordinates are the current table's values
    there, so the characteristic is unchanged until it is fitted."""
    spring = getattr(model.element(element).law, "spring", None)
    if not isinstance(spring, (TabulatedStiffness, TabulatedForce)):
        raise InputError(f"element {element!r} has no table to refine")
    lo, hi = linear_block(spring, element)
    x = np.asarray(spring.deflection, dtype=float)
    extra = np.asarray(list(deflections), dtype=float).ravel()
    if extra.size == 0 or not np.all(np.isfinite(extra)):
        raise InputError("refine_table: give finite deflections [m] for the new knots")
    inside = extra[(extra > x[lo]) & (extra < x[hi])]
    if inside.size:
        raise InputError(
            f"refine_table: {inside[0]:g} m lies inside the linear range [{x[lo]:g}, {x[hi]:g}] m of {element!r}, "
            "which stays fixed"
        )
    xs = np.union1d(x, extra)
    values = spring.stiffness if isinstance(spring, TabulatedStiffness) else spring.force_values
    ys = np.interp(xs, x, values, left=np.nan, right=np.nan).tolist()
    # beyond the ends: the current table's linear extrapolation
    for i, xi in enumerate(xs):
        if not math.isfinite(ys[i]):
            j = 0 if xi < x[0] else x.size - 2
            ys[i] = values[j] + (values[j + 1] - values[j]) * (xi - x[j]) / (x[j + 1] - x[j])
    return with_table(model, element, type(spring)(tuple(xs.tolist()), tuple(ys)))


# --------------------------------------------------------------------------- constraint checks


def linearity(spring: Any, lower: float, upper: float, points: int = 201) -> tuple[float, float]:
    """``(R, slope)``: correlation coefficient and slope [N/m] of the least-squares line
    through the force of ``spring`` on ``points`` deflections in ``[lower, upper]``."""
    d = np.linspace(lower, upper, points)
    f = np.array([spring.force(float(v)) for v in d])
    slope, _ = np.polyfit(d, f, 1)
    r = float(np.corrcoef(d, f)[0, 1])
    return r, float(slope)


def is_monotonic(spring: Any, lower: float, upper: float, points: int = 4001) -> bool:
    """Is the force of ``spring`` non-decreasing on ``[lower, upper]`` (dense sampling)?"""
    d = np.linspace(lower, upper, points)
    f = np.array([spring.force(float(v)) for v in d])
    scale = max(float(np.max(np.abs(f))), 1e-300)
    return bool(np.all(np.diff(f) >= -1e-12 * scale))


def check_constraints(model: Model, initial: Model, elements: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Per fitted element: law type kept, force non-decreasing over twice the table span
    (extrapolation included), and the linear range's correlation R and slope against the
    starting model's."""
    out: dict[str, dict[str, Any]] = {}
    for name in elements:
        new, old = model.element(name), initial.element(name)
        spring, spring0 = table_of(model, name), table_of(initial, name)
        lo, hi = linear_block(spring0, name)
        x = np.asarray(spring.deflection)
        span = x[-1] - x[0]
        x0 = np.asarray(spring0.deflection)  # the linear range of the start (the fit may add knots)
        a, b = float(x0[lo]), float(x0[hi])
        r, slope = linearity(spring, a, b)
        _, slope0 = linearity(spring0, a, b)
        out[name] = {
            "law": type(new.law).__name__,
            "law_kept": type(new.law) is type(old.law) and type(spring) is type(spring0),
            "monotonic": is_monotonic(spring, float(x[0] - span), float(x[-1] + span)),
            "linear_range_m": [a, b],
            "linear_R": r,
            "linear_slope_N_m": slope,
            "linear_slope_ratio": slope / slope0 if slope0 else math.nan,
        }
    return out


__all__ = [
    "LITERATURE_DAMPING",
    "LITERATURE_SOURCE",
    "LITERATURE_STIFFNESS",
    "MAX_FORCE_SLOPE",
    "Parameter",
    "Parametrisation",
    "Table",
    "TableUnknowns",
    "block_in",
    "check_constraints",
    "is_monotonic",
    "linear_block",
    "linearity",
    "refine_table",
    "table_of",
    "with_table",
]
