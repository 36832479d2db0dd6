"""Energy-absorbing elements: the fixed-load crush absorber and the tabulated load–stroke
absorber (docs/physics.md §2).

Both are elastic with stiffness ``k`` about a permanent set ``p`` [m] (their state, 0 in
the unstressed configuration), crush once the elastic force reaches the crush force, and
bottom with ``k_b`` once the set has used the whole stroke. They differ in the crush force:

* :class:`CrushAbsorber` — a constant ``F_c`` [N] up to the stroke ``s_max`` [m];
* :class:`TabulatedAbsorber` — ``F_c(p)``, a non-decreasing table of the crushed stroke
  ``p`` (multi-stage and variable-load profiles), linear between its points; its last
  point is the stroke ``s_max``.

The force follows a return map on the set: the trial set ``p*`` is the set at which the
elastic force equals the crush force, ``k (delta - p*) = F_c(p*)``, when that is above the
stored set, else the stored set; unique because ``k (delta - p) - F_c(p)`` falls strictly
with ``p`` (``k > 0``, ``F_c`` non-decreasing). Energy absorbed by crushing from set 0 to
``p`` is ``E(p) = integral_0^p F_c(s) ds`` [J] (:meth:`Absorber.energy`).

Both share the kernel's law code ``KIND_ABSORBER``; the crush profile code (``CRUSH``,
packed into ``ei[:, SPRING]``) tells the compiled branch which crush force to use, and the
table absorber's points go into the kernel's ``tx`` (stroke) and ``ty`` (force).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from sbhm.declarations import DAMPING, Parameter, check_parameters, validate_table
from sbhm.errors import InputError
from sbhm.solvers import layout as L

_STIFFNESS = Parameter("stiffness", "elastic stiffness k_e", "N/m", strict=True, column=L.STIFFNESS, aliases=("k",))
_BOTTOMING = Parameter("bottoming_stiffness", "bottoming stiffness k_b", "N/m", column=L.BOTTOMING)


class Absorber:
    """What the crush absorbers share: the elastic/crush/bottoming force from the trial
    set, the stored set, the energy absorbed, the model-file form and packing.

    A subclass gives ``trial_set`` (the return map), ``crush_force_at`` and
    ``max_stroke``, and declares ``CRUSH`` (its crush profile code), ``TYPE``,
    ``PARAMETERS`` and ``TABLES`` (its table fields: ``(field, label, unit)``)."""

    stiffness: float
    bottoming_stiffness: float
    damping: float

    KIND: ClassVar[int] = L.KIND_ABSORBER
    HAS_SPRING: ClassVar[bool] = False
    CRUSH: ClassVar[int]
    TYPE: ClassVar[str]
    PARAMETERS: ClassVar[tuple[Parameter, ...]]
    TABLES: ClassVar[tuple[tuple[str, str, str], ...]] = ()

    @property
    def max_stroke(self) -> float:
        """The stroke ``s_max`` [m]: the largest permanent set."""
        raise NotImplementedError

    def crush_force_at(self, p: float) -> float:
        """Crush force [N] at set ``p`` [m] (0 <= p <= s_max)."""
        raise NotImplementedError

    def trial_set(self, delta: float, state: float) -> float:
        """Set [m] after the return map at deflection ``delta`` from the stored set
        ``state``; beyond the stroke it is ``delta - F_c(s_max)/k`` (> s_max: bottoming)."""
        raise NotImplementedError

    def force(self, delta: float, rate: float, state: float = 0.0) -> float:
        """Force [N], compression positive, at deflection ``delta`` [m], rate ``rate``
        [m/s] and stored set ``state`` [m] (plain-Python reference of the kernel)."""
        p = self.trial_set(delta, state)
        s_max = self.max_stroke
        if p <= s_max:
            spring = self.stiffness * (delta - p)
        else:
            spring = self.crush_force_at(s_max) + self.bottoming_stiffness * (p - s_max)
        return spring + self.damping * rate

    def update_state(self, delta: float, state: float) -> float:
        """Permanent set [m] after a step that ends at deflection ``delta``."""
        return min(self.trial_set(delta, state), self.max_stroke)

    def energy(self, p: float) -> float:
        """Energy [J] absorbed by crushing from set 0 to set ``p`` [m]: the integral of
        the crush force over the crushed stroke (exact for the piecewise-linear profile)."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": self.TYPE}
        for p in self.PARAMETERS:
            out[p.name] = getattr(self, p.name)
        for name, _, _ in self.TABLES:
            out[name] = list(getattr(self, name))
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> Any:
        return cls(*(p.read(data, path) for p in cls.PARAMETERS))

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        ei_row[L.KIND] = self.KIND
        ei_row[L.SPRING] = self.CRUSH
        for p in self.PARAMETERS:
            if p.column is not None:
                ep_row[p.column] = getattr(self, p.name)

    @classmethod
    def packed_tangent(
        cls, d: np.ndarray, ep: np.ndarray, spring: type | None, xs: np.ndarray, ys: np.ndarray, *, closed: bool,
        probe: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The elastic (unloading) stiffness [N/m] and the damping [N s/m]."""
        return ep[:, L.STIFFNESS], ep[:, L.DAMPING]


@dataclass(frozen=True)
class CrushAbsorber(Absorber):
    """Energy-absorbing element with a constant crush force (state ``p`` [m], starts at 0).

    Elastic with ``stiffness`` [N/m] about the set ``p`` (in tension too: it stays
    attached); in compression, once the elastic force reaches ``crush_force`` [N] it
    crushes at that constant force and the set grows (absorbing ``crush_force * dp``
    [J]); it unloads elastically from the set; once the set reaches ``stroke`` [m] it
    bottoms and further compression stiffens with ``bottoming_stiffness`` [N/m].
    A linear ``damping`` [N s/m] acts in parallel; it defaults to 0 (none), and then a
    seat on the absorber rings undamped on its elastic stiffness once the body has lifted
    off (explicit Euler amplifies such a mode at every step and is refused on it); a model
    file must give it. Give a
    realistic value: the project's examples use 2 000 N s/m, the project's own value (that
    of the default seat mount, damping ratio 0.29 for 12 kg on 1.0e6 N/m).
    """

    stiffness: float
    crush_force: float
    stroke: float
    bottoming_stiffness: float
    damping: float = 0.0

    CRUSH: ClassVar[int] = L.CRUSH_CONSTANT
    TYPE: ClassVar[str] = "crush_absorber"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (
        _STIFFNESS,
        Parameter("crush_force", "crush force F_c", "N", strict=True, column=L.CRUSH_FORCE),
        Parameter("stroke", "stroke s_max", "m", column=L.STROKE),
        _BOTTOMING,
        DAMPING,
    )

    def __post_init__(self) -> None:
        check_parameters(self)

    @property
    def max_stroke(self) -> float:
        return self.stroke

    def crush_force_at(self, p: float) -> float:
        return self.crush_force

    def trial_set(self, delta: float, state: float) -> float:
        return max(state, delta - self.crush_force / self.stiffness)

    def energy(self, p: float) -> float:
        return self.crush_force * min(max(p, 0.0), self.stroke)

    @staticmethod
    def packed_set(d: np.ndarray, ep: np.ndarray, state: np.ndarray, xs: np.ndarray | None = None,
                   ys: np.ndarray | None = None) -> np.ndarray:
        """:meth:`update_state` on packed columns (rows: runs) [m]."""
        return np.clip(np.maximum(state, d - ep[:, L.CRUSH_FORCE] / ep[:, L.STIFFNESS]), None, ep[:, L.STROKE])


def _segment(p: float, xs: tuple[float, ...] | np.ndarray) -> int:
    """The table segment that holds ``p`` as the kernel picks it (the right one at a
    knot; the end segments beyond the ends)."""
    j = 0
    while j < len(xs) - 2 and xs[j + 1] <= p:
        j += 1
    return j


def _return_map(k: float, delta: float, state: float, xs: Any, ys: Any) -> float:
    """The trial set of a tabulated absorber (the kernel's ``crushed_set``, same order of
    operations): ``state`` while ``k (delta - state) <= F_c(state)``, else the root of
    ``k (delta - p) = F_c(p)`` on the first segment that holds it, else (past the stroke)
    ``delta - F_c(s_max) / k``."""
    n = len(xs)
    j = _segment(state, xs)
    f_state = ys[j] + (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]) * (state - xs[j])
    if k * (delta - state) <= f_state:
        return state
    while j < n - 1:
        m = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
        p = (k * delta - ys[j] + m * xs[j]) / (k + m)
        if p <= xs[j + 1]:
            return p
        j += 1
    return delta - ys[n - 1] / k


def check_profile(where: str, stroke: Any, crush_force: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A load–stroke table validated (``where`` names it in the error): at least 2 finite
    points, ``stroke`` from 0 strictly increasing [m], ``crush_force`` > 0 and never
    falling [N]."""
    x, y = validate_table(where, stroke, crush_force, "crush_force", None, x_name="stroke")
    if x[0] != 0.0:
        raise InputError(f"{where}.stroke[0] must be 0 m (the table starts at the unused absorber), got {x[0]:g}")
    low = [j for j, f in enumerate(y) if f <= 0.0]
    if low:
        raise InputError(f"{where}.crush_force[{low[0]}] must be > 0 N, got {y[low[0]]:g}")
    falls = [j for j in range(1, len(y)) if y[j] < y[j - 1]]
    if falls:
        j = falls[0]
        raise InputError(f"{where}.crush_force[{j}] must not fall below crush_force[{j - 1}] = {y[j - 1]:g} N "
                         f"(the crush force is non-decreasing in the stroke), got {y[j]:g}")
    return x, y


@dataclass(frozen=True)
class TabulatedAbsorber(Absorber):
    """Energy absorber with a load–stroke table: the crush force ``crush_force[j]`` [N] at
    crushed stroke ``stroke[j]`` [m], linear in between (multi-stage and variable-load
    profiles).

    ``stroke`` starts at 0 and increases strictly; its last point is the stroke ``s_max``
    where the absorber bottoms (stiffening with ``bottoming_stiffness`` [N/m]).
    ``crush_force`` is > 0 and never falls (a falling crush force would make the crushing
    of a chain of absorbers ambiguous and is refused). Elastic with ``stiffness`` [N/m]
    about the set in compression and tension, elastic unloading, ``damping`` [N s/m] in
    parallel (defaults to 0, like :class:`CrushAbsorber`). A two-point table of one force
    is the fixed-load :class:`CrushAbsorber` with that force and stroke (tested).
    """

    stiffness: float
    stroke: tuple[float, ...]
    crush_force: tuple[float, ...]
    bottoming_stiffness: float
    damping: float = 0.0

    CRUSH: ClassVar[int] = L.CRUSH_TABLE
    TYPE: ClassVar[str] = "tabulated_absorber"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (_STIFFNESS, _BOTTOMING, DAMPING)
    TABLES: ClassVar[tuple[tuple[str, str, str], ...]] = (
        ("stroke", "crushed stroke s", "m"),
        ("crush_force", "crush force F_c(s)", "N"),
    )

    def __post_init__(self) -> None:
        check_parameters(self)
        x, y = check_profile(self.TYPE, self.stroke, self.crush_force)
        object.__setattr__(self, "stroke", x)
        object.__setattr__(self, "crush_force", y)

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> Any:
        for name, label, unit in cls.TABLES:
            if isinstance(data.get(name), list):
                continue
            if name not in data:
                raise InputError(f"{path}.{name} is missing: give the {label} [{unit}] as a list of numbers")
            raise InputError(f"{path}.{name} must be a list of numbers [{unit}], got {data[name]!r}")
        check_profile(path, data["stroke"], data["crush_force"])
        return cls(**{p.name: p.read(data, path) for p in cls.PARAMETERS},
                   stroke=tuple(data["stroke"]), crush_force=tuple(data["crush_force"]))

    @property
    def max_stroke(self) -> float:
        return self.stroke[-1]

    def crush_force_at(self, p: float) -> float:
        xs, ys = self.stroke, self.crush_force
        j = _segment(p, xs)
        return ys[j] + (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]) * (p - xs[j])

    def trial_set(self, delta: float, state: float) -> float:
        return _return_map(self.stiffness, delta, state, self.stroke, self.crush_force)

    def energy(self, p: float) -> float:
        xs, ys = self.stroke, self.crush_force
        p = min(max(p, 0.0), xs[-1])
        total = 0.0
        for j in range(len(xs) - 1):
            if p <= xs[j]:
                break
            b = min(p, xs[j + 1])
            slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
            total += (ys[j] + 0.5 * slope * (b - xs[j])) * (b - xs[j])  # trapezoid: exact on a linear segment
        return total

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        super().pack(ei_row, ep_row, tx, ty)
        ei_row[L.TABLE_OFFSET] = len(tx)
        ei_row[L.TABLE_LENGTH] = len(self.stroke)
        ep_row[L.CRUSH_FORCE] = self.crush_force[0]  # for the reader of packed arrays; the kernel reads the table
        ep_row[L.STROKE] = self.stroke[-1]
        tx.extend(self.stroke)
        ty.extend(self.crush_force)

    @staticmethod
    def packed_set(d: np.ndarray, ep: np.ndarray, state: np.ndarray, xs: np.ndarray | None = None,
                   ys: np.ndarray | None = None) -> np.ndarray:
        """:meth:`update_state` on packed columns (rows: runs; ``xs`` the stroke points,
        ``ys`` (runs, points) the crush forces) [m]."""
        if xs is None or ys is None:
            raise InputError("a tabulated absorber's set needs its table (xs, ys)")  # pragma: no cover
        k = ep[:, L.STIFFNESS]
        return np.array([min(_return_map(float(k[r]), float(d[r]), float(state[r]), xs, ys[r]), float(xs[-1]))
                         for r in range(d.shape[0])])


__all__ = ["Absorber", "CrushAbsorber", "TabulatedAbsorber", "check_profile"]
