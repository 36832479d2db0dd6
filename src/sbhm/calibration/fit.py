"""Fit a model's tabulated characteristics to reference runs (the paper's calibration method).

The paper starts from the linear Boileau–Rakheja stiffnesses, makes them functions of
deflection, and chooses the tables so that the 1-D model's spinal forces match a full
dummy for several excitation velocities at once, keeping the small-deflection range
linear (R > 0.9998). :func:`fit` does that by weighted least squares.

Unknowns (:class:`Parametrisation`)
    For each element chosen for fitting, the ordinates of its table **beyond its linear
    range**. The linear range is the block of knots around ``delta = 0`` with equal
    stiffness (a stiffness table) or collinear points (a force table); it stays fixed, so
    the characteristic stays exactly linear there with its slope (R = 1), unless
    ``free_linear=True`` scales the whole block by one factor (still linear).

    *Stiffness tables* ``k(delta)`` (force ``k(delta)*delta``): the unknown at knot ``j``
    beyond the linear range is the ratio ``r_j = k_j / k_{j-1}`` to the knot nearer zero
    (mirrored on the tension side). Between knots the force is quadratic in ``delta``,
    so force increments >= 0 at the knots would not make it monotonic; it is monotonic on
    the whole segment exactly when ``r_j >= |x_j| / (2|x_j| - |x_{j-1}|)`` (dF/ddelta >= 0
    at both ends of the segment), and past the outermost knot (linear extrapolation of
    ``k``) exactly when that knot's ``r >= 1``. These are the lower bounds; the upper bound
    is ``max_ratio`` (default 10). Every fitted table is therefore non-decreasing in force
    everywhere, by construction.

    *Force tables* ``F(delta)``: the unknown is the slope of each segment beyond the linear
    range relative to the linear slope, bounded to ``[0, 100]``: non-decreasing.

    *Damping* of the elements named in ``damping=``: ``c`` [N s/m] in ``[0, 10 c0]``.

    ``literature_bounds=True`` applies the ranges the source paper quotes for optimising
    such models (Kazarian: lumbar 100–300 kN/m, thoracic 150–200 kN/m — the linear-range
    stiffness, so only with ``free_linear``; Mertens: damping 500–4 000 N s/m).

    The law type never changes: a contact (the SBHM buttock) stays a compression-only
    contact, a bilateral spring stays bilateral.

Residuals
    Every case is simulated once per evaluation with ``sbhm.simulate`` (the compiled
    kernel; ~3 ms for 0.15 s), sampled at the reference times (the output step is chosen
    so the samples fall on the reference grid when it is a multiple of the solver step;
    otherwise linear interpolation). For case ``c`` and channel ``k`` with ``N`` samples::

        r = sqrt(w_ck) * (sim - ref) / (scale_ck * sqrt(N))

    where ``scale_ck`` is the reference's range (max - min). The cost
    ``0.5 * sum(r**2) = 0.5 * sum_ck w_ck * NRMSE_ck**2``, so every case and channel
    counts by its normalised error whatever its amplitude or sampling.

Optimiser
    ``scipy.optimize.least_squares(method="trf")`` with the bounds above, ``x_scale`` the
    parameters' starting magnitudes (not ``"jac"``: a knot the data barely reach has a
    near-zero Jacobian column, which ``"jac"`` scaling turns into huge steps; measured
    on the docs example it took 128 iterations instead of 30), and a finite-difference
    Jacobian computed here: one run per parameter and case, a
    forward step of ``diff_step`` relative (backward at an upper bound). Starting point:
    the model's current tables. ``starts > 1`` adds starts perturbed multiplicatively
    (log-normal, sigma 0.3) by ``numpy.random.default_rng(seed)``, clipped into the
    bounds; the best is kept. Everything is deterministic.

Verdict
    ``Calibration.success`` is true only if the optimiser converged **and** every case and
    channel ends with NRMSE <= ``tolerance`` (default 0.10); otherwise ``message`` says
    which channel is off and by how much. A run that diverges during the search counts as
    a large residual, never as a crash.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import functools
import json
import math
import warnings as _warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from sbhm.calibration.reference import ReferenceCase, channel_kind
from sbhm.elements import TabulatedForce, TabulatedStiffness
from sbhm.errors import DivergenceError, InputError
from sbhm.model import Model
from sbhm.simulate import DEFAULT_DT, DEFAULT_SOLVER, METHODS, settle_seconds

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.calibration.iso18571 import Rating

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
#: residual value per sample (in NRMSE units) for a run that failed (diverged)
_PENALTY = 10.0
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


@dataclass(frozen=True)
class _Table:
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


def _in_line(spring, a: int, b: int, a0: int, b0: int) -> bool:  # type: ignore[no-untyped-def]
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
                lo, hi = linear_block(model.element(name).law.spring, name)
                if free_linear or lo > 0 or hi < len(model.element(name).law.spring.deflection) - 1:
                    chosen.append(name)
        else:
            chosen = list(dict.fromkeys(elements))
            for name in chosen:
                el = model.element(name)  # InputError for an unknown element
                if name not in tabulated:
                    raise InputError(
                        f"element {name!r} of model {model.name!r} has no table to fit ({type(el.law).__name__} with "
                        f"{type(getattr(el.law, 'spring', el.law)).__name__}); fit its damping with damping=[{name!r}]"
                    )
        for name in damping:
            el = model.element(name)
            if not hasattr(el.law, "damping"):
                raise InputError(f"element {name!r} has no damping to fit")
        self.tables: list[_Table] = []
        params: list[Parameter] = []
        for name in chosen:
            spring = model.element(name).law.spring
            lo, hi = linear_block(spring, name)
            x = np.asarray(spring.deflection, dtype=float)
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
            table = _Table(name, law, x, y, lo, hi, slope)
            self.tables.append(table)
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
            el = model.element(t.element)
            law = dataclasses.replace(el.law, spring=self.spring_at(x, t.element))
            model = model.with_element(dataclasses.replace(el, law=law))
        for p, value in zip(self.parameters, x):
            if p.kind == "damping":
                el = model.element(p.element)
                model = model.with_element(dataclasses.replace(el, law=dataclasses.replace(el.law, damping=float(value))))
        return model

    def typical(self) -> np.ndarray:
        """Typical magnitude of each parameter (finite-difference steps)."""
        return np.array([max(abs(p.start), 100.0 if p.kind == "damping" else 0.1) for p in self.parameters])


def refine_table(model: Model, element: str, deflections: Sequence[float]) -> Model:
    """``model`` with ``element``'s table resampled on more knots (the unknowns of a fit
    are the knots beyond the linear range, so more knots where the data reach give the fit
    more freedom there).

    ``deflections`` [m] are added to the table's own knots (the linear range's knots are
    kept, and none may fall inside it); the new ordinates are the current table's values
    there, so the characteristic is unchanged until it is fitted."""
    el = model.element(element)
    spring = getattr(el.law, "spring", None)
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
    law_spring = type(spring)(tuple(xs.tolist()), tuple(ys))
    return model.with_element(dataclasses.replace(el, law=dataclasses.replace(el.law, spring=law_spring)))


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
        spring, spring0 = new.law.spring, old.law.spring
        lo, hi = linear_block(spring0, name)
        x = np.asarray(spring.deflection)
        span = x[-1] - x[0]
        a, b = float(x[lo]), float(x[hi])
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


# --------------------------------------------------------------------------- simulation and scores


def channel_series(result: Any, channel: str) -> np.ndarray:
    """The history of ``channel`` (see :mod:`sbhm.calibration.reference`) in a Result."""
    kind = channel_kind(channel)
    if kind.target == "section":
        return result.section(kind.name)
    if kind.target == "element":
        if kind.field == "force":
            return result.element(kind.name)
        return result.deflection[:, result._index(result.element_names, kind.name, "element")]
    return result.node(kind.name, kind.field)


def check_channels(model: Model, case: ReferenceCase) -> None:
    """InputError if a channel of ``case`` names a section, element or node ``model`` lacks."""
    sections = [s.name for s in model.sections]
    elements = [e.name for e in model.elements]
    nodes = list(model.node_names)
    for ch in case.channels:
        kind = channel_kind(ch)
        have = {"section": sections, "element": elements, "node": nodes}[kind.target]
        if kind.name not in have:
            raise InputError(
                f"reference case {case.name!r}: channel {ch!r} names no {kind.target} of model {model.name!r} "
                f"({kind.target}s: {', '.join(have)})"
            )


@dataclass(frozen=True, eq=False)
class ChannelScore:
    """Goodness of fit of one channel of one case (SI units; ``unit`` names them).

    ``time``, ``reference`` and ``simulated`` are on the reference grid. The peak is the
    reference's extremum of largest magnitude; the simulated peak is the extremum of the
    same sign on the same grid. ``peak_error = simulated - reference`` and its relative
    form divides by ``|reference peak|``. ``nrmse = rms(sim - ref) / scale`` with
    ``scale`` the reference's range (max - min).
    """

    case: str
    channel: str
    unit: str
    time: np.ndarray = field(repr=False)
    reference: np.ndarray = field(repr=False)
    simulated: np.ndarray = field(repr=False)
    weight: float
    scale: float
    rmse: float
    nrmse: float
    peak_reference: float
    t_peak_reference: float
    peak_simulated: float
    t_peak_simulated: float

    @property
    def peak_error(self) -> float:
        return self.peak_simulated - self.peak_reference

    @property
    def peak_error_relative(self) -> float:
        return self.peak_error / abs(self.peak_reference) if self.peak_reference else math.inf

    @property
    def peak_time_error(self) -> float:
        return self.t_peak_simulated - self.t_peak_reference

    @functools.cached_property
    def rating(self) -> "Rating | None":
        """ISO/TS 18571 objective rating of the simulated against the reference curve, or
        ``None`` when the curve cannot be rated (see :attr:`rating_note`)."""
        from sbhm.calibration.iso18571 import rate

        try:
            return rate(self.reference, self.simulated, self.time)
        except InputError as exc:
            self.__dict__["rating_note"] = str(exc)
            return None

    @property
    def rating_note(self) -> str:
        """Why :attr:`rating` is ``None`` (empty when it is not)."""
        _ = self.rating
        return self.__dict__.get("rating_note", "")

    def to_dict(self) -> dict[str, Any]:
        """JSON form (no arrays)."""
        return {
            "case": self.case,
            "channel": self.channel,
            "unit": self.unit,
            "weight": self.weight,
            "scale": self.scale,
            "rmse": self.rmse,
            "nrmse": self.nrmse,
            "peak_reference": self.peak_reference,
            "t_peak_reference_s": self.t_peak_reference,
            "peak_simulated": self.peak_simulated,
            "t_peak_simulated_s": self.t_peak_simulated,
            "peak_error": self.peak_error,
            "peak_error_relative": self.peak_error_relative,
            "peak_time_error_s": self.peak_time_error,
            "iso18571": self.rating.to_dict() if self.rating is not None else {"not_rated": self.rating_note},
        }


def channel_scale(values: np.ndarray) -> float:
    """Range of the reference (max - min); its largest magnitude if constant; 1 if zero."""
    v = np.asarray(values)
    span = float(v.max() - v.min())
    if span > 0:
        return span
    top = float(np.max(np.abs(v)))
    return top if top > 0 else 1.0


def _score(case: str, channel: str, t: np.ndarray, ref: np.ndarray, sim: np.ndarray, weight: float, scale: float) -> ChannelScore:
    i = int(np.argmax(np.abs(ref)))
    sign = 1.0 if ref[i] >= 0 else -1.0
    k = int(np.argmax(sign * sim))
    rmse = float(np.sqrt(np.mean((sim - ref) ** 2)))
    return ChannelScore(
        case, channel, channel_kind(channel).si_unit, t, ref, sim, float(weight), float(scale), rmse, rmse / scale,
        float(ref[i]), float(t[i]), float(sim[k]), float(t[k]),
    )


class _Runner:
    """Simulates the cases for a model and samples the channels on the reference grids."""

    def __init__(self, cases: Sequence[ReferenceCase], solver: str, dt: float | None, settle: Any) -> None:
        if solver not in METHODS:
            raise InputError(f"solver must be one of {', '.join(METHODS)}, got {solver!r}")
        settle_seconds(settle)
        self.solver, self.settle = solver, settle
        self.step = None if solver == "adaptive" else (DEFAULT_DT[solver] if dt is None else float(dt))
        self.dt = dt
        self.plans = []
        for case in cases:
            t = case.time
            if self.step is None:
                out_dt = float(np.min(np.diff(t))) if t.size > 1 else case.duration
                duration = case.duration if case.duration > 0 else out_dt
                out_dt = min(out_dt, duration)
            else:
                n = t / self.step
                ints = np.round(n)
                if np.all(np.abs(n - ints) <= 1e-6 * np.maximum(1.0, np.abs(n))):
                    stride = int(np.gcd.reduce(ints.astype(np.int64))) or 1
                else:
                    stride = 1
                n_window = max(1, int(math.ceil(t[-1] / (stride * self.step) - 1e-9))) * stride
                duration = n_window * self.step
                out_dt = stride * self.step
            self.plans.append((case, duration, out_dt))
        self.runs = 0

    def run(self, model: Model) -> list[Any]:
        from sbhm.simulate import simulate

        results = []
        for case, duration, out_dt in self.plans:
            self.runs += 1
            results.append(simulate(
                model, case.excitation, duration=duration, solver=self.solver, dt=self.dt,  # type: ignore[arg-type]
                settle=self.settle, output_dt=out_dt,
            ))
        return results

    @staticmethod
    def sampled(result: Any, case: ReferenceCase, channel: str) -> np.ndarray:
        return np.interp(case.time, result.time, channel_series(result, channel))


def compare(
    model: Model,
    cases: Sequence[ReferenceCase] | ReferenceCase,
    *,
    channels: Sequence[str] | None = None,
    weights: Mapping[str, float] | None = None,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
) -> tuple[ChannelScore, ...]:
    """Scores of ``model`` against reference cases (peak error, NRMSE), without fitting.

    ``channels`` restricts the channels compared (every case must have them); ``weights``
    (by channel, or ``"case/channel"``) are only recorded. Solver settings as
    :func:`sbhm.simulate`.
    """
    case_list = _prepare_cases(model, cases, channels)
    runner = _Runner(case_list, solver, dt, settle)
    return _scores(runner, runner.run(model), case_list, weights)


def _prepare_cases(model: Model, cases: Any, channels: Sequence[str] | None) -> list[ReferenceCase]:
    if isinstance(cases, ReferenceCase):
        cases = [cases]
    case_list = list(cases)
    if not case_list:
        raise InputError("give at least one reference case")
    for c in case_list:
        if not isinstance(c, ReferenceCase):
            raise InputError(f"cases must be sbhm ReferenceCase objects (see load_reference), got {type(c).__name__}")
    names = [c.name for c in case_list]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise InputError(f"two reference cases are named {dup!r}; give them distinct names (name= in load_reference)")
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    if channels is not None:
        case_list = [c.select(list(channels)) for c in case_list]
    for c in case_list:
        check_channels(model, c)
    return case_list


def _weight(weights: Mapping[str, float] | None, case: str, channel: str) -> float:
    if not weights:
        return 1.0
    w = weights.get(f"{case}/{channel}", weights.get(channel, weights.get(case, 1.0)))
    w = float(w)
    if not (math.isfinite(w) and w >= 0):
        raise InputError(f"weight for {case}/{channel} must be a finite number >= 0, got {w!r}")
    return w


def _scores(runner: _Runner, results: list[Any], cases: list[ReferenceCase], weights: Mapping[str, float] | None) -> tuple[ChannelScore, ...]:
    out = []
    for case, res in zip(cases, results):
        for ch, ref in case.channels.items():
            sim = runner.sampled(res, case, ch)
            out.append(_score(case.name, ch, case.time, ref, sim, _weight(weights, case.name, ch), channel_scale(ref)))
    return tuple(out)


# --------------------------------------------------------------------------- the fit


@dataclass(frozen=True)
class FitProgress:
    """What the progress callback receives: ``stage`` is ``"start"`` (a start begins),
    ``"iteration"`` (a new accepted point, its Jacobian being computed) or ``"done"``."""

    stage: str
    start: int
    starts: int
    iteration: int
    runs: int
    cost: float
    best_cost: float


@dataclass(frozen=True, eq=False)
class Calibration:
    """Result of :func:`fit`.

    ``model`` is the fitted model; ``values`` the fitted parameter values (in the order
    of ``parameters``); ``scores`` / ``initial_scores`` the per case and channel goodness
    of fit of the fitted / starting model; ``cost`` = 0.5 sum w NRMSE²; ``cost_history``
    the cost at each accepted point of the best start; ``success`` and ``message`` the
    verdict (module docstring); ``warnings`` what the user should know (knots the data do
    not reach, parameters ending on a bound, runs that diverged); ``constraints`` the
    checks of :func:`check_constraints`; ``reach`` per fitted element the largest
    compression and tension deflection [m] over all cases (fitted model); ``knots`` per
    fitted element the table as fitted with, per knot, whether the data reach it.
    """

    model: Model
    initial_model: Model
    parameters: tuple[Parameter, ...]
    values: np.ndarray = field(repr=False)
    scores: tuple[ChannelScore, ...] = field(repr=False)
    initial_scores: tuple[ChannelScore, ...] = field(repr=False)
    cost: float = math.nan
    initial_cost: float = math.nan
    cost_history: tuple[float, ...] = ()
    start_costs: tuple[float, ...] = ()
    success: bool = False
    message: str = ""
    warnings: tuple[str, ...] = ()
    constraints: dict[str, dict[str, Any]] = field(default_factory=dict)
    reach: dict[str, tuple[float, float]] = field(default_factory=dict)
    knots: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    cases: tuple[ReferenceCase, ...] = field(default=(), repr=False)
    settings: dict[str, Any] = field(default_factory=dict)
    runs: int = 0

    def parameter_values(self) -> dict[str, float]:
        """Fitted value of each parameter by name."""
        return {p.name: float(v) for p, v in zip(self.parameters, self.values)}

    def score(self, case: str, channel: str, *, initial: bool = False) -> ChannelScore:
        """The score of one case and channel (fitted model, or the start with ``initial``)."""
        for s in self.initial_scores if initial else self.scores:
            if s.case == case and s.channel == channel:
                return s
        raise InputError(f"no score for case {case!r} channel {channel!r}")

    @property
    def worst_nrmse(self) -> float:
        return max(s.nrmse for s in self.scores)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no arrays): verdict, parameters, tables, scores, checks."""
        return {
            "success": self.success,
            "message": self.message,
            "warnings": list(self.warnings),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "cost_history": list(self.cost_history),
            "start_costs": list(self.start_costs),
            "runs": self.runs,
            "parameters": [
                {**p.to_dict(), "value": float(v)} for p, v in zip(self.parameters, self.values)
            ],
            "tables": self.knots,
            "reach_m": {k: {"compression": v[0], "tension": v[1]} for k, v in self.reach.items()},
            "constraints": self.constraints,
            "scores": [s.to_dict() for s in self.scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "settings": self.settings,
        }

    def provenance(self) -> dict[str, Any]:
        """The ``"provenance"`` object written by :meth:`save`."""
        from sbhm import __version__

        return {
            "tool": "sbhm.calibration.fit",
            "sbhm_version": __version__,
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "start_model": self.initial_model.name,
            "method": "weighted least squares, scipy.optimize.least_squares(method='trf'), bounded",
            "settings": self.settings,
            "cases": [c.describe() for c in self.cases],
            "parameters": [
                {**p.to_dict(), "value": float(v)} for p, v in zip(self.parameters, self.values)
            ],
            "success": self.success,
            "message": self.message,
            "warnings": list(self.warnings),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "scores": [s.to_dict() for s in self.scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "constraints": self.constraints,
            "reach_m": {k: {"compression": v[0], "tension": v[1]} for k, v in self.reach.items()},
        }

    def plot(self, linear_model: Model | None = None) -> Any:
        """Reference vs the starting and the fitted model (and ``linear_model``, e.g.
        ``sbhm.load_model("boileau-rakheja-1998", seat=True)``, if given), one panel per
        case and channel. Returns the matplotlib Figure."""
        curves: dict[str, Sequence[ChannelScore]] = {"start": self.initial_scores, "fitted": self.scores}
        if linear_model is not None:
            s = self.settings
            curves = {"linear": compare(linear_model, self.cases, solver=s["solver"], dt=s["dt"], settle=s["settle"]), **curves}
        return plot_scores(curves)

    def save(self, path: str | Path) -> Path:
        """Write the fitted model as self-contained JSON (``Model.to_dict()`` plus a
        ``"provenance"`` object); ``sbhm.load_model(path)`` reads the model back."""
        p = Path(path)
        data = self.model.to_dict()
        data["provenance"] = _jsonable(self.provenance())
        p.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
        return p


def plot_scores(curves: Mapping[str, Sequence[ChannelScore]]) -> Any:
    """One panel per case and channel: the reference (black) and each labelled model's
    simulated channel on the reference grid (``{"start": scores, "fitted": scores}``).
    Forces in kN, accelerations in m/s²; time in ms. Returns the matplotlib Figure."""
    from matplotlib.figure import Figure

    labels = list(curves)
    if not labels:
        raise InputError("plot_scores needs at least one labelled list of scores")
    first = list(curves[labels[0]])
    fig = Figure(figsize=(7.5, 2.3 * max(1, len(first))), layout="constrained")
    styles = {"linear": ":", "start": "--", "fitted": "-"}
    for i, ref in enumerate(first):
        ax = fig.add_subplot(len(first), 1, i + 1)
        div, unit = (1e3, "kN") if ref.unit == "N" else (1.0, ref.unit)
        ax.plot(ref.time * 1e3, ref.reference / div, color="k", lw=1.6, label="reference")
        for label in labels:
            match = next((s for s in curves[label] if s.case == ref.case and s.channel == ref.channel), None)
            if match is not None:
                ax.plot(match.time * 1e3, match.simulated / div, styles.get(label, "-"), lw=1.1,
                        label=f"{label} (NRMSE {match.nrmse:.3f})")
        ax.set_ylabel(f"{ref.channel} [{unit}]")
        ax.set_title(f"{ref.case}", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    fig.axes[-1].set_xlabel("time [ms]")
    return fig


def _jsonable(obj: Any) -> Any:
    """Replace non-finite floats by None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    return obj


def fit(
    model: Model,
    cases: Sequence[ReferenceCase] | ReferenceCase,
    *,
    elements: Sequence[str] | None = None,
    damping: Sequence[str] = (),
    channels: Sequence[str] | None = None,
    weights: Mapping[str, float] | None = None,
    free_linear: bool = False,
    literature_bounds: bool = False,
    max_ratio: float = 10.0,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
    starts: int = 1,
    seed: int = 0,
    tolerance: float = 0.10,
    max_evaluations: int | None = None,
    ftol: float = 1e-8,
    xtol: float = 1e-8,
    gtol: float = 1e-8,
    diff_step: float = 1e-4,
    progress: Callable[[FitProgress], None] | None = None,
    name: str | None = None,
) -> Calibration:
    """Fit the tables (and optionally damping) of ``model`` to reference cases.

    Parameters
    ----------
    model : Model
        Starting model (e.g. ``sbhm.load_model("sbhm")``); its tables are the start.
    cases : ReferenceCase or sequence
        Reference runs (:func:`~sbhm.calibration.load_reference`); all fitted at once.
    elements, damping, free_linear, literature_bounds, max_ratio
        The unknowns and their bounds: see :class:`Parametrisation`.
    channels : sequence of str, optional
        Channels to fit (every case must have them); default every channel of each case.
    weights : dict, optional
        Weight per channel (``{"lumbar": 1, "cervical": 0.5}``), per case name, or per
        ``"case/channel"``; default 1.
    solver, dt, settle
        As :func:`sbhm.simulate` (default: the adaptive solver, static start).
    starts, seed
        Number of starts (the first is the model's own tables) and the seed of the others.
    tolerance : float
        Largest NRMSE of any case and channel for ``success``.
    max_evaluations : int, optional
        Limit of residual evaluations per start (default ``100 * parameters``).
    ftol, xtol, gtol : float
        Convergence tolerances of ``least_squares``.
    diff_step : float
        Relative finite-difference step of the Jacobian.
    progress : callable, optional
        Called with a :class:`FitProgress` at each start, accepted point and the end.
    name : str, optional
        Name of the fitted model (default ``<model name>-calibrated``).

    Returns
    -------
    Calibration
        Never raises for a reference that cannot be matched: ``success`` is then false and
        ``message`` says why. Bad input (unknown channel or element, bad settings, a
        starting model that cannot run the cases) raises :class:`~sbhm.InputError`.
    """
    from scipy.optimize import least_squares

    case_list = _prepare_cases(model, cases, channels)
    par = Parametrisation(model, elements, damping, free_linear=free_linear,
                          literature_bounds=literature_bounds, max_ratio=max_ratio)
    for label, value in (("tolerance", tolerance), ("diff_step", diff_step), ("ftol", ftol), ("xtol", xtol), ("gtol", gtol)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{label} must be a finite number > 0, got {value!r}")
    if not (isinstance(starts, int) and starts >= 1):
        raise InputError(f"starts must be an integer >= 1, got {starts!r}")
    if max_evaluations is not None and not (isinstance(max_evaluations, int) and max_evaluations >= 1):
        raise InputError(f"max_evaluations must be an integer >= 1, got {max_evaluations!r}")
    runner = _Runner(case_list, solver, dt, settle)

    # channel bookkeeping: (case index, channel, ref values, factor sqrt(w)/(scale sqrt(N)))
    layout = []
    notes = list(par.notes)
    for ci, case in enumerate(case_list):
        for ch, ref in case.channels.items():
            w = _weight(weights, case.name, ch)
            scale = channel_scale(ref)
            if float(ref.max() - ref.min()) == 0.0:
                notes.append(f"case {case.name!r} channel {ch!r} is constant; its residuals are scaled by "
                             f"{scale:.6g} {channel_kind(ch).si_unit} instead of its range")
            layout.append((ci, ch, ref, math.sqrt(w) / (scale * math.sqrt(ref.size))))
    n_res = sum(ref.size for _, _, ref, _ in layout)

    failures = {"count": 0, "last": ""}

    def residuals_of(results: list[Any]) -> np.ndarray:
        parts = []
        for ci, ch, ref, factor in layout:
            sim = runner.sampled(results[ci], case_list[ci], ch)
            parts.append((sim - ref) * factor)
        return np.concatenate(parts)

    def penalty() -> np.ndarray:
        return np.concatenate([np.full(ref.size, _PENALTY * factor) for _, _, ref, factor in layout])

    cache: dict[bytes, np.ndarray] = {}

    def fun(x: np.ndarray) -> np.ndarray:
        key = np.asarray(x, dtype=float).tobytes()
        hit = cache.get(key)
        if hit is not None:
            return hit
        try:
            r = residuals_of(runner.run(par.model_at(x)))
            if not np.all(np.isfinite(r)):
                raise DivergenceError(math.nan, "the residuals")
        except (DivergenceError, InputError, FloatingPointError) as exc:
            failures["count"] += 1
            failures["last"] = str(exc)
            r = penalty()
        if len(cache) > 256:
            cache.clear()
        cache[key] = r
        return r

    # the start must run
    try:
        r_init = residuals_of(runner.run(par.model_at(par.x0)))
    except DivergenceError as exc:
        raise InputError(f"the starting model cannot run the reference cases: {exc}") from None
    initial_cost = 0.5 * float(r_init @ r_init)
    cache[np.asarray(par.x0, dtype=float).tobytes()] = r_init

    typical = par.typical()
    state = {"start": 0, "iteration": 0, "best": initial_cost, "history": []}

    def report(stage: str, cost: float) -> None:
        state["best"] = min(state["best"], cost)
        if progress is not None:
            progress(FitProgress(stage, state["start"], starts, state["iteration"], runner.runs, cost, state["best"]))

    def jac(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r0 = fun(x)
        cost = 0.5 * float(r0 @ r0)
        state["iteration"] += 1
        state["history"].append(cost)
        report("iteration", cost)
        J = np.empty((n_res, x.size))
        for j in range(x.size):
            h = diff_step * max(abs(x[j]), typical[j])
            if x[j] + h > par.upper[j]:
                h = -h
            xp = x.copy()
            xp[j] += h
            J[:, j] = (fun(xp) - r0) / (xp[j] - x[j])
        return J

    rng = np.random.default_rng(seed)
    starts_x = [par.x0]
    for _ in range(starts - 1):
        trial = par.x0 * np.exp(0.3 * rng.standard_normal(par.x0.size))
        starts_x.append(np.clip(trial, par.lower, par.upper))

    best = None
    start_costs = []
    for s, x_start in enumerate(starts_x, start=1):
        state["start"], state["iteration"], state["history"] = s, 0, []
        r_s = fun(x_start)
        report("start", 0.5 * float(r_s @ r_s))
        with _warnings.catch_warnings():
            _warnings.simplefilter("ignore", RuntimeWarning)
            sol = least_squares(
                fun, x_start, jac=jac, bounds=(par.lower, par.upper), method="trf", x_scale=typical,
                ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_evaluations or 100 * par.x0.size,
            )
        cost = 0.5 * float(fun(sol.x) @ fun(sol.x))
        start_costs.append(cost)
        if best is None or cost < best[1]:
            best = (sol, cost, tuple(state["history"]) + (cost,))
    assert best is not None
    sol, cost, history = best
    x_best = np.clip(np.asarray(sol.x, dtype=float), par.lower, par.upper)

    fitted = par.model_at(x_best)
    fitted = fitted.replace(
        name=name or f"{model.name}-calibrated",
        description=(model.description + " — " if model.description else "")
        + f"tables fitted to {len(case_list)} reference case(s) by sbhm.calibration",
        citation=model.citation,
    )
    try:
        initial_results = runner.run(model)
    except DivergenceError:  # a start outside the bounds that cannot run: score the clipped start instead
        initial_results = runner.run(par.model_at(par.x0))
    try:
        results = runner.run(fitted)
    except DivergenceError as exc:  # cannot happen for a point the optimiser accepted; report, never crash
        results = None
        failures["last"] = str(exc)
    initial_scores = _scores(runner, initial_results, case_list, weights)
    scores = _scores(runner, results, case_list, weights) if results is not None else initial_scores

    # reach of the data over each fitted element (fitted model), and the knots it constrains
    reach: dict[str, tuple[float, float]] = {}
    knots: dict[str, list[dict[str, Any]]] = {}
    warn = list(notes)
    for t in par.tables:
        if results is not None:
            idx = results[0].element_names.index(t.element)
            dmax = max(float(np.max(r.deflection[:, idx])) for r in results)
            dmin = min(float(np.min(r.deflection[:, idx])) for r in results)
        else:
            dmax = dmin = 0.0
        reach[t.element] = (max(dmax, 0.0), max(-dmin, 0.0))
        spring = fitted.element(t.element).law.spring
        ys = spring.stiffness if isinstance(spring, TabulatedStiffness) else spring.force_values
        rows = []
        for j, xj in enumerate(t.x):
            fixed = t.lo <= j <= t.hi and not free_linear
            reached = (xj <= dmax) if xj >= 0 else (xj >= dmin)
            row = {"deflection_m": float(xj), "force_N": float(spring.force(float(xj))), "fixed": fixed, "reached": bool(reached)}
            row["stiffness_N_m" if t.law == "stiffness" else "force_table_N"] = float(ys[j])
            rows.append(row)
            if not fixed and not (t.lo <= j <= t.hi):
                inner = t.x[j - 1] if j > t.hi else t.x[j + 1]
                touched = (dmax > inner) if xj > 0 else (dmin < inner)
                if not touched:
                    warn.append(
                        f"{t.element}: the knot at {xj * 1e3:.4g} mm is beyond the reach of every case "
                        f"(deflection {dmax * 1e3 if xj > 0 else dmin * 1e3:.4g} mm): the data do not constrain it "
                        "(its fitted value is arbitrary)"
                    )
        knots[t.element] = rows
    for p, v in zip(par.parameters, x_best):
        span = max(abs(p.upper - p.lower), 1e-12)
        for side, bound in (("lower", p.lower), ("upper", p.upper)):
            if abs(v - bound) <= 1e-6 * span and abs(p.start - bound) > 1e-6 * span:
                warn.append(f"{p.name} ({p.description}) ended on its {side} bound {bound:.6g}")
    if failures["count"]:
        warn.append(f"{failures['count']} trial point(s) could not be run and counted as large residuals "
                    f"(last: {failures['last']})")

    constraints = check_constraints(fitted, model, par.elements)
    worst = max(scores, key=lambda s: s.nrmse)
    if results is None:
        success, message = False, f"the fitted model cannot run the reference cases: {failures['last']}"
    elif sol.status <= 0:
        success = False
        message = (f"the optimiser stopped before converging ({sol.message}); worst NRMSE {worst.nrmse:.3g} "
                   f"in case {worst.case!r} channel {worst.channel!r}")
    elif worst.nrmse > tolerance:
        success = False
        message = (f"the model cannot match the reference: the best fit leaves NRMSE {worst.nrmse:.3g} "
                   f"(> tolerance {tolerance:g}) in case {worst.case!r} channel {worst.channel!r} "
                   f"(peak {worst.peak_simulated:.6g} vs {worst.peak_reference:.6g} {worst.unit})")
    else:
        success = True
        message = (f"converged ({sol.message}); worst NRMSE {worst.nrmse:.3g} in case {worst.case!r} "
                   f"channel {worst.channel!r}; cost {initial_cost:.4g} -> {cost:.4g}")
    report("done", cost)

    settings = {
        "solver": solver,
        "dt": runner.step,
        "settle": settle,
        "elements": list(par.elements),
        "damping": list(dict.fromkeys(damping)) if not isinstance(damping, str) else [d.strip() for d in damping.split(",") if d.strip()],
        "free_linear": bool(free_linear),
        "literature_bounds": bool(literature_bounds),
        "literature_source": LITERATURE_SOURCE if literature_bounds else None,
        "max_ratio": par.max_ratio,
        "weights": dict(weights or {}),
        "starts": starts,
        "seed": seed,
        "tolerance": tolerance,
        "diff_step": diff_step,
        "residual": "sqrt(w) (sim - ref) / (range(ref) sqrt(N)) on the reference grid; cost = 0.5 sum w NRMSE^2",
    }
    return Calibration(
        model=fitted,
        initial_model=model,
        parameters=par.parameters,
        values=x_best,
        scores=scores,
        initial_scores=initial_scores,
        cost=cost,
        initial_cost=initial_cost,
        cost_history=history,
        start_costs=tuple(start_costs),
        success=success,
        message=message,
        warnings=tuple(dict.fromkeys(warn)),
        constraints=constraints,
        reach=reach,
        knots=knots,
        cases=tuple(case_list),
        settings=settings,
        runs=runner.runs,
    )


__all__ = [
    "Calibration",
    "ChannelScore",
    "FitProgress",
    "LITERATURE_DAMPING",
    "LITERATURE_STIFFNESS",
    "Parameter",
    "Parametrisation",
    "channel_series",
    "check_channels",
    "check_constraints",
    "compare",
    "fit",
    "is_monotonic",
    "linear_block",
    "linearity",
    "plot_scores",
    "refine_table",
]
