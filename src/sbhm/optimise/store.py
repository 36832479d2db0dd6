"""The optimisation folder: a manifest, every batch of designs written atomically.

Layout of ``DIR`` (docs/design-study.md):

* ``optimise.toml`` — a copy of the study file; ``manifest.json`` — its sha256 (and that
  of every file it reads), the method, the variables, objectives and constraints;
* ``generations/baseline.parquet`` — the baseline design's runs;
  ``generations/gen-NNNNNN.parquet`` — one per batch of new designs (the initial
  population is batch 0, then one per generation): one row per design and scenario with
  ``design`` (a stable integer id), ``generation``, the design's variable values (one
  column per variable, the exact float64 the optimiser asked for), the scenario's axes,
  ``status`` and the result columns. Each is written to a temporary file, flushed and
  renamed (:func:`sbhm.studies.store.atomic_write`): a batch exists complete or not at
  all. A ``kill -9`` loses at most the batch being computed.

A killed run resumes from the same file: the optimiser starts again with the same seed
and every design it asks for that a stored batch holds is answered from the store, so it
takes the same path and computes only what is missing (:mod:`sbhm.optimise.driver`). A
folder whose study file (or a file it reads) changed is refused.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from sbhm.errors import InputError
from sbhm.optimise.spec import Problem
from sbhm.studies.store import MANIFEST, atomic_write, create_folder, read_manifest

FORMAT = 1
KIND = "optimise"
GENERATIONS = "generations"
BASELINE = "baseline.parquet"


def inputs(problem: Problem) -> dict[str, str]:
    """sha256 of every file the problem reads (the study's, and a baseline model file)."""
    out = dict(problem.study.inputs)
    b = problem.table.baseline
    if b is not None and b.file is not None:
        out[b.file] = hashlib.sha256((problem.study.base_dir / b.file).read_bytes()).hexdigest()
    return dict(sorted(out.items()))


@dataclass(frozen=True)
class OptimiseStore:
    """An opened optimisation folder."""

    root: Path
    manifest: dict[str, Any]

    @property
    def folder(self) -> Path:
        return self.root / GENERATIONS

    def batch_path(self, g: int) -> Path:
        return self.folder / f"gen-{g:06d}.parquet"

    def batches(self) -> list[int]:
        """The stored batches, in order (0, 1, ...; a gap ends the list)."""
        out: list[int] = []
        while self.batch_path(len(out)).is_file():
            out.append(len(out))
        return out

    def write_batch(self, g: int, frame: pd.DataFrame) -> None:
        """Write batch ``g`` atomically; from the rename on, it counts as done."""
        self._write(self.batch_path(g), frame)

    def write_baseline(self, frame: pd.DataFrame) -> None:
        self._write(self.folder / BASELINE, frame)

    def baseline(self) -> pd.DataFrame | None:
        path = self.folder / BASELINE
        return pd.read_parquet(path) if path.is_file() else None

    def read(self) -> pd.DataFrame:
        """Every stored batch, in order (an empty frame when there is none)."""
        frames = [pd.read_parquet(self.batch_path(g)) for g in self.batches()]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def write_file(self, name: str, write: Any) -> Path:
        """Write ``DIR/name`` atomically with ``write(tmp_path)``."""
        path = self.root / name
        atomic_write(path, write)
        return path

    @staticmethod
    def _write(path: Path, frame: pd.DataFrame) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, preserve_index=False)
        atomic_write(path, lambda p: pq.write_table(table, p))


def _manifest(problem: Problem) -> dict[str, Any]:
    from sbhm import __version__

    t = problem.table
    return {
        "format": FORMAT,
        "kind": KIND,
        "study": problem.study.name,
        "study_file": problem.path.name,
        "study_path": str(problem.path),
        "study_sha256": problem.sha256,
        "inputs_sha256": inputs(problem),
        "method": problem.method,
        "seed": t.seed,
        "aggregate": t.aggregate,
        "variables": [v.name for v in problem.variables],
        "objectives": list(problem.objectives),
        "constraints": [c.text for c in problem.constraints],
        "axes": [a.name for a in problem.study.axes],
        "sbhm_version": __version__,
    }


def open_store(root: str | Path) -> OptimiseStore:
    """Open an existing optimisation folder (refused when it is not one)."""
    p = Path(root)
    manifest = read_manifest(p, folder="an optimisation folder", command="sbhm optimise FILE", kind=KIND, fmt=FORMAT)
    return OptimiseStore(p, manifest)


def create_or_resume(root: str | Path, problem: Problem) -> OptimiseStore:
    """Open ``root`` for ``problem``: create it, or resume it when it holds the same problem.

    Refused: a folder of another study file (sha256), one whose input files changed, a
    non-empty folder that is not an optimisation folder."""
    p = Path(root)
    if (p / MANIFEST).is_file():
        store = open_store(p)
        m = store.manifest
        if m["study_sha256"] != problem.sha256:
            raise InputError(
                f"{p} holds an optimisation whose file had sha256 {m['study_sha256'][:12]}..., but {problem.path.name} now "
                f"has {problem.sha256[:12]}...: the study file changed; run it into a new --out folder"
            )
        if m.get("inputs_sha256", {}) != inputs(problem):
            raise InputError(f"{p}: a file that {problem.path.name} reads (model or record) changed since the optimisation "
                             "started; run it into a new --out folder")
        for stale in store.folder.glob(".*.tmp"):  # a batch being written when the run was killed
            stale.unlink(missing_ok=True)
        return store
    if p.exists() and (not p.is_dir() or any(p.iterdir())):
        raise InputError(f"--out {p} exists and is not an optimisation folder; choose a new folder")
    manifest = _manifest(problem)
    create_folder(p, GENERATIONS, problem.path, "optimise.toml", manifest)
    return OptimiseStore(p, manifest)


__all__ = ["KIND", "OptimiseStore", "create_or_resume", "inputs", "open_store"]
