"""Result of a simulation: named time series, the peak table, tables and files (docs/physics.md §7)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from sbhm.errors import InputError
from sbhm.model import Roles

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class Peak:
    """Peaks of one force channel over the window, taken at every solver step.

    Forces compression positive [N]; ``max_tension_N`` is a non-negative magnitude; times
    [s] from the start of the window. A channel never in compression (tension) reports
    0 N at t = 0 s for that side.
    """

    initial_N: float
    max_compression_N: float
    t_max_compression_s: float
    max_tension_N: float
    t_max_tension_s: float


@dataclass(frozen=True)
class DeflectionRange:
    """Deflection range of one element over the window [m], taken at every solver step
    (the adaptive solver also between steps, from the interpolated state): the largest
    compression ``max(0, delta)`` and the largest extension ``max(0, -delta)``. An
    absorber's used stroke is its ``max_compression_m``."""

    max_compression_m: float
    max_extension_m: float


@dataclass(frozen=True)
class SolverInfo:
    """How the run was integrated: ``dt`` [s] is ``None`` for the adaptive solver."""

    method: str
    dt: float | None
    steps: int
    rhs_evaluations: int


@dataclass(frozen=True, eq=False)
class Result:
    """Time series (rows: samples at ``time`` [s]) and peaks of one run.

    Arrays: ``displacement, velocity, acceleration`` [m, m/s, m/s^2] of every node (base
    first), shape (samples, nodes); ``deflection`` [m] and ``element_force`` [N] per
    element; ``section_force`` [N] per section. Forces are compression positive.
    """

    model_name: str
    excitation: str
    solver: SolverInfo
    node_names: tuple[str, ...]
    element_names: tuple[str, ...]
    section_names: tuple[str, ...]
    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    deflection: np.ndarray
    element_force: np.ndarray
    section_force: np.ndarray
    peak_array: np.ndarray  # (5, elements + sections), rows as in Peak
    deflection_array: np.ndarray | None = None  # (2, elements), rows as in DeflectionRange
    roles: Roles = Roles()  # the model's roles (which node is the head, ...)
    #: one sentence each: what the caller should know about this run (an excitation that
    #: misses the window, a step too large for the deflections reached, the solver used)
    warnings: tuple[str, ...] = ()

    # ------------------------------------------------------------------ peaks
    def peaks(self, kind: Literal["sections", "elements"] = "sections") -> dict[str, Peak]:
        """Peak table by name: ``res.peaks()["lumbar"].max_compression_N``."""
        ne = len(self.element_names)
        if kind == "sections":
            names, offset = self.section_names, ne
        elif kind == "elements":
            names, offset = self.element_names, 0
        else:
            raise InputError(f"kind must be 'sections' or 'elements', got {kind!r}")
        p = self.peak_array
        return {
            n: Peak(*(float(p[r, offset + i]) for r in range(5))) for i, n in enumerate(names)
        }

    def deflection_ranges(self) -> dict[str, DeflectionRange]:
        """Deflection range by element name: ``res.deflection_ranges()["seat_base"]``."""
        d = self.deflection_array
        if d is None:
            raise InputError("this result carries no deflection ranges")
        return {n: DeflectionRange(float(d[0, i]), float(d[1, i])) for i, n in enumerate(self.element_names)}

    def peak_table(self) -> "pd.DataFrame":
        """Peaks of sections then elements as a DataFrame (index ``(kind, name)``)."""
        import pandas as pd

        rows = []
        for kind in ("sections", "elements"):
            for name, peak in self.peaks(kind).items():  # type: ignore[arg-type]
                rows.append({"kind": kind[:-1], "name": name, **asdict(peak)})
        return pd.DataFrame(rows).set_index(["kind", "name"])

    def peaks_dict(self) -> dict[str, Any]:
        """The JSON form: model, solver, warnings, and ``sections``/``elements`` peak tables."""
        return {
            "model": self.model_name,
            "solver": asdict(self.solver),
            "warnings": list(self.warnings),
            "sections": {n: asdict(p) for n, p in self.peaks("sections").items()},
            "elements": self._element_peaks_dict(),
        }

    def _element_peaks_dict(self) -> dict[str, dict[str, float]]:
        peaks = {n: asdict(p) for n, p in self.peaks("elements").items()}
        if self.deflection_array is not None:
            for n, r in self.deflection_ranges().items():
                peaks[n].update(asdict(r))
        return peaks

    # ------------------------------------------------------------------ series
    @property
    def has_series(self) -> bool:
        """False for a peaks-only run (``output_dt=None``): no samples were stored."""
        return self.time.size > 0

    def _require_series(self, what: str) -> None:
        if not self.has_series:
            raise InputError(
                f"{what} needs stored time series, but this result holds peaks only "
                "(it was run with output_dt=None); run again with an output_dt [s]"
            )

    def section(self, name: str) -> np.ndarray:
        """Force history [N] of a section."""
        self._require_series("section()")
        return self.section_force[:, self._index(self.section_names, name, "section")]

    def element(self, name: str) -> np.ndarray:
        """Force history [N] of an element."""
        self._require_series("element()")
        return self.element_force[:, self._index(self.element_names, name, "element")]

    def node(self, name: str, quantity: Literal["u", "v", "a"] = "u") -> np.ndarray:
        """Displacement [m], velocity [m/s] or acceleration [m/s^2] history of a node."""
        self._require_series("node()")
        arrays = {"u": self.displacement, "v": self.velocity, "a": self.acceleration}
        if quantity not in arrays:
            raise InputError(f"quantity must be 'u', 'v' or 'a', got {quantity!r}")
        return arrays[quantity][:, self._index(self.node_names, name, "node")]

    @staticmethod
    def _index(names: tuple[str, ...], name: str, what: str) -> int:
        try:
            return names.index(name)
        except ValueError:
            raise InputError(f"no {what} named {name!r}; have {', '.join(names)}") from None

    def to_pandas(self) -> "pd.DataFrame":
        """All series as columns, index ``time_s``.

        Columns: section forces by bare section name [N]; ``<element>.force_N``,
        ``<element>.deflection_m``; ``<node>.u_m``, ``<node>.v_m_s``, ``<node>.a_m_s2``.
        """
        import pandas as pd

        self._require_series("to_pandas()")
        cols: dict[str, np.ndarray] = {}
        for i, n in enumerate(self.section_names):
            cols[n] = self.section_force[:, i]
        for i, n in enumerate(self.element_names):
            cols[f"{n}.force_N"] = self.element_force[:, i]
            cols[f"{n}.deflection_m"] = self.deflection[:, i]
        for i, n in enumerate(self.node_names):
            cols[f"{n}.u_m"] = self.displacement[:, i]
            cols[f"{n}.v_m_s"] = self.velocity[:, i]
            cols[f"{n}.a_m_s2"] = self.acceleration[:, i]
        return pd.DataFrame(cols, index=pd.Index(self.time, name="time_s"))

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write the time series as ``.csv`` or ``.parquet`` (by suffix); returns the path."""
        p = Path(path)
        self._require_series("save()")
        frame = self.to_pandas()
        if p.suffix == ".parquet":
            frame.to_parquet(p)
        elif p.suffix == ".csv":
            frame.to_csv(p, float_format="%.9g")
        else:
            raise InputError(f"time-series file must end in .csv or .parquet, got {p.name!r}")
        return p

    def save_peaks(self, path: str | Path) -> Path:
        p = Path(path)
        p.write_text(json.dumps(self.peaks_dict(), indent=2) + "\n")
        return p

    def plot(self, sections: tuple[str, ...] | None = None) -> "Figure":
        """Section forces against time, one panel each (default: lumbar and cervical, as in
        the paper's Figs. 3, 4, 11, 12). Returns the matplotlib Figure."""
        from sbhm.plotting import plot_sections

        self._require_series("plot()")
        return plot_sections(self, sections)
