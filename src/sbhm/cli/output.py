"""What every command shares to print and write: the consoles, JSON on stdout, files
written whole or not at all, and the ``wrote ...`` line.

Files are written to a temporary name beside their target and moved into place only when
every file of the command has been written: a failure leaves no partial file and no
created folder (README.md, "Command line")."""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence

from rich.console import Console

from sbhm.errors import InputError

#: a writer: a function that writes one file at the path it is given
Writer = Callable[[Path], Any]


def console(stderr: bool = False) -> Console:
    """A rich console with markup off (unit brackets such as ``[N]`` print as they are).

    Off a terminal (a pipe, a file) rich would assume 80 columns and wrap the tables, so
    it is allowed 120 there."""
    stream = sys.stderr if stderr else sys.stdout
    width = None if stream.isatty() else 120
    return Console(stderr=stderr, markup=False, highlight=False, emoji=False, width=width)


def print_json(data: Any) -> None:
    """``data`` (a library object's ``to_dict()``) as indented JSON on stdout, alone."""
    sys.stdout.write(json.dumps(data, indent=2, default=float) + "\n")
    sys.stdout.flush()


def json_writer(data: Any) -> Writer:
    """A writer of ``data`` as indented JSON (the same text :func:`print_json` prints)."""

    def write(path: Path) -> None:
        path.write_text(json.dumps(data, indent=2, default=float) + "\n")

    return write


def png_writer(figure: Callable[[], Any]) -> Writer:
    """A writer of the matplotlib figure ``figure()`` builds, as PNG (Agg, 120 dpi)."""

    def write(path: Path) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        fig = figure()
        FigureCanvasAgg(fig)  # render with Agg whatever the session's default backend is
        fig.savefig(path, dpi=120, format="png")  # explicit: the path may be a temporary name

    return write


def check_folder(flag: str, out: Optional[Path]) -> None:
    """Refuse an unusable output folder before anything runs."""
    if out is None:
        return
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} {out} exists and is not a folder")
    parent = _existing_parent(out)
    if not parent.is_dir():
        raise InputError(f"{flag} {out}: {parent} is not a folder")


def _existing_parent(out: Path) -> Path:
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    return parent


def write_folder(flag: str, out: Path, writers: Mapping[str, Writer]) -> list[Path]:
    """Write each file (name -> writer) into a temporary folder beside ``out``; move them
    in only when all succeeded. On any failure nothing is left (no partial file, no
    ``out``, no parent folder that this call created)."""
    created: list[Path] = []  # missing parents we made, deepest last
    p = out.absolute().parent
    missing = []
    while not p.exists():
        missing.append(p)
        p = p.parent
    tmp: Optional[Path] = None
    names = list(writers)
    try:
        for d in reversed(missing):
            d.mkdir()
            created.append(d)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.absolute().parent))
        for name, write in writers.items():
            write(tmp / name)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it private; give it the usual mode
        if out.is_dir():
            for name in names:
                os.replace(tmp / name, out / name)
            tmp.rmdir()
        else:
            os.rename(tmp, out)
        tmp = None
    except BaseException as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                pass
        if isinstance(exc, OSError):
            raise InputError(f"cannot write {flag} {out} ({exc.strerror or exc}); nothing was written") from None
        raise
    return [out / name for name in names]


def write_files(files: Sequence[tuple[str, Path, Writer]]) -> list[Path]:
    """Write single files (flag, path, writer) each through a temporary file beside it,
    moving them into place only when all are written: complete or not at all."""
    done: list[tuple[Path, Path]] = []
    try:
        for flag, path, write in files:
            target = path.absolute()
            tmp = Path(tempfile.mkstemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)[1])
            done.append((tmp, target))
            try:
                write(tmp)
            except OSError as exc:
                raise InputError(f"cannot write {flag} {path} ({exc.strerror or exc}); nothing was written") from None
        for tmp, target in done:
            os.replace(tmp, target)
    finally:
        for tmp, _ in done:
            tmp.unlink(missing_ok=True)
    return [target for _, target in done]


def print_notes(notes: Sequence[str], *, stderr: bool = False) -> None:
    """One ``note: ...`` line per note (on stderr when stdout holds JSON)."""
    out = console(stderr=stderr)
    for note in notes:
        out.print(f"note: {note}", soft_wrap=True)


def print_warnings(warnings: Sequence[str]) -> None:
    """One ``warning: ...`` line per warning of a run, on stderr (the JSON carries them too)."""
    out = console(stderr=True)
    for text in warnings:
        out.print(f"warning: {text}", soft_wrap=True)


def report_written(paths: Sequence[Path], *, as_json: bool) -> None:
    """The ``wrote ...`` line: on stdout after a table, on stderr when stdout holds JSON."""
    if not paths:
        return
    line = "wrote " + ", ".join(str(p) for p in paths)
    if as_json:
        sys.stderr.write(line + "\n")
    else:
        console().print(line, soft_wrap=True)


__all__ = [
    "Writer",
    "check_folder",
    "console",
    "json_writer",
    "png_writer",
    "print_json",
    "print_notes",
    "report_written",
    "write_files",
    "write_folder",
]
