"""``sbhm assess``: a measured channel judged against the injury criteria, and the
criteria table that ``simulate --assess`` prints too (README.md, "Injury criteria").

The channel is read by the one CSV reader (:func:`sbhm.io.read_csv`): its unit comes from
the header (``head [g]``, ``lumbar (kN)``, ``lumbar_kN``) or from ``--unit``, and a header
unit that contradicts ``--unit`` is an error; a column with neither is read in SI and the
report says so."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from sbhm.cli.options import AssessOptions, ChannelKind
from sbhm.cli.output import check_folder, console, json_writer, png_writer, print_json, print_notes, report_written, write_folder

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.assessment import Assessment


def assess_command(
    input_file: Path = typer.Option(
        ..., "--input", metavar="FILE",
        help="Measured record CSV: first column time [s] (uniform sampling; or a unit in its header, e.g. time [ms]), "
        "then channels with a header row.",
    ),
    column: Optional[str] = typer.Option(
        None, "--column", metavar="NAME", help="The channel's column name, without its unit (needed when the file has several)."
    ),
    kind: ChannelKind = typer.Option(
        ..., "--kind",
        help="acceleration (upward, gravity excluded: DRI, HIC) or force (compression positive: lumbar and neck limits).",
    ),
    unit: Optional[str] = typer.Option(
        None, "--unit", metavar="UNIT",
        help="The channel's unit when its header has none: m/s2 (default) or g for an acceleration; N (default), kN or lbf "
        "for a force. A header unit, e.g. head [g], is read from the file; a --unit that contradicts it is an error.",
    ),
    criterion: Optional[list[str]] = typer.Option(
        None, "--criterion", metavar="NAME",
        help="A criterion to apply (repeatable): dri, iso2631_vdv, hic15, hic36 for an acceleration; lumbar_compression, "
        "neck_tension, neck_compression for a force. Default: those of the channel's role, read from its name "
        "(head, seat; lumbar, neck: docs/criteria.md); a name with no known role needs --criterion.",
    ),
    tension_positive: bool = typer.Option(
        False, "--tension-positive", help="The force channel is tension positive (SAE J211 style): convert it."
    ),
    no_filter: bool = typer.Option(False, "--no-filter", help="Do not apply the SAE J211 channel-class filter first."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help="Write criteria.json and assessment.png into this folder."),
    as_json: bool = typer.Option(
        False, "--json", help='Print {"criteria": {...}} as JSON (notes, such as a unit assumed, go to stderr).'
    ),
) -> None:
    """Judge a measured channel against the injury criteria of what it is: HIC15/HIC36 for a head
    acceleration, DRI (and ISO 2631-1 VDV) for a seat acceleration, lumbar compression for a lumbar
    force, upper-neck tension/compression for a neck force."""
    run(AssessOptions(
        input_file=input_file, kind=kind, column=column, unit=unit, criteria=tuple(criterion or ()),
        tension_positive=tension_positive,
        no_filter=no_filter, out=out, as_json=as_json,
    ))


def run(o: AssessOptions) -> None:
    """Read the channel in SI, judge it, write and print."""
    from sbhm.assessment import CHANNEL_ROLES, assess_signal, channel_role
    from sbhm.errors import InputError
    from sbhm.io import read_csv

    o.check()
    check_folder("--out", o.out)
    table = read_csv(o.input_file, o.kind.value, columns=o.column, units=o.unit, single=True, min_rows=3, units_from="--unit")
    signal = table.signal
    values = signal.values * (-1.0 if o.tension_positive else 1.0)
    role = None if o.criteria else channel_role(signal.name, o.kind.value)
    if not o.criteria and role is None:
        roles = CHANNEL_ROLES[o.kind.value]
        raise InputError(
            f"column {signal.name!r} names no role of a {o.kind.value} ({', '.join(roles)}: docs/criteria.md); "
            f"rename it or choose with --criterion ({', '.join(c for names in roles.values() for c in names)})"
        )
    assessment = assess_signal(table.time, values, o.kind.value, role=role, criteria=o.criteria or None, filter=not o.no_filter)
    notes = table.notes()  # the units assumed for columns without one
    written = write_folder("--out", o.out, {
        "criteria.json": json_writer(assessment.to_dict()),
        "assessment.png": png_writer(assessment.plot),
    }) if o.out is not None else []
    if o.as_json:
        print_json(assessment.to_dict())
        print_notes(notes, stderr=True)
    else:
        if role is not None:  # the table shows which criteria; say why
            notes = (*notes, f"channel {signal.name!r} is judged as a {role} {o.kind.value} (its name): {', '.join(assessment.criteria)}")
        print_criteria(assessment, notes)
    report_written(written, as_json=o.as_json)


def print_criteria(assessment: "Assessment", notes: "list[str] | tuple[str, ...]" = ()) -> None:
    """The pass/fail table with margins, then the assessment's notes and ``notes``."""
    from rich.table import Table

    table = Table(show_edge=False)
    for col in ("criterion", "value", "limit", "unit", "result", "margin"):
        table.add_column(col, justify="right" if col in ("value", "limit", "margin") else "left")
    for name, c in assessment.criteria.items():
        table.add_row(name, f"{c.value:.4g}", f"{c.limit:.4g}", c.unit or "-", "pass" if c.passed else "FAIL",
                      f"{c.margin:+.1%}")
    out = console()
    out.print(table)
    out.print("margin = (limit - value) / limit; the limits' sources are in --json / criteria.json", soft_wrap=True)
    print_notes((*assessment.notes, *notes))


__all__ = ["assess_command", "print_criteria", "run"]
