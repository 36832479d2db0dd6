"""Base-motion records read from files, and the notes that say which units were assumed.

The excitation grammar (:mod:`sbhm.excitation_spec`) reads a record through the one CSV
reader (:func:`sbhm.io.read_csv`); the notes of the columns whose unit was assumed (no
unit in the header, none given) are what the commands print with their report."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.excitation_spec import ExcitationSpec


def record_spec(path: Path, quantity: str, column: Optional[str], unit: Optional[str], *, what: str) -> "ExcitationSpec":
    """The excitation of a measured record: ``csv:FILE`` of the grammar, with its options."""
    from sbhm import excitation_spec

    table: dict[str, Any] = {"kind": "csv", "file": str(path), "quantity": quantity, "column": column, "unit": unit}
    return excitation_spec.parse(table, what=what)


def assumed_units(spec: "ExcitationSpec") -> tuple[str, ...]:
    """For a record read from a file: one note per column whose unit was assumed (no
    unit in its header, none given), as :meth:`sbhm.io.CsvTable.notes` words it."""
    from sbhm.io import read_csv

    if spec.kind not in ("table", "csv"):
        return ()
    p = spec.params
    quantity = str(p.get("quantity", "acceleration" if spec.kind == "csv" else "velocity"))
    column = str(p["column"]) if "column" in p else None
    unit = str(p["unit"]) if "unit" in p else None
    notes: list[str] = []
    for path in spec.files:  # read again for its notes: the spec keeps only the excitation
        notes += read_csv(path, quantity, columns=column, units=unit, single=True).notes()
    return tuple(notes)


__all__ = ["assumed_units", "record_spec"]
