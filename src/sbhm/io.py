"""The one CSV reader (records, references, ride and assessment inputs) and safe file output.

A CSV file here is a time column followed by one or more signal columns:

.. code-block:: text

    # comment lines start with '#'; blank lines are skipped; a UTF-8 byte-order mark is fine
    time [ms],lumbar [kN],head.a (g),seat.a_m_s2
    0,0.416,0,0
    0.1,0.419,0.013,0.12

* **Header row** (optional): the first row that is not a comment, if its first cell is not
  a number. Without one, the columns are named ``column 2``, ``column 3``… (or by the
  caller's ``names``).
* **Units** come from the header, as ``name [unit]``, ``name (unit)`` or a suffix
  ``name_unit`` (``lumbar_kN``, ``head.a_m_s2``, ``time_ms``); a suffix counts as a unit
  only where it is a unit of the column's quantity (``seat_m`` in a force file stays a
  column named ``seat_m``). Units are those of :mod:`sbhm.units`. A unit in brackets that
  the table does not know, or that belongs to another quantity, is an error; so is a
  header unit that contradicts the caller's explicit unit. A column with no unit is read
  in the SI unit of its quantity (``s`` for the time column) and :class:`CsvColumn` records
  that the unit was *assumed*, so reports can say so (:meth:`CsvTable.notes`).
* **Values** are numbers (every cell), finite in the columns read; the time (first
  column) strictly increasing. Every problem is one :class:`~sbhm.errors.InputError`
  sentence naming the file, the line or column, and what is allowed.

:func:`read_csv` returns a :class:`CsvTable`: time [s] and the chosen columns in SI, the
unit of each as found or assumed, the path and the SHA-256 of the bytes read.
"""

from __future__ import annotations

import csv
import hashlib
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from sbhm import units as U
from sbhm.errors import InputError

#: how a column's unit was decided
UnitSource = Literal["header", "caller", "default"]

_BRACKET_RE = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
#: header suffixes (case sensitive, after an underscore) -> canonical unit: every unit
#: written without '/' and spaces, and the slash units with '_' for '/' and ' '
_SUFFIXES: dict[str, str] = {
    u.replace("/", "_").replace(" ", "_"): u for units in U.UNITS.values() for u in units
}
_MAX_SUFFIX_PARTS = max(s.count("_") + 1 for s in _SUFFIXES)


def split_header(header: str, quantity: Callable[[str], str | None] | str | None = None) -> tuple[str, str | None]:
    """``'lumbar [kN]'`` → ``('lumbar', 'kN')``; ``'head.a_m_s2'`` → ``('head.a', 'm/s2')``.

    A unit in brackets or parentheses is always taken as the unit (as written: the reader
    checks it). A suffix ``_unit`` is taken only when it is a unit of ``quantity`` (a
    quantity name, or a function from the name before the suffix to its quantity, or
    ``None`` for "unknown": then no suffix is a unit). ``'lumbar'`` → ``('lumbar', None)``.
    """
    text = str(header).strip()
    m = _BRACKET_RE.match(text)
    if m and m.group("name").strip():
        return m.group("name").strip(), m.group("unit").strip()
    parts = text.split("_")
    for k in range(min(_MAX_SUFFIX_PARTS, len(parts) - 1), 0, -1):
        suffix, name = "_".join(parts[-k:]), "_".join(parts[:-k])
        unit = _SUFFIXES.get(suffix)
        if unit is None or not name:
            continue
        q = quantity(name) if callable(quantity) else quantity
        if q is not None and unit in U.UNITS[U.quantity(q)]:
            return name, unit
    return text, None


@dataclass(frozen=True, eq=False)
class CsvColumn:
    """One column as read: ``values`` in the SI unit of ``quantity``.

    ``name`` is the column's name without its unit (or the caller's name for it);
    ``header`` the header cell as written (``"column 2"`` without a header row); ``unit``
    the canonical unit the file's numbers were in; ``unit_source`` where that unit came
    from: the ``"header"``, the ``"caller"`` (an explicit unit) or the ``"default"`` (the SI
    unit of the quantity, assumed because neither gave one).
    """

    name: str
    header: str
    quantity: str
    unit: str
    unit_source: UnitSource
    values: np.ndarray

    @property
    def assumed(self) -> bool:
        """Whether the unit was assumed (no unit in the header, none from the caller)."""
        return self.unit_source == "default"



@dataclass(frozen=True, eq=False)
class CsvTable:
    """A CSV file as read by :func:`read_csv`: ``time`` [s] and ``columns`` in SI.

    ``path`` is the file, ``sha256`` the hex SHA-256 of the bytes read (provenance),
    ``has_header`` whether the file had a header row.
    """

    path: Path
    sha256: str
    time_column: CsvColumn
    columns: tuple[CsvColumn, ...]
    has_header: bool

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return self.time_column.values

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.columns)

    def column(self, name: str) -> CsvColumn:
        for c in self.columns:
            if c.name == name:
                return c
        raise InputError(f"{self.path} was not read with a column {name!r}; it has {', '.join(self.names)}")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.column(name).values

    @property
    def signal(self) -> CsvColumn:
        """The only signal column (InputError when there are several)."""
        if len(self.columns) != 1:
            raise InputError(f"{self.path} was read with {len(self.columns)} signal columns, not one")
        return self.columns[0]

    @property
    def units(self) -> dict[str, str]:
        """Signal column name → the unit its numbers were in (found or assumed)."""
        return {c.name: c.unit for c in self.columns}

    @property
    def assumed(self) -> dict[str, str]:
        """Column name (the time column included) → unit, for every unit that was assumed."""
        return {c.name: c.unit for c in (self.time_column, *self.columns) if c.assumed}

    def notes(self) -> tuple[str, ...]:
        """One sentence per assumed unit, for reports
        (``"input.csv: column 'head' has no unit; read as m/s2 (acceleration)"``)."""
        return tuple(
            f"{self.path.name}: column {c.header!r} has no unit; read as {c.unit} ({c.quantity})"
            for c in (self.time_column, *self.columns) if c.assumed and c.unit
        )


def read_csv(
    path: str | Path,
    quantity: str | Callable[[str], str] | None,
    *,
    columns: str | Sequence[str] | Mapping[str, str] | None = None,
    units: str | Mapping[str, str] | None = None,
    names: Sequence[str] | None = None,
    single: bool = False,
    min_rows: int = 2,
    what: str = "input file",
    units_from: str = "units=",
) -> CsvTable:
    """Read a time-series CSV file (module docstring) into SI units.

    Parameters
    ----------
    path : str or Path
        The file.
    quantity : str or callable
        The quantity of every signal column (``"acceleration"``, ``"force"``…, see
        :data:`sbhm.units.UNITS`), or a function from a column's name to its quantity
        (which may raise :class:`~sbhm.errors.InputError` for a name it does not know),
        or ``None``: the quantity is not known, the signal values are returned as written,
        no suffix is a unit and a unit in the header must be an SI unit (``[N]``,
        ``[m/s2]``), since no other could be applied; ``CsvColumn.quantity`` is then the
        quantity of that unit, or ``"unknown"``.
    columns : str, sequence or mapping, optional
        The columns to read, by name (``"az"``, ``["lumbar", "cervical"]``; a name is
        the header without its unit, or the header cell as written), or a mapping from the
        name to give a column to the column (``{"lumbar": "Lumbar Fz"}``). Default: all.
    units : str or mapping, optional
        Explicit units: one unit for every signal column, or by column name (the given
        name or the file's) and ``"time"``. A unit that contradicts the header is refused.
    names : sequence of str, optional
        Names of the signal columns of a file **without** a header row (ignored when the
        file has one).
    single : bool
        Exactly one signal column is wanted: a file with several needs ``columns``.
    min_rows : int
        Fewest data rows accepted.
    what : str
        What the file is, for the messages (``"input file"``, ``"reference file"``).
    units_from : str
        Where explicit units come from, for the messages (``"units="``, ``"--unit"``).
    """
    p = Path(path)
    header, data, lines, digest = _read_rows(p, what)
    where = f"{what} {p}"
    width = data.shape[1]
    if width < 2:
        raise InputError(f"{where} needs a time column and a signal column")
    if data.shape[0] < min_rows:
        n = data.shape[0]
        raise InputError(f"{where} has {n} data row{'' if n == 1 else 's'}; at least {min_rows} samples are needed")

    def quantity_or_none(name: str) -> str | None:
        if quantity is None or isinstance(quantity, str):
            return quantity
        try:
            return quantity(name)
        except InputError:
            return None

    # (index, header cell, name, unit in the header)
    if header is not None:
        time_label = header[0]
        time_name, time_hunit = split_header(time_label, "time")
        table = [(i, header[i], *split_header(header[i], quantity_or_none)) for i in range(1, width)]
    else:
        time_label, time_name, time_hunit = "column 1", "time", None
        if names is not None and len(names) != width - 1:
            raise InputError(
                f"{where} has no header row and {width - 1} signal column{'s' if width > 2 else ''}; "
                f"name {'each' if width > 2 else 'it'} ({len(names)} name{'s' if len(names) != 1 else ''} given)"
            )
        table = [(i, f"column {i + 1}", names[i - 1] if names is not None else f"column {i + 1}", None) for i in range(1, width)]

    picked = _pick(where, header is not None, time_label, time_name, table, columns)
    if single and len(picked) > 1:
        listed = ", ".join(label for _, label, _, _, _ in picked)
        raise InputError(
            f"{where} has several signal columns ({listed}); choose one by name (column= in Python, --column on the command line)"
        )

    # explicit units
    if isinstance(units, str):
        given = {out: units for _, _, _, _, out in picked}
    else:
        given = {str(k): str(v) for k, v in (units or {}).items()}
        allowed = {"time", time_name, time_label} | {x for _, label, name, _, out in picked for x in (label, name, out)}
        unknown = sorted(set(given) - allowed)
        if unknown:
            raise InputError(f"units given for {unknown[0]!r}, which is not a column of {where}")

    def decide(label: str, name: str, hunit: str | None, keys: Sequence[str], q: str | None) -> tuple[str, UnitSource]:
        caller = next((given[k] for k in keys if k in given), None)
        if hunit is not None and caller is not None and U.canonical(hunit, f"{where}: column {label!r}") != U.canonical(
            caller, f"{units_from} for column {name!r}"
        ):
            raise InputError(f"{where}: column {name!r}: the header says {hunit!r} but {units_from} says {caller!r}")
        if hunit is not None:
            return hunit, "header"
        if caller is not None:
            return caller, "caller"
        return (U.si_unit(q) if q is not None else ""), "default"

    def column(index: int, label: str, name: str, hunit: str | None, keys: Sequence[str], q: str | None) -> CsvColumn:
        unit, source = decide(label, name, hunit, keys, q)
        raw = data[:, index]
        bad = ~np.isfinite(raw)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise InputError(f"{where} line {lines[row]}: column {label!r} must be a finite number, got {raw[row]}")
        if q is None:  # quantity not known: only a unit that needs no conversion
            if unit and U.factor(unit, U.unit_quantity(U.canonical(unit, f"{where}: column {label!r}"))) != 1.0:
                raise InputError(
                    f"{where}: column {label!r} is in {unit!r}, which cannot be applied here because the column's "
                    f"quantity is not known; write it in SI units ({', '.join(U.si_unit(k) for k in U.UNITS)})"
                )
            values = np.array(raw, dtype=float)
            values.setflags(write=False)
            return CsvColumn(name, label, U.unit_quantity(unit) if unit else "unknown", U.canonical(unit) if unit else "",
                             source, values)
        values = U.convert(raw, unit, q, f"{where}: column {name!r}")
        values.setflags(write=False)
        return CsvColumn(name, label, U.quantity(q), U.canonical(unit), source, values)

    time_col = column(0, time_label, time_name, time_hunit, ("time", time_name, time_label), "time")
    steps = np.diff(time_col.values)
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputError(
            f"{where} line {lines[row]}: time must be strictly increasing, got {data[row, 0]:g} after {data[row - 1, 0]:g} {time_col.unit}"
        )
    out_columns: list[CsvColumn] = []
    for index, label, name, hunit, out in picked:
        if any(c.name == out for c in out_columns):
            raise InputError(f"{where} has the column {out!r} twice")
        q = quantity if quantity is None or isinstance(quantity, str) else quantity(out)
        out_columns.append(column(index, label, out, hunit, (out, name, label), q))
    return CsvTable(p, digest, time_col, tuple(out_columns), header is not None)


def _pick(
    where: str,
    has_header: bool,
    time_label: str,
    time_name: str,
    table: list[tuple[int, str, str, str | None]],
    columns: str | Sequence[str] | Mapping[str, str] | None,
) -> list[tuple[int, str, str, str | None, str]]:
    """The chosen columns as (index, header cell, name, header unit, name given)."""
    if columns is None:
        return [(*row, row[2]) for row in table]
    wanted: list[tuple[str | None, str]]  # (name given, or None for the column's own; column asked for)
    if isinstance(columns, str):
        wanted = [(None, columns)]
    elif isinstance(columns, Mapping):
        wanted = [(str(k), str(v)) for k, v in columns.items()]
    else:
        wanted = [(None, str(c)) for c in columns]
    if not wanted:
        raise InputError(f"{where}: choose at least one column")
    picked = []
    for out, asked in wanted:
        if asked in (time_label, time_name) and has_header:
            raise InputError(f"{where}: {asked!r} is the time column (the first column), not a signal")
        hits = [row for row in table if row[1] == asked] or [row for row in table if row[2] == asked]
        if not hits:
            if not has_header:
                raise InputError(f"{where} has no header row, so it has no column {asked!r}")
            raise InputError(f"{where} has no column {asked!r}; its columns are {', '.join(row[1] for row in table)}")
        if len(hits) > 1:
            raise InputError(f"{where} has {len(hits)} columns named {asked!r} ({', '.join(row[1] for row in hits)}); rename one")
        picked.append((*hits[0], hits[0][2] if out is None else out))
    return picked


def _read_rows(p: Path, what: str) -> tuple[list[str] | None, np.ndarray, np.ndarray, str]:
    """(header or None, data [rows x columns], file line number of each data row, sha256)."""
    if not p.exists():
        raise InputError(f"{what} {p} does not exist")
    if not p.is_file():
        raise InputError(f"{what} {p} is not a file")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{what} {p} cannot be read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{what} {p} is not a UTF-8 text (CSV) file") from None
    numbered = [
        (number, line) for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise InputError(f"{what} {p} is empty")
    cells = [(number, [c.strip() for c in next(csv.reader([line]))]) for number, line in numbered]
    header: list[str] | None = None
    try:
        float(cells[0][1][0])
    except ValueError:
        header = cells[0][1]
        cells = cells[1:]
        repeated = next((h for h in header if header.count(h) > 1), None)
        if repeated is not None:
            raise InputError(f"{what} {p} has the column name {repeated!r} twice in its header")
    width = len(header) if header is not None else len(cells[0][1])
    rows: list[list[float]] = []
    for number, row in cells:
        if len(row) != width:
            raise InputError(f"{what} {p} line {number}: expected {width} columns, got {len(row)}")
        try:
            rows.append([float(c) for c in row])
        except ValueError:
            bad = next(c for c in row if not _is_number(c))
            raise InputError(f"{what} {p} line {number}: values must be numbers, got {bad!r}") from None
    data = np.asarray(rows, dtype=float).reshape(-1, width)
    lines = np.array([number for number, _ in cells], dtype=int)
    return header, data, lines, hashlib.sha256(raw).hexdigest()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def sha256_of(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


# --------------------------------------------------------------------------- output files


def check_output_file(path: str | Path, what: str = "output file") -> Path:
    """Refuse, before any work, an output file that cannot be written: a folder, a file in
    a folder that does not exist or is not writable, a read-only file. Returns the path."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{what} {p} is a folder; give a file name")
    parent = p.absolute().parent
    if not parent.is_dir():
        raise InputError(f"{what} {p}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{what} {p}: the folder {parent} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(f"{what} {p} exists and is not writable")
    return p


def write_text_atomic(path: str | Path, text: str, what: str = "output file") -> Path:
    """Write ``text`` to ``path`` completely or not at all (through a temporary file in
    the same folder, then a rename); errors name ``path``, never the temporary file."""
    p = check_output_file(path, what)
    tmp = p.with_name(f".{p.name}.partial")
    try:
        tmp.write_text(text)
        os.replace(tmp, p)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(f"cannot write {what} {p} ({exc.strerror or exc})") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return p


__all__ = [
    "CsvColumn",
    "CsvTable",
    "UnitSource",
    "check_output_file",
    "read_csv",
    "sha256_of",
    "split_header",
    "write_text_atomic",
]
