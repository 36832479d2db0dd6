"""The report of an optimisation folder (docs/report.md, "Adding a report kind").

An optimisation folder is what ``sbhm optimise FILE --out DIR`` writes (docs/design-study.md):
``manifest.json`` with ``"kind": "optimise"``, ``optimise.toml`` (the study file as run),
``optimum.json`` (the best design, its constraints, the history), ``verdicts.json`` (per
occupant, best design and baseline), ``evaluations.parquet`` and the figures
``convergence.png``, ``pareto.png`` (two or more objectives) and ``forces.png``.
:func:`load_optimisation` reads and checks them; :func:`optimisation_context` gives the
template ``optimisation.html.j2`` plain numbers and the figures as inline data (the PNG files
as written, so the report shows exactly the folder's figures); :func:`sbhm.report.render.render_optimisation`
writes the page.
"""

from __future__ import annotations

import base64
import json
import struct
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from sbhm.errors import InputError
from sbhm.report.figures import ReportFigure
from sbhm.report.folder import FolderFile
from sbhm.report.record import file_sha256

MANIFEST = "manifest.json"
KIND = "optimise"
FIGURES = (
    ("convergence.png", "fig-convergence", "Convergence: the best feasible objective so far against the designs evaluated."),
    ("pareto.png", "fig-pareto", "The Pareto front: every feasible design (grey), the front, the chosen design and the baseline."),
    ("forces.png", "fig-forces", "The best design's force histories against the baseline's, in the best design's worst scenario."),
)


@dataclass(frozen=True, eq=False)
class OptimisationFolder:
    """The contents of a finished optimisation folder."""

    path: Path
    manifest: dict[str, Any]
    optimum: dict[str, Any]
    verdicts: dict[str, Any]
    study_toml: str | None
    figures: tuple[tuple[str, bytes], ...] = field(repr=False)
    files: tuple[FolderFile, ...] = ()

    @property
    def name(self) -> str:
        return str(self.manifest.get("study") or self.path.name)


def is_optimisation_folder(path: Path) -> bool:
    """Whether ``path`` holds an optimisation's manifest."""
    try:
        return json.loads((path / MANIFEST).read_text()).get("kind") == KIND
    except (OSError, ValueError, AttributeError):
        return False


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path.parent} is an optimisation folder without {path.name}: the optimisation has not finished; "
                         "run sbhm optimise FILE --out on it again to resume") from None
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise InputError(f"{path} is not valid JSON") from None


def load_optimisation(path: str | Path) -> OptimisationFolder:
    """Read a finished optimisation folder (refused when it is not one, or not finished)."""
    p = Path(path)
    if not is_optimisation_folder(p):
        raise InputError(f"{p} is not an optimisation folder (no {MANIFEST} of kind {KIND!r})")
    manifest = _json(p / MANIFEST)
    optimum = _json(p / "optimum.json")
    verdicts = _json(p / "verdicts.json")
    for key in ("best", "evaluations", "method", "history"):
        if key not in optimum:
            raise InputError(f"{p / 'optimum.json'} has no {key!r}: not an optimum of sbhm optimise")
    figures = tuple((name, (p / name).read_bytes()) for name, _, _ in FIGURES if (p / name).is_file())
    toml = (p / "optimise.toml").read_text(encoding="utf-8") if (p / "optimise.toml").is_file() else None
    names = sorted(f.name for f in p.iterdir() if f.is_file() and not f.name.startswith(".") and f.name != "report.html")
    files = tuple(FolderFile(n, (p / n).stat().st_size, file_sha256(p / n)) for n in names)
    return OptimisationFolder(p, manifest, optimum, verdicts, toml, figures, files)


def _png_size(data: bytes) -> tuple[int, int]:
    """Width and height [px] from a PNG's IHDR chunk."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise InputError("a figure of the folder is not a PNG file")
    width, height = struct.unpack(">II", data[16:24])
    return int(width), int(height)


def optimisation_context(folder: OptimisationFolder, *, generated: str | None = None) -> dict[str, Any]:
    """The template's context: the problem, the best design, its constraints, the verdicts
    per occupant (best and baseline), the history's summary, the figures and the files."""
    import sbhm

    best = folder.optimum["best"]
    history = folder.optimum["history"]
    figures = []
    caption = {name: (key, text) for name, key, text in FIGURES}
    for name, data in folder.figures:
        w, h = _png_size(data)
        key, text = caption[name]
        figures.append(ReportFigure(key, text, text, "data:image/png;base64," + base64.b64encode(data).decode("ascii"), w, h))
    occupants = list(folder.verdicts.get("best", {}))
    criteria = [c for c in ("lumbar_compression", "neck_compression", "neck_tension", "dri")
                if any(c in v for v in folder.verdicts.get("best", {}).values())]
    rows = []
    for occ in occupants:
        for which in ("baseline", "best"):
            v = folder.verdicts.get(which, {}).get(occ)
            if v is not None:
                rows.append({"occupant": occ, "design": which, "passed": v["passed"], "stroke": v.get("stroke_m", {}),
                             "criteria": [v.get(c) for c in criteria]})
    return {
        "name": folder.name,
        "method": folder.optimum["method"],
        "evaluations": folder.optimum["evaluations"],
        "generations": len(history),
        "runs": history[-1]["runs"] if history else 0,
        "objectives": folder.manifest.get("objectives", []),
        "aggregate": folder.manifest.get("aggregate", "worst"),
        "variables": list(best["variables"].items()),
        "objective": best["objective"],
        "constraints": [{"text": k, **v} for k, v in best["constraints"].items()],
        "feasible": best["feasible"],
        "criteria": criteria,
        "verdicts": rows,
        "all_pass": bool(rows) and all(r["passed"] for r in rows if r["design"] == "best"),
        "baseline_is": folder.verdicts.get("baseline_is", ""),
        "history": history,
        "figures": figures,
        "files": folder.files,
        "study_toml": folder.study_toml,
        "sbhm_version": sbhm.__version__,
        "generated": generated or datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


__all__ = ["OptimisationFolder", "is_optimisation_folder", "load_optimisation", "optimisation_context"]
