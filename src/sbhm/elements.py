"""Element laws: springs, dampers, contacts, straps, and the registry of every law.

Sign convention (docs/physics.md §1): an element joins a ``lower`` node to an ``upper``
node; its deflection is ``delta = u_lower - u_upper`` [m] (shortening, compression
positive), its rate ``delta_dot`` [m/s], and its force [N] is compression positive:
it pushes the upper node up and the lower node down. The laws' equations are in
docs/physics.md §2.

**Each law is declared once**, by its class (here; the crush absorbers in
:mod:`sbhm.absorbers`, re-exported here): its parameters (``PARAMETERS``: name, unit,
bounds, the packed column it fills, its model-file default; :mod:`sbhm.declarations`),
its codes and model-file name, how it packs into the kernel's arrays (``pack``), its
tangent on packed arrays for linearisation and step bounds (``packed_tangent``), and which
of its numbers :func:`sbhm.model_variants` and studies may vary (every parameter with a
column, plus ``table_scale`` of a table). Packing, linearisation, variants and the command
line read these declarations. Every law also has a plain-Python ``force`` method: the
reference against which the compiled kernel (:mod:`sbhm.solvers.kernel`) is tested.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Union

import numpy as np

from sbhm.absorbers import Absorber, CrushAbsorber, TabulatedAbsorber
from sbhm.declarations import (
    DAMPING,
    Parameter,
    check_parameters,
    interpolate,
    read_table,
    table_segment,
    validate_table,
    write_table,
)
from sbhm.errors import InputError
from sbhm.solvers import layout as L

# --------------------------------------------------------------------------- springs


@dataclass(frozen=True)
class LinearSpring:
    """Linear spring, force ``k * x`` [N] with stiffness ``k`` [N/m] (may be 0)."""

    k: float

    CODE: ClassVar[int] = L.SPRING_LINEAR
    LAW: ClassVar[str] = "linear"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (Parameter("k", "stiffness k", "N/m", column=L.STIFFNESS),)

    def __post_init__(self) -> None:
        check_parameters(self)

    def force(self, x: float) -> float:
        return self.k * x

    def tangent(self, x: float) -> float:
        """Tangent stiffness dF/dx [N/m]."""
        return self.k

    def to_dict(self) -> dict[str, Any]:
        return {"law": self.LAW, "k": self.k}

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> "LinearSpring":
        return cls(*(p.read(data, path) for p in cls.PARAMETERS))

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        ei_row[L.SPRING] = self.CODE
        ep_row[L.STIFFNESS] = self.k

    @staticmethod
    def packed_tangent(x: np.ndarray, ep: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """dF/dx [N/m] at ``x`` (rows: runs; ``ep`` the element's columns per run)."""
        return ep[:, L.STIFFNESS]

    @staticmethod
    def max_tangent(ep: np.ndarray, xs: np.ndarray, ys: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The largest dF/dx [N/m] over arguments ``[lo, hi]`` [m] (rows: runs)."""
        return ep[:, L.STIFFNESS]

    def scaled(self, lam_l: float) -> "LinearSpring":
        """The spring of an occupant ``lam_l`` times as tall (docs/studies.md): k × λL."""
        return LinearSpring(self.k * lam_l)


class _Table:
    """What the two lookup-table springs share: a table ``(deflection [m], ordinate)``
    packed into the kernel's concatenated ``tx``/``ty``, variable by ``table_scale``."""

    deflection: tuple[float, ...]
    ORDINATE: ClassVar[str]
    ORDINATE_UNIT: ClassVar[str]
    ORDINATE_MINIMUM: ClassVar[float | None]
    CODE: ClassVar[int]
    LAW: ClassVar[str]
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = ()

    @property
    def ordinates(self) -> tuple[float, ...]:
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        return {"law": self.LAW, "deflection": list(self.deflection), self.ORDINATE: list(self.ordinates)}

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> Any:
        for key in ("deflection", cls.ORDINATE):
            if key not in data:
                raise InputError(f"{path}.{key} is missing: give the table's {key} values")
            if not isinstance(data[key], list):
                raise InputError(f"{path}.{key} must be a list of numbers, got {data[key]!r}")
        x, y = validate_table(path, data["deflection"], data[cls.ORDINATE], cls.ORDINATE, cls.ORDINATE_MINIMUM)
        return cls(x, y)  # type: ignore[call-arg]

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        ei_row[L.SPRING] = self.CODE
        ei_row[L.TABLE_OFFSET] = len(tx)
        ei_row[L.TABLE_LENGTH] = len(self.deflection)
        tx.extend(self.deflection)
        ty.extend(self.ordinates)

    def _validate(self, y_field: str) -> None:
        x, y = validate_table(f"{self.LAW} table", self.deflection, getattr(self, y_field), self.ORDINATE, self.ORDINATE_MINIMUM)
        object.__setattr__(self, "deflection", x)
        object.__setattr__(self, y_field, y)

    @classmethod
    def load(cls, path: str | Path) -> Any:
        """Read a table from CSV (two columns: deflection [m], ordinate) or JSON."""
        x, y = read_table(Path(path), cls.ORDINATE)
        return cls(x, y)  # type: ignore[call-arg]

    def save(self, path: str | Path) -> None:
        """Write the table as CSV or JSON (chosen by the file suffix)."""
        write_table(Path(path), self.deflection, self.ordinates, self.ORDINATE, self.ORDINATE_UNIT)


@dataclass(frozen=True)
class TabulatedForce(_Table):
    """Force–deflection lookup table ``(deflection [m], force [N])``.

    Linear interpolation between points, linear extrapolation beyond the ends.
    """

    deflection: tuple[float, ...]
    force_values: tuple[float, ...]

    CODE: ClassVar[int] = L.SPRING_FORCE_TABLE
    LAW: ClassVar[str] = "force_table"
    ORDINATE: ClassVar[str] = "force"
    ORDINATE_UNIT: ClassVar[str] = "N"
    ORDINATE_MINIMUM: ClassVar[float | None] = None

    def __post_init__(self) -> None:
        self._validate("force_values")

    @property
    def ordinates(self) -> tuple[float, ...]:
        return self.force_values

    def force(self, x: float) -> float:
        return interpolate(x, self.deflection, self.force_values)

    def tangent(self, x: float, h: float = 1e-9) -> float:
        return (self.force(x + h) - self.force(x - h)) / (2 * h)

    @staticmethod
    def packed_tangent(x: np.ndarray, ep: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """dF/dx [N/m]: the slope of the segment the kernel uses at ``x`` (``ys`` per run)."""
        j = table_segment(x, xs)
        rows = np.arange(x.shape[0])
        return (ys[rows, j + 1] - ys[rows, j]) / (xs[j + 1] - xs[j])

    @staticmethod
    def max_tangent(ep: np.ndarray, xs: np.ndarray, ys: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The largest dF/dx [N/m] over ``[lo, hi]`` [m]: the steepest segment slope there."""
        return _table_max_tangent(xs, ys, lo, hi, stiffness=False)

    def scaled(self, lam_l: float) -> "TabulatedForce":
        """Deflections × λL, forces × λL² (docs/studies.md)."""
        return TabulatedForce(tuple(v * lam_l for v in self.deflection), tuple(v * lam_l**2 for v in self.force_values))


@dataclass(frozen=True)
class TabulatedStiffness(_Table):
    """Stiffness–deflection lookup table ``(deflection [m], stiffness [N/m])``, stiffness
    ordinates >= 0.

    The force is ``k(x) * x`` with ``k`` interpolated linearly (linear extrapolation):
    the paper's Simulink blocks look up a stiffness from the deflection and multiply.
    """

    deflection: tuple[float, ...]
    stiffness: tuple[float, ...]

    CODE: ClassVar[int] = L.SPRING_STIFFNESS_TABLE
    LAW: ClassVar[str] = "stiffness_table"
    ORDINATE: ClassVar[str] = "stiffness"
    ORDINATE_UNIT: ClassVar[str] = "N/m"
    ORDINATE_MINIMUM: ClassVar[float | None] = 0.0

    def __post_init__(self) -> None:
        self._validate("stiffness")

    @property
    def ordinates(self) -> tuple[float, ...]:
        return self.stiffness

    def force(self, x: float) -> float:
        return interpolate(x, self.deflection, self.stiffness) * x

    def tangent(self, x: float, h: float = 1e-9) -> float:
        return (self.force(x + h) - self.force(x - h)) / (2 * h)

    @staticmethod
    def packed_tangent(x: np.ndarray, ep: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """d/dx [k(x) x] = k(x) + k'(x) x [N/m] on the kernel's segment at ``x``."""
        j = table_segment(x, xs)
        rows = np.arange(x.shape[0])
        y0 = ys[rows, j]
        slope = (ys[rows, j + 1] - y0) / (xs[j + 1] - xs[j])
        return y0 + slope * (x - xs[j]) + slope * x

    @staticmethod
    def max_tangent(ep: np.ndarray, xs: np.ndarray, ys: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The largest d/dx [k(x) x] [N/m] over ``[lo, hi]`` [m]."""
        return _table_max_tangent(xs, ys, lo, hi, stiffness=True)

    def scaled(self, lam_l: float) -> "TabulatedStiffness":
        """Deflections × λL, stiffnesses × λL (docs/studies.md)."""
        return TabulatedStiffness(tuple(v * lam_l for v in self.deflection), tuple(v * lam_l for v in self.stiffness))


def _table_max_tangent(xs: np.ndarray, ys: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, stiffness: bool) -> np.ndarray:
    """Largest dF/dx [N/m] of a table spring over ``[lo, hi]`` [m] (rows: runs).

    On segment ``j`` (the end segments extended to infinity, as the lookup extrapolates)
    the tangent is the slope ``s_j`` of a force table, or ``k + k' x = y_j - s_j x_j +
    2 s_j x`` of a stiffness table (``F = k(x) x``): constant or linear, so its largest
    value on the part of ``[lo, hi]`` inside the segment is at one of that part's ends."""
    s = (ys[:, 1:] - ys[:, :-1]) / (xs[1:] - xs[:-1])  # (runs, segments)
    seg_lo = np.concatenate([[-np.inf], xs[1:-1]])
    seg_hi = np.concatenate([xs[1:-1], [np.inf]])
    a = np.maximum(lo[:, None], seg_lo)
    b = np.minimum(hi[:, None], seg_hi)
    if stiffness:
        base = ys[:, :-1] - s * xs[:-1]
        tangent = np.where(s > 0, base + 2.0 * s * b, base + 2.0 * s * a)
    else:
        tangent = s
    return np.where(a <= b, tangent, -np.inf).max(axis=1)  # type: ignore[no-any-return]


SpringLaw = Union[LinearSpring, TabulatedForce, TabulatedStiffness]
#: every spring law, by its model-file name (:func:`register_spring_law` adds one)
SPRING_LAWS: dict[str, type] = {cls.LAW: cls for cls in (LinearSpring, TabulatedForce, TabulatedStiffness)}
#: every spring law by its kernel code
SPRING_BY_CODE: dict[int, type] = {cls.CODE: cls for cls in SPRING_LAWS.values()}  # type: ignore[attr-defined]
#: what a spring law declares (besides ``CODE``, ``LAW`` and ``PARAMETERS``)
SPRING_LAW_METHODS = ("force", "tangent", "to_dict", "from_dict", "pack", "packed_tangent", "max_tangent", "scaled")


#: the compiled force of every registered spring law, by its code (see register_spring_law)
SPRING_CALLBACKS: dict[int, Any] = {}


def register_spring_law(cls: type) -> type:
    """Add a spring law, declared once by its class, to every part of the package: model
    files (``LAW``), packing, the compiled kernel, linearisation, step bounds, variants and
    studies (``PARAMETERS`` with their ``column``: ``L.STIFFNESS`` or ``L.EXTRA``,
    ``L.EXTRA + 1``), occupant scaling (``scaled``) and ``sbhm models``.

    The compiled kernel writes out the built-in laws; a registered one also declares
    ``packed_force(x, ep_row)``, its force [N] at argument ``x`` [m] from the element's
    packed numbers, in code numba compiles (plain arithmetic on floats and the row). It is
    compiled here into a C-callable function that the kernel calls for every evaluation
    of the law (about as fast as a law written out there). Returns ``cls`` (usable as a
    class decorator). docs/architecture.md: how to add an element law."""
    from numba import carray, cfunc, njit, types

    missing = [m for m in (*SPRING_LAW_METHODS, "packed_force") if not callable(getattr(cls, m, None))]
    for attribute in ("CODE", "LAW", "PARAMETERS"):
        if not hasattr(cls, attribute):
            missing.append(attribute)
    if missing:
        raise InputError(f"spring law {cls.__name__} must declare {', '.join(missing)}")
    if cls.LAW in SPRING_LAWS or cls.CODE in SPRING_BY_CODE or cls.CODE in L.COMPILED_SPRINGS:  # type: ignore[attr-defined]
        raise InputError(f"spring law {cls.__name__}: law name {cls.LAW!r} or code {cls.CODE} is taken")  # type: ignore[attr-defined]
    columns = {p.column for p in cls.PARAMETERS}  # type: ignore[attr-defined]
    if not columns <= {None, L.STIFFNESS, L.EXTRA, L.EXTRA + 1}:
        raise InputError(f"spring law {cls.__name__}: its parameters may pack into STIFFNESS, EXTRA and EXTRA + 1 only")
    force = njit(cls.packed_force)  # type: ignore[attr-defined]

    @cfunc(types.float64(types.float64, types.CPointer(types.float64)))  # type: ignore[misc]
    def compiled(x, row):  # type: ignore[no-untyped-def]
        return force(x, carray(row, L.EP_WIDTH))

    SPRING_LAWS[cls.LAW] = cls  # type: ignore[attr-defined]
    SPRING_BY_CODE[cls.CODE] = cls  # type: ignore[attr-defined]
    SPRING_CALLBACKS[cls.CODE] = compiled  # type: ignore[attr-defined]
    return cls


def callback_address(code: int) -> int:
    """Address (in this process) of the compiled force of the registered spring law ``code``
    (0 for the laws the kernel writes out)."""
    compiled = SPRING_CALLBACKS.get(int(code))
    return 0 if compiled is None else int(compiled.address)


def spring_from_dict(data: Any, path: str = "spring") -> SpringLaw:
    """Inverse of ``to_dict`` for spring laws; ``path`` names the object in errors."""
    if not isinstance(data, dict):
        raise InputError(f"{path} must be an object with a 'law' field, got {data!r}")
    law = data.get("law")
    if law not in SPRING_LAWS:
        raise InputError(f"{path}.law: unknown spring law {law!r}; expected {', '.join(SPRING_LAWS)}")
    cls = SPRING_LAWS[law]
    allowed = {"law"} | {p.name for p in cls.PARAMETERS}  # type: ignore[attr-defined]
    if issubclass(cls, _Table):
        allowed |= {"deflection", cls.ORDINATE}
    extra = sorted(set(data) - allowed)
    if extra:
        raise InputError(f"{path}.{extra[0]}: unknown field of a {law} spring; it has {', '.join(sorted(allowed))}")
    return cls.from_dict(data, path)  # type: ignore[no-any-return, attr-defined]


# --------------------------------------------------------------------------- element laws

def _check_unilateral_table(spring: SpringLaw, what: str) -> None:
    if isinstance(spring, TabulatedForce):
        falls = np.flatnonzero(np.diff(spring.force_values) < 0)
        if falls.size:
            j = int(falls[0]) + 1
            raise InputError(
                f"{what} spring.force[{j}] must not fall below force[{j - 1}]: a {what}'s force table must be "
                f"non-decreasing, got {spring.force_values[j]:g} N after {spring.force_values[j - 1]:g} N"
            )



class _SpringLaw:
    """What the three laws built on a spring law share: packing the spring, the tangent
    of the spring at the law's argument, the model-file form. A unilateral law (contact,
    strap) with a force table needs the force non-decreasing in its argument: it must
    push (pull) harder the further it is closed."""

    spring: SpringLaw
    damping: float
    KIND: ClassVar[int]
    TYPE: ClassVar[str]
    PARAMETERS: ClassVar[tuple[Parameter, ...]]
    HAS_SPRING: ClassVar[bool] = True

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.TYPE, "spring": self.spring.to_dict(), **{p.name: getattr(self, p.name) for p in self.PARAMETERS}}

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> Any:
        if "spring" not in data:
            raise InputError(f"{path}.spring is missing: give the spring law of this {cls.TYPE}")
        spring = spring_from_dict(data["spring"], f"{path}.spring")
        return cls(spring, *(p.read(data, path) for p in cls.PARAMETERS))  # type: ignore[call-arg]

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        ei_row[L.KIND] = self.KIND
        for p in self.PARAMETERS:
            if p.column is not None:
                ep_row[p.column] = getattr(self, p.name)
        self.spring.pack(ei_row, ep_row, tx, ty)

    @classmethod
    def argument(cls, d: np.ndarray, ep: np.ndarray) -> np.ndarray:
        """The spring's argument [m] at deflection ``d`` (rows: runs)."""
        return d

    @classmethod
    def packed_tangent(
        cls, d: np.ndarray, ep: np.ndarray, spring: type, xs: np.ndarray, ys: np.ndarray, *, closed: bool, probe: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Tangent stiffness [N/m] and damping [N s/m] at deflection ``d`` (rows: runs).

        A unilateral law counts as closed with ``closed`` (its spring's tangent at the
        current penetration, at least 0); otherwise an open one drops out. ``probe``
        shifts the argument at which the spring's tangent is taken."""
        x = cls.argument(d, ep)
        c = ep[:, L.DAMPING]
        if cls.KIND == L.KIND_SPRING_DAMPER:
            return spring.packed_tangent(x + probe, ep, xs, ys), c  # type: ignore[attr-defined]
        on = np.full(x.shape, True) if closed else x > 0
        k = np.where(on, spring.packed_tangent(np.maximum(x, 0.0) + probe, ep, xs, ys), 0.0)  # type: ignore[attr-defined]
        return k, np.where(on, c, 0.0)


@dataclass(frozen=True)
class SpringDamper(_SpringLaw):
    """Bilateral spring and linear damper in parallel: ``spring(delta) + c * delta_dot``.

    A pure linear damper is ``SpringDamper(LinearSpring(0.0), c)``.
    """

    spring: SpringLaw
    damping: float = 0.0

    KIND: ClassVar[int] = L.KIND_SPRING_DAMPER
    TYPE: ClassVar[str] = "spring_damper"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (DAMPING,)

    def __post_init__(self) -> None:
        check_parameters(self)

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        return self.spring.force(delta) + self.damping * rate


@dataclass(frozen=True)
class Contact(_SpringLaw):
    """Compression-only contact with gap ``gap`` [m].

    ``F = max(0, spring(delta - gap) + c * delta_dot)`` while ``delta > gap``, else 0:
    an open contact transmits no damping force and never pulls. ``gap`` is measured in
    deflection from the unstressed configuration; a negative gap is an interference.
    """

    spring: SpringLaw
    damping: float = 0.0
    gap: float = 0.0

    KIND: ClassVar[int] = L.KIND_CONTACT
    TYPE: ClassVar[str] = "contact"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (
        DAMPING,
        Parameter("gap", "gap", "m", minimum=None, column=L.OFFSET),
    )

    def __post_init__(self) -> None:
        check_parameters(self)
        _check_unilateral_table(self.spring, "contact")

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        if delta <= self.gap:
            return 0.0
        return max(0.0, self.spring.force(delta - self.gap) + self.damping * rate)

    @classmethod
    def argument(cls, d: np.ndarray, ep: np.ndarray) -> np.ndarray:
        return d - ep[:, L.OFFSET]


@dataclass(frozen=True)
class Strap(_SpringLaw):
    """Tension-only strap (e.g. a lap belt) with slack ``slack`` [m].

    Extension is ``-delta``. ``F = min(0, -spring(-delta - slack) + c * delta_dot)``
    while ``-delta > slack``, else 0: a slack strap never pushes and has no damping.
    """

    spring: SpringLaw
    damping: float = 0.0
    slack: float = 0.0

    KIND: ClassVar[int] = L.KIND_STRAP
    TYPE: ClassVar[str] = "strap"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (
        DAMPING,
        Parameter("slack", "slack", "m", minimum=None, column=L.OFFSET),
    )

    def __post_init__(self) -> None:
        check_parameters(self)
        _check_unilateral_table(self.spring, "strap")

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        if -delta <= self.slack:
            return 0.0
        return min(0.0, -self.spring.force(-delta - self.slack) + self.damping * rate)

    @classmethod
    def argument(cls, d: np.ndarray, ep: np.ndarray) -> np.ndarray:
        return -d - ep[:, L.OFFSET]


ElementLaw = Union[SpringDamper, Contact, Strap, CrushAbsorber, TabulatedAbsorber]
#: every element law, by its model-file name
ELEMENT_LAWS: dict[str, type] = {cls.TYPE: cls for cls in (SpringDamper, Contact, Strap, CrushAbsorber, TabulatedAbsorber)}
#: the element laws by kernel code (the absorbers share one: their tangents are the same,
#: elastic, and the crush profile code in ``ei[:, SPRING]`` tells them apart), and the
#: absorbers by their crush profile code
LAW_BY_KIND: dict[int, type] = {cls.KIND: cls for cls in (SpringDamper, Contact, Strap, Absorber)}  # type: ignore[attr-defined]
ABSORBER_BY_CODE: dict[int, type] = {cls.CRUSH: cls for cls in (CrushAbsorber, TabulatedAbsorber)}


def describe_law(law: ElementLaw) -> tuple[str, list[tuple[str, str, Any]]]:
    """``(law name, [(label, unit, value), ...])`` of a law and its spring, from the
    declarations (what ``sbhm models`` prints)."""
    rows: list[tuple[str, str, Any]] = []
    name = law.TYPE
    spring = getattr(law, "spring", None)
    if spring is not None:
        name = f"{law.TYPE} / {spring.LAW}"
        rows += [(p.label, p.unit, getattr(spring, p.name)) for p in spring.PARAMETERS]
        if isinstance(spring, _Table):
            rows += [("deflection", "m", list(spring.deflection)), (spring.ORDINATE, spring.ORDINATE_UNIT, list(spring.ordinates))]
    rows += [(p.label, p.unit, getattr(law, p.name)) for p in law.PARAMETERS]
    for table, label, unit in getattr(law, "TABLES", ()):
        rows.append((label, unit, list(getattr(law, table))))
    return name, rows


def law_from_dict(data: dict[str, Any], path: str = "law") -> ElementLaw:
    """Inverse of ``to_dict`` for element laws; ``path`` names the object in errors."""
    kind = data.get("type")
    if kind not in ELEMENT_LAWS:
        raise InputError(f"{path}.type: unknown element type {kind!r}; expected {', '.join(ELEMENT_LAWS)}")
    return ELEMENT_LAWS[kind].from_dict(data, path)  # type: ignore[no-any-return, attr-defined]


@dataclass(frozen=True)
class Element:
    """A law between two nodes.

    Parameters
    ----------
    name : str
        Unique element name.
    lower, upper : str
        Node names; deflection is ``u_lower - u_upper`` (compression positive).
    law : ElementLaw
        Force law.
    after_settle : bool
        If true the element only acts from window time ``t = 0`` on, and is left out
        of the static equilibrium and of gravity settling. Attachments placed relative
        to the seated equilibrium (the cab roof at a measured headroom, a lap belt
        snug at the seated position) use it. Model-file default: false.
    """

    name: str
    lower: str
    upper: str
    law: ElementLaw = field(repr=True)
    after_settle: bool = False

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        """Element force [N], compression positive (plain-Python reference)."""
        return self.law.force(delta, rate, state)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "lower": self.lower, "upper": self.upper}
        out.update(self.law.to_dict())
        if self.after_settle:
            out["after_settle"] = True
        return out

    @classmethod
    def from_dict(cls, data: Any, path: str = "element") -> "Element":
        """Inverse of :meth:`to_dict`; ``path`` (e.g. ``elements[2]``) names it in errors,
        its law's fields as ``elements[2].law.<field>``."""
        if not isinstance(data, dict):
            raise InputError(f"{path} must be an object with name, lower, upper and type, got {data!r}")
        for key in ("name", "lower", "upper"):
            if not isinstance(data.get(key), str):
                raise InputError(f"{path}.{key} must be a name (a string), got {data.get(key)!r}")
        after_settle = data.get("after_settle", False)
        if not isinstance(after_settle, bool):
            raise InputError(f"{path}.after_settle must be true or false, got {after_settle!r}")
        law = law_from_dict(data, f"{path}.law")
        return cls(data["name"], data["lower"], data["upper"], law, after_settle)
