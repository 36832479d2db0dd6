"""The study folder: a manifest, finished chunks written atomically, and the results.

Layout of ``DIR`` (docs/studies.md):

* ``study.toml`` — a copy of the study file;
* ``manifest.json`` — the study file's sha256 (and that of every file it reads), the
  number of runs, the chunk size and the axes;
* ``chunks/chunk-NNNNNN.parquet`` — one per finished chunk of runs. A chunk is written
  to a temporary file in the same folder, flushed to disk, then renamed into place
  (an atomic rename): a chunk file exists complete or not at all, and only then counts
  as done. A ``kill -9`` at any moment loses at most the chunks being computed;
* ``results.parquet`` — every run in run order, streamed from the chunks (one row group
  per chunk, so memory does not grow with the number of runs) when all are done.

A folder whose study file changed (another sha256) is refused: results of two
different studies never mix.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from sbhm.errors import InputError
from sbhm.studies.spec import Study

if TYPE_CHECKING:  # pragma: no cover
    import xarray

FORMAT = 1
MANIFEST = "manifest.json"
RESULTS = "results.parquet"
CHUNKS = "chunks"
#: the chunk size when none is given: a chunk costs about as much as two runs of its
#: own (models, frames, a file), so chunks hold 64 runs or more (up to 1 000, about a
#: hundredth of a large study); a small study still gets at least 4 chunks
MIN_CHUNK, MAX_CHUNK, TARGET_CHUNKS, MIN_CHUNKS = 64, 1000, 100, 4


def default_chunk(runs: int) -> int:
    """Runs per chunk for ``runs`` runs when ``--chunk`` is not given (depends on
    ``runs`` only, so every machine cuts a study the same way)."""
    small = -(-runs // MIN_CHUNKS)
    return max(1, min(runs, max(min(MIN_CHUNK, small), min(MAX_CHUNK, -(-runs // TARGET_CHUNKS)))))


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: Path, write: Any) -> None:
    """Call ``write(tmp_path)``, flush the file to disk, then rename it to ``path``."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give what open() would
        write(Path(tmp))
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def create_folder(root: Path, subfolder: str, study_file: Path, copy_name: str, manifest: dict[str, Any]) -> None:
    """Create ``root`` at once with ``subfolder``, a copy of ``study_file`` named
    ``copy_name`` and ``MANIFEST``: built in a hidden sibling folder, then renamed, so the
    folder appears complete with its manifest, or not at all."""
    root.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{root.name}.", dir=root.parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700; give what mkdir would
        (tmp / subfolder).mkdir()
        shutil.copyfile(study_file, tmp / copy_name)
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        os.replace(tmp, root)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _fsync_dir(root.parent)


@dataclass(frozen=True)
class StudyStore:
    """An opened study folder."""

    root: Path
    manifest: dict[str, Any]

    @property
    def runs(self) -> int:
        return int(self.manifest["runs"])

    @property
    def chunk(self) -> int:
        return int(self.manifest["chunk"])

    @property
    def chunks(self) -> int:
        return -(-self.runs // self.chunk)

    def bounds(self, c: int) -> tuple[int, int]:
        """Runs ``start .. stop - 1`` of chunk ``c``."""
        return c * self.chunk, min((c + 1) * self.chunk, self.runs)

    def chunk_path(self, c: int) -> Path:
        return self.root / CHUNKS / f"chunk-{c:06d}.parquet"

    def finished(self) -> list[int]:
        return [c for c in range(self.chunks) if self.chunk_path(c).is_file()]

    def pending(self) -> list[int]:
        return [c for c in range(self.chunks) if not self.chunk_path(c).is_file()]

    @property
    def complete(self) -> bool:
        return (self.root / RESULTS).is_file()

    def write_chunk(self, c: int, frame: pd.DataFrame) -> None:
        """Write chunk ``c`` atomically; from the rename on, it is done."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        start, stop = self.bounds(c)
        if list(frame["run"]) != list(range(start, stop)):
            raise RuntimeError(f"chunk {c} must hold runs {start}..{stop - 1}")  # pragma: no cover
        table = pa.Table.from_pandas(frame, preserve_index=False)
        atomic_write(self.chunk_path(c), lambda p: pq.write_table(table, p))

    def finish(self) -> Path:
        """Stream every chunk, in run order, into ``results.parquet`` (atomically)."""
        import pyarrow.parquet as pq

        if self.pending():
            raise InputError(f"{self.root}: {len(self.pending())} of {self.chunks} chunks are not done yet")
        target = self.root / RESULTS

        def write(tmp: Path) -> None:
            schema = pq.read_schema(self.chunk_path(0))
            with pq.ParquetWriter(tmp, schema) as writer:
                for c in range(self.chunks):
                    writer.write_table(pq.read_table(self.chunk_path(c)).cast(schema))

        atomic_write(target, write)
        return target

    def read_chunks(self, chunks: Sequence[int], columns: Sequence[str] | None = None) -> pd.DataFrame:
        """The rows of finished ``chunks`` (only ``columns``, when given), in order."""
        frames = [pd.read_parquet(self.chunk_path(c), columns=list(columns) if columns else None) for c in chunks]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _manifest(study: Study, runs: int, chunk: int, columns: Sequence[str], layout: dict[str, Any]) -> dict[str, Any]:
    from sbhm import __version__

    return {
        "format": FORMAT,
        "study": study.name,
        "study_file": study.path.name,
        "study_path": str(study.path),
        "study_sha256": study.sha256,
        "inputs_sha256": dict(sorted(study.inputs.items())),
        "runs": runs,
        "chunk": chunk,
        "sampling": study.method,
        "axes": [a.name for a in study.axes],
        **layout,
        "columns": list(columns),
        "sbhm_version": __version__,
    }


def read_manifest(root: Path, *, folder: str, command: str, kind: str | None, fmt: int) -> dict[str, Any]:
    """The manifest of the ``folder`` (a study or optimisation folder) at ``root``, refused
    with one sentence when it is missing, unreadable, of another kind or format; ``command``
    is what creates such a folder. ``kind`` ``None``: a study folder (its manifest has none)."""
    path = root / MANIFEST
    if not path.is_file():
        raise InputError(f"{root} is not {folder} (it has no {MANIFEST}); run {command} --out {root} first")
    try:
        manifest = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise InputError(f"{path} is not a valid {'study ' if kind is None else ''}manifest") from None
    if kind is not None and manifest.get("kind") != kind:
        raise InputError(f"{root} is not {folder} (its manifest is of a {manifest.get('kind', 'study')!r} folder)")
    if manifest.get("format") != fmt:
        raise InputError(f"{path}: unknown manifest format {manifest.get('format')!r}; this sbhm reads format {fmt}")
    return manifest  # type: ignore[no-any-return]


def open_store(root: str | Path) -> StudyStore:
    """Open an existing study folder (refused when it is not one)."""
    p = Path(root)
    return StudyStore(p, read_manifest(p, folder="a study folder", command="sbhm study run FILE", kind=None, fmt=FORMAT))


def create_or_resume(root: str | Path, study: Study, runs: int, columns: Sequence[str], chunk: int | None,
                     layout: dict[str, Any] | None = None) -> StudyStore:
    """Open ``root`` for ``study``: create it, or resume it when it holds the same study.

    ``layout`` (``per_scenario``, ``ranges``: the plan's design) goes into the manifest
    for the summary.

    Refused: a folder that holds another study (its study file's sha256 differs, or a
    file it reads changed), a chunk size that differs from the folder's, a non-empty
    folder that is not a study folder.
    """
    p = Path(root)
    if chunk is not None and not (isinstance(chunk, int) and chunk >= 1):
        raise InputError(f"--chunk must be an integer >= 1 run, got {chunk!r}")
    if (p / MANIFEST).is_file():
        store = open_store(p)
        m = store.manifest
        if m["study_sha256"] != study.sha256:
            raise InputError(
                f"{p} holds a study whose file had sha256 {m['study_sha256'][:12]}..., but {study.path.name} now has "
                f"{study.sha256[:12]}...: the study file changed; run it into a new --out folder"
            )
        if m.get("inputs_sha256", {}) != dict(sorted(study.inputs.items())):
            raise InputError(f"{p}: a file that {study.path.name} reads (model or record) changed since the study started; "
                             "run it into a new --out folder")
        if chunk is not None and chunk != store.chunk:
            raise InputError(f"--chunk {chunk} differs from the chunk size {store.chunk} of {p}; leave --chunk out to resume")
        for stale in (p / CHUNKS).glob(".*.tmp"):  # a chunk being written when the run was killed
            stale.unlink(missing_ok=True)
        return store
    if p.exists() and (not p.is_dir() or any(p.iterdir())):
        raise InputError(f"--out {p} exists and is not a study folder; choose a new folder")
    size = chunk if chunk is not None else default_chunk(runs)
    manifest = _manifest(study, runs, size, columns, layout or {})
    create_folder(p, CHUNKS, study.path, "study.toml", manifest)
    return StudyStore(p, manifest)


# --------------------------------------------------------------------------- results


class StudyFrame(pd.DataFrame):
    """The results of a study: a DataFrame whose :meth:`to_xarray` gives, for a grid
    study, a Dataset over the study's axes (otherwise over ``run``)."""

    _metadata = ["study_axes", "study_sampling"]

    @property
    def _constructor(self) -> type:
        return StudyFrame

    def to_xarray(self) -> "xarray.Dataset":  # type: ignore[override]
        frame = pd.DataFrame(self)
        axes = list(getattr(self, "study_axes", None) or [])
        if getattr(self, "study_sampling", None) == "grid" and axes:
            return frame.set_index(axes).to_xarray()
        return frame.set_index("run").to_xarray()


def study_frame(frame: pd.DataFrame, axes: Sequence[str], sampling: str) -> StudyFrame:
    """``frame`` as a :class:`StudyFrame` that knows its axes."""
    out = StudyFrame(frame)
    out.study_axes = list(axes)
    out.study_sampling = sampling
    return out


def load_study(root: str | Path, *, partial: bool = False) -> StudyFrame:
    """The results of the study in folder ``root``: one row per run (docs/studies.md).

    Columns: ``run``; one per axis (``occupant``, ``excitation.<field>``, parameter
    paths); ``status`` (``ok`` or the sentence of a run that failed); peaks
    ``<section|element>.<field>`` [N, s]; ``<element>.max_compression_m`` and
    ``.max_extension_m`` [m]; ``criteria.<name>.value|limit|passed|scaled``.
    ``.to_xarray()`` gives a Dataset over the axes of a grid study.

    A study still running (or killed) is refused unless ``partial=True``, which returns
    the runs of the finished chunks.
    """
    store = open_store(root)
    if store.complete:
        frame = pd.read_parquet(store.root / RESULTS)
    elif partial:
        frame = store.read_chunks(store.finished())
    else:
        raise InputError(f"{store.root}: the study is not finished ({len(store.finished())} of {store.chunks} chunks done); "
                         "run it again to resume, or pass partial=True")
    return study_frame(frame, store.manifest["axes"], store.manifest["sampling"])


__all__ = ["StudyFrame", "StudyStore", "atomic_write", "create_or_resume", "default_chunk", "load_study", "open_store", "study_frame"]
