"""What a finished study says: pass rates, worst cases, sensitivities (docs/studies.md).

* Pass rate of each criterion over the runs that finished (``status == "ok"``), the
  worst run of each (the largest ``value / limit``: limits follow the occupant) with its
  axis values, and the same per occupant.
* One-at-a-time sensitivity of a metric (a tornado), for grid studies: from the
  *baseline* run (every axis at its middle value), each axis is moved over its values
  with the others held; a bar spans the metric's smallest to largest value.
* Sobol indices of a metric for sampled studies, per scenario:
  ``sobol`` designs (Saltelli's A, B, AB_i matrices, :mod:`sbhm.studies.plan`) give
  first-order indices by Saltelli's 2010 estimator [1] and total indices by Jansen's
  [2]; ``lhs`` designs give first-order indices from the samples as they are (the
  variance of the bin means of ``y`` over equal-count bins of ``x_i``, divided by the
  variance of ``y`` [3]), and no total indices.

References
----------
[1] Saltelli A. et al. (2010). Variance based sensitivity analysis of model output.
    Computer Physics Communications 181, 259-270 (their Table 2, estimator (b)).
[2] Jansen M.J.W. (1999). Analysis of variance designs for model output. Computer
    Physics Communications 117, 35-43.
[3] Plischke E. (2010). An effective algorithm for computing global sensitivity
    indices (EASI). Reliability Engineering & System Safety 95, 354-360.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sbhm.errors import InputError


def sobol_indices(f_a: np.ndarray, f_b: np.ndarray, f_ab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First-order and total Sobol indices from a Saltelli design.

    ``f_a``, ``f_b``: the outputs at the rows of ``A`` and ``B`` (N each); ``f_ab``:
    (D, N), the outputs at ``AB_i`` (``A`` with column ``i`` from ``B``).
    ``S1_i = mean(f_B (f_ABi - f_A)) / V`` [1], ``ST_i = mean((f_A - f_ABi)^2) / (2 V)``
    [2], ``V`` the variance of ``f_A`` and ``f_B`` together.
    """
    f_a, f_b, f_ab = (np.asarray(x, dtype=float) for x in (f_a, f_b, f_ab))
    var = float(np.var(np.concatenate([f_a, f_b])))
    if not var > 0.0:
        return np.zeros(f_ab.shape[0]), np.zeros(f_ab.shape[0])
    s1 = np.mean(f_b[None, :] * (f_ab - f_a[None, :]), axis=1) / var
    st = 0.5 * np.mean((f_a[None, :] - f_ab) ** 2, axis=1) / var
    return s1, st


def first_order_given_data(x: np.ndarray, y: np.ndarray, bins: int | None = None) -> np.ndarray:
    """First-order indices of ``y`` (N) on each column of ``x`` (N, D) from given samples:
    ``Var(E[y | x_i]) / Var(y)`` with the conditional means over ``bins`` equal-count
    bins of ``x_i`` (default ``round(sqrt(N))``, at least 2) [3]."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = y.size
    m = bins or max(2, int(round(math.sqrt(n))))
    var = float(np.var(y))
    out = np.zeros(x.shape[1])
    if not var > 0.0:
        return out
    for i in range(x.shape[1]):
        order = np.argsort(x[:, i], kind="stable")
        parts = np.array_split(y[order], m)
        means = np.array([p.mean() for p in parts])
        sizes = np.array([p.size for p in parts])
        out[i] = float(np.sum(sizes * (means - y.mean()) ** 2) / n) / var
    return out


def default_metric(frame: pd.DataFrame) -> str:
    """The first criterion value, else the lumbar (else first) peak compression."""
    for c in frame.columns:
        if c.startswith("criteria.") and c.endswith(".value"):
            return c
    if "lumbar.max_compression_N" in frame.columns:
        return "lumbar.max_compression_N"
    for c in frame.columns:
        if c.endswith(".max_compression_N"):
            return c
    raise InputError("the study has no peak columns to summarise")  # pragma: no cover


def _plain(v: Any) -> Any:
    if isinstance(v, (np.floating, float)):
        return None if math.isnan(v) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _criteria(ok: pd.DataFrame, axes: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    names = [c[len("criteria."):-len(".value")] for c in ok.columns if c.startswith("criteria.") and c.endswith(".value")]
    for name in names:
        value, limit = ok[f"criteria.{name}.value"], ok[f"criteria.{name}.limit"]
        passed = ok[f"criteria.{name}.passed"].astype(bool)
        entry: dict[str, Any] = {"assessed": int(len(ok)), "passed": int(passed.sum()),
                                 "pass_rate": float(passed.mean()) if len(ok) else None}
        if len(ok):
            i = (value / limit).to_numpy().argmax()
            row = ok.iloc[int(i)]
            entry["worst"] = {
                "run": int(row["run"]), "value": float(row[f"criteria.{name}.value"]),
                "limit": float(row[f"criteria.{name}.limit"]), "ratio": float(row[f"criteria.{name}.value"] / row[f"criteria.{name}.limit"]),
                "limit_scaled": bool(row[f"criteria.{name}.scaled"]), "axes": {a: _plain(row[a]) for a in axes},
            }
        out[name] = entry
    return out


def tornado(frame: pd.DataFrame, axes: list[dict[str, Any]], metric: str) -> dict[str, Any]:
    """One-at-a-time sensitivity of ``metric`` about the baseline run of a grid study.

    ``axes``: ``[{"name", "values"}]`` in product order; ``frame`` sorted by run."""
    sizes = [len(a["values"]) for a in axes]
    base_index = [s // 2 for s in sizes]
    y = frame[metric].to_numpy(dtype=float)
    base_run = int(np.ravel_multi_index(base_index, sizes)) if sizes else 0
    bars = []
    for k, axis in enumerate(axes):
        if sizes[k] < 2:
            continue
        runs = []
        for j in range(sizes[k]):
            index = list(base_index)
            index[k] = j
            runs.append(int(np.ravel_multi_index(index, sizes)))
        values = y[runs]
        bars.append({"axis": axis["name"], "values": [_plain(v) for v in axis["values"]], "metric": [_plain(v) for v in values],
                     "low": _plain(np.nanmin(values)), "high": _plain(np.nanmax(values)),
                     "range": _plain(np.nanmax(values) - np.nanmin(values))})
    bars.sort(key=lambda b: -(b["range"] or 0.0))
    return {"metric": metric, "baseline_run": base_run, "baseline": {a["name"]: _plain(a["values"][i]) for a, i in zip(axes, base_index)},
            "baseline_value": _plain(y[base_run]), "bars": bars}


def sobol(frame: pd.DataFrame, manifest: dict[str, Any], design: dict[str, Any], metric: str) -> dict[str, Any]:
    """Sobol indices of ``metric`` per scenario of an ``lhs`` or ``sobol`` study."""
    per, ranges = design["per_scenario"], design["ranges"]
    d = len(ranges)
    y = frame[metric].to_numpy(dtype=float)
    scen_axes = [a for a in manifest["axes"] if a not in ranges]
    out = []
    for s in range(len(y) // per):
        block = y[s * per : (s + 1) * per]
        rows = frame.iloc[s * per : (s + 1) * per]
        label = {a: _plain(rows.iloc[0][a]) for a in scen_axes}
        if np.isnan(block).any():
            out.append({"scenario": label, "note": "some runs failed; no indices"})
            continue
        if design["method"] == "sobol":
            n = per // (d + 2)
            s1, st = sobol_indices(block[:n], block[n : 2 * n], block[2 * n :].reshape(d, n))
            out.append({"scenario": label, "indices": {r: {"S1": float(a), "ST": float(b)} for r, a, b in zip(ranges, s1, st)}})
        else:
            s1 = first_order_given_data(rows[ranges].to_numpy(dtype=float), block)
            out.append({"scenario": label, "indices": {r: {"S1": float(a)} for r, a in zip(ranges, s1)}})
    return {"metric": metric, "method": design["method"], "scenarios": out}


def summarise(root: str | Path, metric: str | None = None) -> dict[str, Any]:
    """The summary of the finished study in folder ``root`` (the JSON of ``--json``)."""
    from sbhm.studies.store import load_study, open_store

    store = open_store(root)
    frame = pd.DataFrame(load_study(root)).sort_values("run", ignore_index=True)
    manifest = store.manifest
    axes = list(manifest["axes"])
    if metric is not None and metric not in frame.columns:
        raise InputError(f"--metric {metric!r} is not a result column; e.g. {default_metric(frame)}")
    metric = metric or default_metric(frame)
    ok = frame[frame["status"] == "ok"]
    failed = frame[frame["status"] != "ok"]
    out: dict[str, Any] = {
        "study": manifest["study"], "folder": str(store.root), "runs": int(len(frame)), "ok": int(len(ok)),
        "failed": int(len(failed)),
        "failures": [{"run": int(r), "status": str(s)} for r, s in zip(failed["run"][:5], failed["status"][:5])],
        "axes": axes, "sampling": manifest["sampling"], "metric": metric,
    }
    out["criteria"] = _criteria(ok, axes)
    passed_cols = [c for c in ok.columns if c.startswith("criteria.") and c.endswith(".passed")]
    out["all_passed"] = int(ok[passed_cols].astype(bool).all(axis=1).sum()) if passed_cols else None
    if "occupant" in frame.columns:
        out["occupants"] = {str(label): _criteria(part, axes) for label, part in ok.groupby("occupant", sort=False)}
    if manifest["sampling"] == "grid":
        if len(ok) == len(frame):
            grid = [{"name": a, "values": list(pd.unique(frame[a]))} for a in axes]
            out["tornado"] = tornado(frame, grid, metric)
        else:
            out["tornado"] = {"metric": metric, "note": "some runs failed; no one-at-a-time sensitivity"}
    else:
        design = {"method": manifest["sampling"], "per_scenario": manifest["per_scenario"], "ranges": manifest["ranges"]}
        out["sobol"] = sobol(frame, manifest, design, metric)
    return out


def figures(summary: dict[str, Any], folder: str | Path) -> list[Path]:
    """Write ``tornado.png`` (grid) or ``sobol.png`` (sampled) into ``folder``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    t = summary.get("tornado")
    if t and t.get("bars"):
        bars = t["bars"][::-1]
        fig, ax = plt.subplots(figsize=(7, 1.2 + 0.5 * len(bars)))
        for i, b in enumerate(bars):
            ax.barh(i, b["high"] - b["low"], left=b["low"], color="tab:blue")
        ax.axvline(t["baseline_value"], color="k", lw=1)
        ax.set_yticks(range(len(bars)), [b["axis"] for b in bars])
        ax.set_xlabel(t["metric"])
        ax.set_title("one-at-a-time sensitivity about the baseline run")
        fig.tight_layout()
        path = out / "tornado.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    s = summary.get("sobol")
    if s and any("indices" in sc for sc in s["scenarios"]):
        first = next(sc for sc in s["scenarios"] if "indices" in sc)
        names = list(first["indices"])
        fig, ax = plt.subplots(figsize=(7, 1.2 + 0.5 * len(names)))
        y = np.arange(len(names))
        ax.barh(y - 0.2, [first["indices"][n]["S1"] for n in names], height=0.4, label="S1 (first order)")
        if "ST" in first["indices"][names[0]]:
            ax.barh(y + 0.2, [first["indices"][n]["ST"] for n in names], height=0.4, label="ST (total)")
        ax.set_yticks(y, names)
        ax.set_xlabel(f"Sobol index of {s['metric']}")
        ax.set_title(f"scenario {first['scenario']}" if first["scenario"] else "Sobol indices")
        ax.legend()
        fig.tight_layout()
        path = out / "sobol.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


__all__ = ["default_metric", "figures", "first_order_given_data", "sobol", "sobol_indices", "summarise", "tornado"]
