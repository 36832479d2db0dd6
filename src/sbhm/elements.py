"""Element laws: springs, dampers, contacts, straps and crush absorbers.

Sign convention (docs/physics.md §1): an element joins a ``lower`` node to an ``upper``
node; its deflection is ``delta = u_lower - u_upper`` [m] (shortening, compression
positive), its rate ``delta_dot`` [m/s], and its force [N] is compression positive:
it pushes the upper node up and the lower node down.

Every law here has a plain-Python ``force`` method. It is the reference against which
the compiled kernel (:mod:`sbhm.solvers.kernel`) is tested; the kernel never calls it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import numpy as np

from sbhm._checks import finite
from sbhm.errors import InputError


def _table(name: str, x: Any, y: Any, y_name: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Validate a lookup table: finite, at least 2 points, strictly increasing abscissa."""
    try:
        xa = np.asarray(x, dtype=float).ravel()
        ya = np.asarray(y, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"{name}: table values must be numbers") from None
    if xa.size != ya.size:
        raise InputError(f"{name}: deflection has {xa.size} points but {y_name} has {ya.size}")
    if xa.size < 2:
        raise InputError(f"{name}: a table needs at least 2 points, got {xa.size}")
    if not (np.all(np.isfinite(xa)) and np.all(np.isfinite(ya))):
        raise InputError(f"{name}: table values must be finite")
    if np.any(np.diff(xa) <= 0):
        raise InputError(f"{name}: deflection values must be strictly increasing")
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


# --------------------------------------------------------------------------- springs


@dataclass(frozen=True)
class LinearSpring:
    """Linear spring, force ``k * x`` [N] with stiffness ``k`` [N/m] (may be 0)."""

    k: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", finite("spring stiffness k [N/m]", self.k, minimum=0.0))

    def force(self, x: float) -> float:
        return self.k * x

    def tangent(self, x: float) -> float:
        """Tangent stiffness dF/dx [N/m]."""
        return self.k

    def to_dict(self) -> dict[str, Any]:
        return {"law": "linear", "k": self.k}


@dataclass(frozen=True)
class TabulatedForce:
    """Force–deflection lookup table ``(deflection [m], force [N])``.

    Linear interpolation between points, linear extrapolation beyond the ends.
    """

    deflection: tuple[float, ...]
    force_values: tuple[float, ...]

    def __post_init__(self) -> None:
        x, y = _table("force-deflection table", self.deflection, self.force_values, "force")
        object.__setattr__(self, "deflection", x)
        object.__setattr__(self, "force_values", y)

    def force(self, x: float) -> float:
        return interpolate(x, self.deflection, self.force_values)

    def tangent(self, x: float, h: float = 1e-9) -> float:
        return (self.force(x + h) - self.force(x - h)) / (2 * h)

    def to_dict(self) -> dict[str, Any]:
        return {"law": "force_table", "deflection": list(self.deflection), "force": list(self.force_values)}

    @classmethod
    def load(cls, path: str | Path) -> "TabulatedForce":
        """Read a table from CSV (two columns: deflection m, force N) or JSON."""
        x, y = _read_table(Path(path), "force")
        return cls(x, y)

    def save(self, path: str | Path) -> None:
        """Write the table as CSV or JSON (chosen by the file suffix)."""
        _write_table(Path(path), self.deflection, self.force_values, "force", "N")


@dataclass(frozen=True)
class TabulatedStiffness:
    """Stiffness–deflection lookup table ``(deflection [m], stiffness [N/m])``.

    The force is ``k(x) * x`` with ``k`` interpolated linearly (linear extrapolation):
    the paper's Simulink blocks look up a stiffness from the deflection and multiply.
    """

    deflection: tuple[float, ...]
    stiffness: tuple[float, ...]

    def __post_init__(self) -> None:
        x, y = _table("stiffness-deflection table", self.deflection, self.stiffness, "stiffness")
        object.__setattr__(self, "deflection", x)
        object.__setattr__(self, "stiffness", y)

    def force(self, x: float) -> float:
        return interpolate(x, self.deflection, self.stiffness) * x

    def tangent(self, x: float, h: float = 1e-9) -> float:
        return (self.force(x + h) - self.force(x - h)) / (2 * h)

    def to_dict(self) -> dict[str, Any]:
        return {"law": "stiffness_table", "deflection": list(self.deflection), "stiffness": list(self.stiffness)}

    @classmethod
    def load(cls, path: str | Path) -> "TabulatedStiffness":
        """Read a table from CSV (two columns: deflection m, stiffness N/m) or JSON."""
        x, y = _read_table(Path(path), "stiffness")
        return cls(x, y)

    def save(self, path: str | Path) -> None:
        """Write the table as CSV or JSON (chosen by the file suffix)."""
        _write_table(Path(path), self.deflection, self.stiffness, "stiffness", "N/m")


SpringLaw = Union[LinearSpring, TabulatedForce, TabulatedStiffness]


def _read_table(path: Path, y_name: str) -> tuple[list[float], list[float]]:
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


def _write_table(path: Path, x: tuple[float, ...], y: tuple[float, ...], y_name: str, unit: str) -> None:
    if path.suffix.lower() == ".json":
        path.write_text(json.dumps({"deflection": list(x), y_name: list(y)}, indent=2) + "\n")
        return
    lines = [f"deflection_m,{y_name}_{unit.replace('/', '_per_')}"]
    lines += [f"{a!r},{b!r}" for a, b in zip(x, y)]
    path.write_text("\n".join(lines) + "\n")


def spring_from_dict(data: dict[str, Any]) -> SpringLaw:
    """Inverse of ``to_dict`` for spring laws."""
    law = data.get("law")
    if law == "linear":
        return LinearSpring(data["k"])
    if law == "force_table":
        return TabulatedForce(tuple(data["deflection"]), tuple(data["force"]))
    if law == "stiffness_table":
        return TabulatedStiffness(tuple(data["deflection"]), tuple(data["stiffness"]))
    raise InputError(f"unknown spring law {law!r}; expected linear, force_table or stiffness_table")


# --------------------------------------------------------------------------- element laws


@dataclass(frozen=True)
class SpringDamper:
    """Bilateral spring and linear damper in parallel: ``spring(delta) + c * delta_dot``.

    A pure linear damper is ``SpringDamper(LinearSpring(0.0), c)``.
    """

    spring: SpringLaw
    damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", finite("damping c [N s/m]", self.damping, minimum=0.0))

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        return self.spring.force(delta) + self.damping * rate

    def to_dict(self) -> dict[str, Any]:
        return {"type": "spring_damper", "spring": self.spring.to_dict(), "damping": self.damping}


@dataclass(frozen=True)
class Contact:
    """Compression-only contact with gap ``gap`` [m].

    ``F = max(0, spring(delta - gap) + c * delta_dot)`` while ``delta > gap``, else 0:
    an open contact transmits no damping force and never pulls. ``gap`` is measured in
    deflection from the unstressed configuration; a negative gap is an interference.
    """

    spring: SpringLaw
    damping: float = 0.0
    gap: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", finite("contact damping c [N s/m]", self.damping, minimum=0.0))
        object.__setattr__(self, "gap", finite("contact gap [m]", self.gap))

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        if delta <= self.gap:
            return 0.0
        return max(0.0, self.spring.force(delta - self.gap) + self.damping * rate)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "contact", "spring": self.spring.to_dict(), "damping": self.damping, "gap": self.gap}


@dataclass(frozen=True)
class Strap:
    """Tension-only strap (e.g. a lap belt) with slack ``slack`` [m].

    Extension is ``-delta``. ``F = min(0, -spring(-delta - slack) + c * delta_dot)``
    while ``-delta > slack``, else 0: a slack strap never pushes and has no damping.
    """

    spring: SpringLaw
    damping: float = 0.0
    slack: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", finite("strap damping c [N s/m]", self.damping, minimum=0.0))
        object.__setattr__(self, "slack", finite("strap slack [m]", self.slack))

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        if -delta <= self.slack:
            return 0.0
        return min(0.0, -self.spring.force(-delta - self.slack) + self.damping * rate)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "strap", "spring": self.spring.to_dict(), "damping": self.damping, "slack": self.slack}


@dataclass(frozen=True)
class CrushAbsorber:
    """Energy-absorbing element with permanent set (state ``p`` [m], starts at 0).

    Elastic with ``stiffness`` [N/m] about the set ``p`` (in tension too: it stays
    attached); in compression, once the elastic force reaches ``crush_force`` [N] it
    crushes at that constant force and the set grows (absorbing ``crush_force * dp``
    [J]); it unloads elastically from the set; once the set reaches ``stroke`` [m] it
    bottoms and further compression stiffens with ``bottoming_stiffness`` [N/m].
    A linear ``damping`` [N s/m] acts in parallel; it defaults to 0 (none), and then a
    seat on the absorber rings undamped on its elastic stiffness once the body has lifted
    off (explicit Euler amplifies such a mode at every step and is refused on it). Give a
    realistic value: the project's examples use 2 000 N s/m, the project's own value (that
    of the default seat mount, damping ratio 0.29 for 12 kg on 1.0e6 N/m).
    """

    stiffness: float
    crush_force: float
    stroke: float
    bottoming_stiffness: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", finite("absorber stiffness [N/m]", self.stiffness, minimum=0.0, strict=True))
        object.__setattr__(self, "crush_force", finite("absorber crush_force [N]", self.crush_force, minimum=0.0, strict=True))
        object.__setattr__(self, "stroke", finite("absorber stroke [m]", self.stroke, minimum=0.0))
        object.__setattr__(
            self, "bottoming_stiffness", finite("absorber bottoming_stiffness [N/m]", self.bottoming_stiffness, minimum=0.0)
        )
        object.__setattr__(self, "damping", finite("absorber damping c [N s/m]", self.damping, minimum=0.0))

    def trial_set(self, delta: float, state: float) -> float:
        """Set [m] after the return map at deflection ``delta`` (may exceed ``stroke``)."""
        return max(state, delta - self.crush_force / self.stiffness)

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        p = self.trial_set(delta, state)
        if p <= self.stroke:
            spring = self.stiffness * (delta - p)
        else:
            spring = self.crush_force + self.bottoming_stiffness * (p - self.stroke)
        return spring + self.damping * rate

    def update_state(self, delta: float, state: float) -> float:
        """Permanent set [m] after a step that ends at deflection ``delta``."""
        return min(self.trial_set(delta, state), self.stroke)

    def to_dict(self) -> dict[str, Any]:
        return {
            "type": "crush_absorber",
            "stiffness": self.stiffness,
            "crush_force": self.crush_force,
            "stroke": self.stroke,
            "bottoming_stiffness": self.bottoming_stiffness,
            "damping": self.damping,
        }


ElementLaw = Union[SpringDamper, Contact, Strap, CrushAbsorber]


def law_from_dict(data: dict[str, Any]) -> ElementLaw:
    """Inverse of ``to_dict`` for element laws."""
    kind = data.get("type")
    if kind == "spring_damper":
        return SpringDamper(spring_from_dict(data["spring"]), data.get("damping", 0.0))
    if kind == "contact":
        return Contact(spring_from_dict(data["spring"]), data.get("damping", 0.0), data.get("gap", 0.0))
    if kind == "strap":
        return Strap(spring_from_dict(data["spring"]), data.get("damping", 0.0), data.get("slack", 0.0))
    if kind == "crush_absorber":
        return CrushAbsorber(
            data["stiffness"], data["crush_force"], data["stroke"], data["bottoming_stiffness"], data.get("damping", 0.0)
        )
    raise InputError(f"unknown element type {kind!r}; expected spring_damper, contact, strap or crush_absorber")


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
        snug at the seated position) use it.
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
    def from_dict(cls, data: dict[str, Any]) -> "Element":
        try:
            after_settle = data.get("after_settle", False)
            if not isinstance(after_settle, bool):
                raise InputError(f"element {data['name']!r}: after_settle must be true or false, got {after_settle!r}")
            return cls(data["name"], data["lower"], data["upper"], law_from_dict(data), after_settle)
        except KeyError as missing:
            raise InputError(f"element definition lacks the field {missing}") from None
