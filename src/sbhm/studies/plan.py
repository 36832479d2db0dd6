"""The run list of a study: every run has a stable integer id (docs/studies.md).

A study is the product of its discrete axes (occupants x excitation lists x parameter
lists, in the order of the study file, the last one fastest); ``lhs`` and ``sobol``
studies cross that product (the *scenarios*) with a design over the ranges, the same
design in every scenario. Run ``r`` is sample ``r % per_scenario`` of scenario
``r // per_scenario``: the id is the position in this order, so a study run twice, or
resumed, names the same run by the same number.

Designs (``scipy.stats.qmc``, seeded by ``sampling.seed``):

* ``lhs`` — ``samples`` points of a Latin hypercube over the ranges.
* ``sobol`` — the Saltelli design for Sobol indices [1]: a scrambled Sobol sequence of
  ``2 D`` dimensions (``D`` ranges, ``samples = N`` a power of 2) gives two ``N x D``
  matrices ``A`` and ``B``; the runs are the rows of ``A``, then ``B``, then for each
  range ``i`` the matrix ``AB_i`` (``A`` with column ``i`` from ``B``):
  ``N (D + 2)`` runs per scenario.

References
----------
[1] Saltelli A., Annoni P., Azzini I., Campolongo F., Ratto M., Tarantola S. (2010).
    Variance based sensitivity analysis of model output. Design and estimator for the
    total sensitivity index. Computer Physics Communications 181, 259-270.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sbhm.errors import InputError
from sbhm.studies.spec import Axis, Study


@dataclass(frozen=True, eq=False)
class Plan:
    """Axes, design and run count of a study (build with :func:`make_plan`)."""

    axes: tuple[Axis, ...]
    method: str
    samples: int | None
    design: np.ndarray = field(repr=False)  # (per_scenario, ranges) in axis units

    @property
    def discrete(self) -> tuple[Axis, ...]:
        return tuple(a for a in self.axes if a.discrete)

    @property
    def ranges(self) -> tuple[Axis, ...]:
        return tuple(a for a in self.axes if not a.discrete)

    @property
    def sizes(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.discrete)  # type: ignore[arg-type]

    @property
    def scenarios(self) -> int:
        return math.prod(self.sizes)

    @property
    def per_scenario(self) -> int:
        return self.design.shape[0]

    @property
    def runs(self) -> int:
        return self.scenarios * self.per_scenario

    def scenario_of(self, runs: np.ndarray) -> np.ndarray:
        return np.asarray(runs, dtype=np.int64) // self.per_scenario

    def columns(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """The axis values of runs ``start .. stop - 1`` by axis name (``run`` too)."""
        if not 0 <= start <= stop <= self.runs:
            raise InputError(f"runs must lie in 0..{self.runs}, got {start}..{stop}")
        run = np.arange(start, stop, dtype=np.int64)
        scenario, sample = np.divmod(run, self.per_scenario)
        index = np.unravel_index(scenario, self.sizes) if self.sizes else ()
        out: dict[str, np.ndarray] = {"run": run}
        d = r = 0
        for axis in self.axes:
            if axis.discrete:
                values = np.asarray(axis.values, dtype=object if isinstance(axis.values[0], str) else float)  # type: ignore[index]
                out[axis.name] = values[index[d]]
                d += 1
            else:
                out[axis.name] = self.design[sample, r]
                r += 1
        return out


def lhs_unit(d: int, n: int, seed: int) -> np.ndarray:
    """``n`` points of a seeded Latin hypercube in ``[0, 1)^d``."""
    from scipy.stats import qmc

    return qmc.LatinHypercube(d=d, seed=seed).random(n)


def saltelli_unit(d: int, n: int, seed: int) -> np.ndarray:
    """The Saltelli design in ``[0, 1)^d``: rows of ``A``, ``B``, then ``AB_1 .. AB_d``
    (``n (d + 2)`` rows; ``n`` a power of 2), from a scrambled Sobol sequence of ``2 d``
    dimensions whose first ``d`` columns are ``A`` and last ``d`` are ``B`` [1]."""
    from scipy.stats import qmc

    if n < 1 or n & (n - 1):
        raise InputError(f"sobol samples must be a power of 2, got {n}")
    x = qmc.Sobol(d=2 * d, scramble=True, seed=seed).random_base2(int(math.log2(n)))
    a, b = x[:, :d], x[:, d:]
    blocks = [a, b]
    for i in range(d):
        ab = a.copy()
        ab[:, i] = b[:, i]
        blocks.append(ab)
    return np.concatenate(blocks)


def make_plan(study: Study) -> Plan:
    """The run list of ``study``."""
    sampling = study.table.sampling
    ranges = [a for a in study.axes if not a.discrete]
    if sampling.method == "grid" or not ranges:
        design = np.zeros((1, 0))
    else:
        n, d = int(sampling.samples), len(ranges)  # type: ignore[arg-type]
        low = np.array([a.low for a in ranges], dtype=float)
        span = np.array([a.high for a in ranges], dtype=float) - low
        unit = lhs_unit(d, n, sampling.seed) if sampling.method == "lhs" else saltelli_unit(d, n, sampling.seed)
        design = low + unit * span
    return Plan(study.axes, sampling.method, sampling.samples, design)


__all__ = ["Plan", "lhs_unit", "make_plan", "saltelli_unit"]
