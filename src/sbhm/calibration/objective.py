"""The cost a fit minimises: history, peak and target residuals over all cases at once.

For one evaluation every case is run once (:class:`~sbhm.calibration.scoring.CaseRunner`)
and the residual vector ``r`` is built from blocks; the cost is ``0.5 * r @ r``.

History (case ``c``, channel ``k`` of a reference with ``N`` samples, weight ``w_ck``)
    ``r = sqrt(w_ck) (sim - ref) / (range_ck sqrt(N))`` on the reference grid, so the block
    contributes ``0.5 w_ck NRMSE_ck**2`` (``range_ck`` = max - min of the reference).
Peak terms (each history channel, weight ``w_ck * peak_weight``; on by default)
    The channel's extreme: the reference's extremum of largest magnitude and the
    simulated extremum of the same sign on the same grid (the peak :class:`ChannelScore`
    reports). Two residuals: the value, ``(peak_sim - peak_ref) / |peak_ref|``, and the
    time, ``(t_sim - t_ref) / T_ck``. ``T_ck`` is the reference peak's rise time: from the
    first sample whose excursion from the initial value exceeds 10 % of the peak's, to the
    peak (at least two samples). ``t_sim`` is the time of the simulated crest (a local
    extremum of the same sign, at least half as high as the highest) within ``T_ck`` of
    ``t_ref`` and nearest to it: the same crest, not another crest of an oscillating
    channel such as a neck, whose crests of nearly equal height can trade places. Each
    peak value and time is the vertex of the least-squares parabola through the samples
    within ``0.15 T_ck`` of the extreme sample (:func:`peak_fit`): noise in a measured
    reference averages out instead of raising its peak, and the time varies smoothly with
    the parameters, not in whole samples. A whole-history cost weighs the peak little (one
    sample among thousands); these terms make the fitted peaks match.
Targets (a :class:`~sbhm.calibration.targets.TargetCase`, weight ``w`` by case or ``case/key``)
    ``r = sqrt(w) (simulated - target) / |target|`` for each peak column targeted.

A run that fails (diverges) makes every residual of its case a large constant
(:data:`PENALTY` in these units), never a crash.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm.calibration.channels import channel_kind
from sbhm.calibration.reference import ReferenceCase
from sbhm.calibration.scoring import CaseRunner, channel_scale, channel_weight
from sbhm.calibration.targets import TargetCase, peak_columns
from sbhm.errors import InputError

#: residual value (in the units of each block) for a run that failed
PENALTY = 10.0
#: share of the peak excursion that starts the peak's rise (its time scale)
RISE_SHARE = 0.1
#: half-width of the window of the peak's parabola, as a share of the rise time
PEAK_WINDOW = 0.15


def peak_fit(t: np.ndarray, y: np.ndarray, k: int, half: float) -> tuple[float, float]:
    """``(value, time)`` of the extreme of ``y`` near sample ``k``: the vertex of the
    least-squares parabola through the samples within ``half`` [s] of ``t[k]`` (three at
    least), kept within them; the sample itself where the parabola does not curve the way
    the extreme does (at the end of a record, on a flat top). Over a window, noise in a
    measured channel averages out (the largest sample of a noisy record overstates its
    peak); on a clean record the vertex is the peak between samples, so the time varies
    smoothly with the parameters, not in whole samples."""
    lo = int(np.searchsorted(t, t[k] - half, side="left"))
    hi = int(np.searchsorted(t, t[k] + half, side="right"))
    lo, hi = min(lo, k - 1), max(hi, k + 2)
    if lo < 0 or hi > t.size:
        return float(y[k]), float(t[k])
    tt, yy = t[lo:hi] - t[k], y[lo:hi]
    c2, c1, c0 = np.polyfit(tt, yy, 2)
    sign = 1.0 if y[k] >= np.mean(yy) else -1.0
    if not sign * c2 < 0:
        return float(y[k]), float(t[k])
    tv = min(max(-c1 / (2 * c2), float(tt[0])), float(tt[-1]))
    return float(c0 + tv * (c1 + c2 * tv)), float(t[k] + tv)


def vertex_time(t: np.ndarray, y: np.ndarray, k: int) -> float:
    """Time [s] of the vertex of the parabola through samples ``k - 1, k, k + 1`` (any
    spacing), kept within them; ``t[k]`` at either end of the record or on a flat top."""
    if k <= 0 or k >= t.size - 1:
        return float(t[k])
    return peak_fit(t, y, k, 0.0)[1]


def crest_near(t: np.ndarray, y: np.ndarray, window: tuple[int, int], time: float) -> int:
    """The sample of the crest of ``y`` (a local maximum at least half as high as the
    highest in ``window``) nearest to ``time`` [s]; the highest sample of the window when
    it holds no crest."""
    lo, hi = window
    seg = y[lo:hi]
    top = int(np.argmax(seg))
    if seg.size < 3:
        return lo + top
    inner = (seg[1:-1] >= seg[:-2]) & (seg[1:-1] > seg[2:]) & (seg[1:-1] >= 0.5 * seg[top])
    crests = np.flatnonzero(inner) + 1
    if crests.size == 0:
        return lo + top
    return lo + int(crests[np.argmin(np.abs(t[lo + crests] - time))])


@dataclass(frozen=True)
class PeakRef:
    """The reference extreme of one channel: its sign, sample, value, vertex time [s],
    time scale [s] and the samples ``window`` (start, stop) within one time scale of it,
    where the simulated peak's time is sought (module docstring)."""

    sign: float
    index: int
    value: float
    time: float
    scale: float
    window: tuple[int, int]
    half: float


def peak_of(t: np.ndarray, ref: np.ndarray) -> PeakRef:
    """The :class:`PeakRef` of reference values ``ref`` on times ``t``."""
    i = int(np.argmax(np.abs(ref)))
    sign = 1.0 if ref[i] >= 0 else -1.0
    excursion = np.abs(ref - ref[0])
    first = int(np.argmax(excursion >= RISE_SHARE * excursion[i])) if excursion[i] > 0 else 0
    floor = 2.0 * float(np.median(np.diff(t)))
    scale = max(float(t[i] - t[min(first, i)]), floor)
    lo = int(np.searchsorted(t, t[i] - scale, side="left"))
    hi = int(np.searchsorted(t, t[i] + scale, side="right"))
    half = PEAK_WINDOW * scale
    value, time = peak_fit(t, ref, i, half)
    return PeakRef(sign, i, value, time, scale, (min(lo, i), max(hi, i + 1)), half)


@dataclass(frozen=True)
class Block:
    """One block of the residual vector: ``kind`` is ``history``, ``peak`` (value and
    time: two rows) or ``target``; ``case`` its case index; ``channel`` the channel or
    target key; ``factor`` its weight factor; ``size`` its rows."""

    kind: str
    case: int
    channel: str
    size: int
    factor: float
    ref: np.ndarray | None = None
    peak: PeakRef | None = None
    target: float = math.nan


class Objective:
    """The residual vector of a fit (module docstring) for ``cases`` run by ``runner``.

    ``weights`` as :func:`~sbhm.calibration.scoring.channel_weight` (by ``case/channel``,
    channel or case; target keys count as channels); ``peak_weight`` (>= 0; 0 turns the
    peak terms off) multiplies each history channel's weight in its peak terms.
    """

    def __init__(
        self,
        cases: Sequence[ReferenceCase | TargetCase],
        runner: CaseRunner,
        weights: Mapping[str, float] | None,
        peak_weight: float,
    ) -> None:
        if isinstance(peak_weight, bool) or not (isinstance(peak_weight, (int, float)) and math.isfinite(peak_weight)
                                                 and peak_weight >= 0):
            raise InputError(f"peak_weight must be a finite number >= 0, got {peak_weight!r}")
        self.cases = list(cases)
        self.runner = runner
        self.peak_weight = float(peak_weight)
        self.notes: list[str] = []
        blocks: list[Block] = []
        for ci, case in enumerate(self.cases):
            if isinstance(case, TargetCase):
                for key, value in case.targets.items():
                    w = channel_weight(weights, case.name, key)
                    blocks.append(Block("target", ci, key, 1, math.sqrt(w) / abs(value), target=value))
                continue
            for ch, ref in case.channels.items():
                w = channel_weight(weights, case.name, ch)
                scale = channel_scale(ref)
                if float(ref.max() - ref.min()) == 0.0:
                    self.notes.append(f"case {case.name!r} channel {ch!r} is constant; its residuals are scaled by "
                                      f"{scale:.6g} {channel_kind(ch).si_unit} instead of its range")
                blocks.append(Block("history", ci, ch, ref.size, math.sqrt(w) / (scale * math.sqrt(ref.size)), ref=ref))
                if self.peak_weight > 0 and float(np.max(np.abs(ref))) > 0:
                    pk = peak_of(case.time, ref)
                    blocks.append(Block("peak", ci, ch, 2, math.sqrt(w * self.peak_weight), ref=ref, peak=pk))
        self.blocks = tuple(blocks)
        self.size = sum(b.size for b in blocks)

    def residuals(self, results: Sequence[Any]) -> np.ndarray:
        """The residual vector of one evaluation (``results``: one per case, in order)."""
        parts = []
        columns: dict[int, dict[str, float]] = {}
        sampled: dict[tuple[int, str], np.ndarray] = {}
        for b in self.blocks:
            case, res = self.cases[b.case], results[b.case]
            if b.kind == "target":
                if b.case not in columns:
                    columns[b.case] = peak_columns(res)
                parts.append(np.array([(columns[b.case][b.channel] - b.target) * b.factor]))
                continue
            assert isinstance(case, ReferenceCase) and b.ref is not None
            key = (b.case, b.channel)
            if key not in sampled:
                sampled[key] = self.runner.sampled(res, case, b.channel)
            sim = sampled[key]
            if b.kind == "history":
                parts.append((sim - b.ref) * b.factor)
            else:
                pk = b.peak
                assert pk is not None
                k = int(np.argmax(pk.sign * sim))
                value = (peak_fit(case.time, sim, k, pk.half)[0] - pk.value) / abs(pk.value)
                j = crest_near(case.time, pk.sign * sim, pk.window, pk.time)
                timing = (peak_fit(case.time, sim, j, pk.half)[1] - pk.time) / pk.scale
                parts.append(np.array([value, timing]) * b.factor)
        return np.concatenate(parts) if parts else np.zeros(0)

    def failed(self) -> np.ndarray:
        """The residual vector of a failed evaluation: :data:`PENALTY` in every row."""
        return np.concatenate([np.full(b.size, PENALTY * (b.factor if b.kind == "history" else 1.0)) for b in self.blocks])

    def breakdown(self, r: np.ndarray) -> dict[str, float]:
        """The cost ``0.5 r @ r`` split by block kind (``history``, ``peak``, ``target``)."""
        out = {"history": 0.0, "peak": 0.0, "target": 0.0}
        at = 0
        for b in self.blocks:
            seg = r[at : at + b.size]
            out[b.kind] += 0.5 * float(seg @ seg)
            at += b.size
        return out


__all__ = ["Block", "Objective", "PENALTY", "PeakRef", "crest_near", "peak_fit", "peak_of", "vertex_time"]
