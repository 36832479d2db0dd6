"""Regenerate the model-versus-published tables of docs/validation.md.

    python docs/make_validation.py           # rewrite the tables between the markers
    python docs/make_validation.py --check   # exit 1 if docs/validation.md is out of date
    python docs/make_validation.py --refit   # repeat the fit of sbhm-yoganandan-2021, print its tables

The public anchor (docs/data/yoganandan2021): three vertical seat pulses of one velocity
change (50, 100, 200 ms) with the peak T12–L1 disc force of a human body finite-element
model. Each pulse is the base motion: for Boileau–Rakheja and Wan–Schimmels in their
published form (the base is the seat surface), for the SBHM sets under the seat mount (the
base is the cab floor, the seat DOF between). The model's number is the ``lumbar`` section's
largest compression (the cut between the pelvis and the torso above it), over the pulse and
0.25 s after it, with :func:`sbhm.simulate`'s default solver.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

import sbhm
from sbhm.calibration import TargetCase, fit
from sbhm.calibration.bounds import least_peak_force
from sbhm.calibration.parametrisation import table_of, with_table
from sbhm.elements import TabulatedStiffness
from sbhm.excitation_spec import parse
from sbhm.library import sbhm_yoganandan_2021 as anchor

HERE = Path(__file__).resolve().parent
DATA = HERE / "data" / "yoganandan2021"
DOC = HERE / "validation.md"
MODELS = ("boileau-rakheja-1998", "wan-schimmels-1995", "sbhm", "sbhm-yoganandan-2021")
#: the seat-to-torso travels [m] of the bound table
TRAVELS = (0.05, 0.1, 0.2)


def pulses() -> list[tuple[str, Any, float, float]]:
    """(file, excitation, published T12-L1 force [N], window [s]) of each pulse."""
    return [(f, parse(f"csv:{DATA / f},quantity=acceleration").excitation, target, window)
            for f, target, window in anchor.TARGETS]


def target_cases() -> list[TargetCase]:
    """The three peak-target cases of the fit (the lumbar section's largest compression)."""
    return [TargetCase(f.removesuffix(".csv"), e, {"lumbar.max_compression_N": target}, window,
                       f"csv:{f},quantity=acceleration") for f, e, target, window in pulses()]


def lumbar_mass(model: sbhm.Model) -> float:
    """Mass [kg] above the lumbar section (the torso and head the lumbar element carries)."""
    return sum(model.node(n).mass for n in ("lower_torso", "upper_torso", "head"))


def comparison() -> list[dict[str, Any]]:
    """Per pulse: the published force and each model's lumbar peak [N] with its time [s]."""
    import warnings

    rows = []
    models = {name: sbhm.load_model(name) for name in MODELS}
    for f, e, target, window in pulses():
        row: dict[str, Any] = {"pulse": f, "target": target}
        for name, m in models.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the record ends before the window: the base moves on at 12.5 m/s
                peak = sbhm.simulate(m, e, duration=window, output_dt=None).peaks()["lumbar"]
            row[name] = (peak.max_compression_N, peak.t_max_compression_s)
        rows.append(row)
    return rows


def bounds() -> list[dict[Any, Any]]:
    """Per pulse: the least lumbar peak [N] any SBHM table set can have, for each travel."""
    mass = lumbar_mass(sbhm.load_model("sbhm"))
    return [{"pulse": f, "target": target, **{d: least_peak_force(e, mass, d, 0.6) for d in TRAVELS}}
            for f, e, target, _ in pulses()]


def tables() -> str:
    """The Markdown of both tables."""
    label = {"boileau-rakheja-1998": "Boileau–Rakheja", "wan-schimmels-1995": "Wan–Schimmels", "sbhm": "SBHM default",
             "sbhm-yoganandan-2021": "SBHM, Yoganandan fit"}
    lines = ["| pulse | published T12–L1 | " + " | ".join(label[m] for m in MODELS) + " |",
             "|---|---|" + "---|" * len(MODELS)]
    for r in comparison():
        cells = [f"{r[m][0]:,.0f} N ({r[m][0] / r['target']:.2f}×) at {r[m][1] * 1e3:.0f} ms".replace(",", " ") for m in MODELS]
        lines.append(f"| {r['pulse'].removesuffix('ms.csv').removeprefix('pulse_')} ms | {r['target']:,.0f} N | ".replace(",", " ")
                     + " | ".join(cells) + " |")
    lines += ["", "<!-- bound -->", "",
              "| pulse | published T12–L1 | " + " | ".join(f"least peak, travel ≤ {d * 1e3:.0f} mm" for d in TRAVELS) + " |",
              "|---|---|" + "---|" * len(TRAVELS)]
    for b in bounds():
        cells = [f"{b[d]:,.0f} N ({b[d] / b['target']:.2f}×)".replace(",", " ") for d in TRAVELS]
        lines.append(f"| {b['pulse'].removesuffix('ms.csv').removeprefix('pulse_')} ms | {b['target']:,.0f} N | ".replace(",", " ")
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def rewrite(text: str, block: str) -> str:
    """``text`` with the part between the table markers replaced by ``block``."""
    start, end = "<!-- tables:start -->", "<!-- tables:end -->"
    a, b = text.index(start) + len(start), text.index(end)
    return text[:a] + "\n" + block + "\n" + text[b:]


def soft_start() -> sbhm.Model:
    """The start of the fit: the default SBHM with its buttock and lumbar tables linear (the
    Boileau–Rakheja stiffness, 0.1 % softer per knot so that the knots are no part of the
    linear range) on ten knots spaced geometrically from the end of the linear range to 0.3 m."""
    model = sbhm.load_model("sbhm")
    for name in ("buttock", "lumbar"):
        spring = table_of(model, name)
        assert isinstance(spring, TabulatedStiffness)
        xs, ks = list(spring.deflection[:-3]), list(spring.stiffness[:-3])  # up to delta_L
        new = list(np.geomspace(xs[-1], 0.3, 11)[1:])
        table = TabulatedStiffness(tuple(xs + new), tuple(ks + [ks[-1] * 0.999 ** (i + 1) for i in range(10)]))
        model = with_table(model, name, table)
    return model


def refit() -> Any:
    """Repeat the fit of sbhm-yoganandan-2021 (its module docstring) and return the Calibration."""
    return fit(soft_start(), target_cases(), elements=["buttock", "lumbar"], damping=["buttock", "lumbar"],
               knots="table", max_evaluations=500)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/validation.md is out of date")
    parser.add_argument("--refit", action="store_true", help="repeat the fit of sbhm-yoganandan-2021 and print its tables")
    args = parser.parse_args(argv)
    if args.refit:
        cal = refit()
        print(cal.message)
        for name in ("buttock", "lumbar"):
            spring = table_of(cal.model, name)
            print(name, {"deflection": spring.deflection, "stiffness": spring.ordinates,
                         "damping": getattr(cal.model.element(name).law, "damping")})
        return 0
    text = DOC.read_text()
    new = rewrite(text, tables())
    if args.check:
        if new != text:
            print("docs/validation.md is out of date: run python docs/make_validation.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(new)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
