"""The worked example of docs/design-study.md: the absorber models of examples/, the three
optimisations, the comparison table and figure.

    python docs/make_design_study.py models     # writes examples/sbhm_*absorber.json
    python docs/make_design_study.py run        # runs the three optimisations (into $SBHM_DESIGN_STUDY)
    python docs/make_design_study.py table      # prints the table, writes docs/design_study.png

Every number comes from the project's default SBHM tables (docs/models.md) and the
project's seat, roof and absorber values; none is published.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import sbhm
from sbhm import CrushAbsorber, TabulatedAbsorber

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
WORK = Path(os.environ.get("SBHM_DESIGN_STUDY", "/tmp/sbhm-design-study"))  # the optimisation folders (not kept)
#: the seat mount's linear stiffness and damping (project seat) and the stiffest slope of its table
ELASTIC, DAMPING, BOTTOMING = 1.0e6, 2000.0, 1.2e7
STROKE = 0.15  # [m] the absorbers' own stroke: the 150 mm the cab allows (they bottom there)
CASES = {
    "fixed load": "absorber.toml",
    "two-stage": "absorber_two_stage.toml",
    "occupant-adaptive": "absorber_adaptive.toml",
}


def models() -> None:
    base = sbhm.load_model("sbhm")
    mount = base.element("seat_base")
    laws = {
        "sbhm_crush_absorber.json": CrushAbsorber(ELASTIC, 6000.0, STROKE, BOTTOMING, DAMPING),
        "sbhm_two_stage_absorber.json": TabulatedAbsorber(ELASTIC, (0.0, 0.04, 0.05, STROKE), (4000.0, 4000.0, 8000.0, 8000.0),
                                                         BOTTOMING, DAMPING),
    }
    for name, law in laws.items():
        model = base.with_element(dataclasses.replace(mount, law=law)).replace(
            name=name.removesuffix(".json"),
            description=base.description + f"; seat_base replaced by a {law.TYPE} (the project's values, docs/design-study.md)",
        )
        model.save(EXAMPLES / name)
        print(f"wrote {EXAMPLES / name}")


def run() -> None:
    from sbhm.optimise.commands import write_outputs
    from sbhm.optimise.driver import run_optimisation
    from sbhm.optimise.spec import read_problem

    WORK.mkdir(parents=True, exist_ok=True)
    for label, file in CASES.items():
        t0 = time.perf_counter()
        outcome = run_optimisation(read_problem(EXAMPLES / file), WORK / Path(file).stem)
        write_outputs(outcome)
        print(f"{label}: {len(outcome.archive.x)} designs in {time.perf_counter() - t0:.1f} s")


def table() -> None:
    rows = []
    baseline = None
    for label, file in CASES.items():
        folder = WORK / Path(file).stem
        best = json.loads((folder / "optimum.json").read_text())["best"]
        verdicts = json.loads((folder / "verdicts.json").read_text())
        baseline = baseline or verdicts["baseline"]
        rows.append((label, best, verdicts["best"]))
    assert baseline is not None
    names = ("lumbar_compression", "neck_compression", "dri")
    lines = ["| design | occupant | lumbar [kN] / limit | neck compression [kN] / limit | DRI / 17.7 | stroke used [mm] | verdict |",
             "|---|---|---|---|---|---|---|"]

    def cells(v: dict) -> list[str]:
        out = []
        for n in names:
            c = v[n]
            if n == "dri":
                out.append(f"{c['value']:.1f}")
            else:
                out.append(f"{c['value'] / 1e3:.1f} / {c['limit'] / 1e3:.2f}{'*' if c['scaled'] else ''}")
        stroke = v["stroke_m"].get("seat_base")
        out.append("-" if stroke is None else f"{stroke * 1e3:.0f}")
        out.append("pass" if v["passed"] else "fail")
        return out

    for occ, v in baseline.items():
        lines.append("| baseline (rigid mount) | " + occ + " | " + " | ".join(cells(v)) + " |")
    for label, best, v in rows:
        shown = ", ".join(f"{k.split('.law.')[-1]} = {x:.4g}" for k, x in best["variables"].items())
        for occ, vo in v.items():
            lines.append(f"| {label} ({shown}) | {occ} | " + " | ".join(cells(vo)) + " |")
    print("\n".join(lines))
    _figure(baseline, rows)


def _figure(baseline: dict, rows: list) -> None:
    from matplotlib.figure import Figure

    from sbhm.optimise.evaluate import Evaluator
    from sbhm.optimise.spec import read_problem

    fig = Figure(figsize=(10.0, 6.4), constrained_layout=True)
    top = fig.subfigures(2, 1, height_ratios=[1.0, 1.0])
    axes = top[0].subplots(1, 3)
    designs = [("baseline (rigid mount)", baseline)] + [(label, v) for label, _, v in rows]
    occupants = list(baseline)
    width = 0.8 / len(designs)
    for ax, (name, title) in zip(axes, (("lumbar_compression", "lumbar compression / limit"),
                                        ("neck_compression", "neck compression / limit"), ("dri", "DRI / 17.7"))):
        for j, (label, v) in enumerate(designs):
            values = [v[o][name]["value"] / v[o][name]["limit"] for o in occupants]
            ax.bar(np.arange(len(occupants)) + (j - (len(designs) - 1) / 2) * width, values, width, label=label)
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xticks(range(len(occupants)), occupants)
        ax.set_title(f"worst over 5-10 m/s: {title}", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=7, loc="lower right")
    # the force histories of the worst case: the 95M at 10 m/s
    lower = top[1].subplots(1, 2)
    for k, (label, file) in enumerate([("baseline (rigid mount)", "absorber.toml")] + list(CASES.items())):
        problem = read_problem(EXAMPLES / (file if k else "absorber.toml"))
        ev = Evaluator(problem)
        s = int(ev.scenarios.frame.index[(ev.scenarios.frame["occupant"] == "95M")
                                         & (ev.scenarios.frame["excitation.peak_velocity"] == 10.0)][0])
        x = None if k == 0 else np.array(list(rows[k - 1][1]["variables"].values()))
        res = sbhm.simulate(ev.model(x, s), ev.scenarios.excitations[s], duration=0.5, output_dt=1e-4)
        lower[0].plot(res.time * 1e3, res.section("lumbar") / 1e3, lw=1.0, label=label)
        lower[1].plot(res.time * 1e3, res.element("seat_base") / 1e3, lw=1.0, label=label)
    lower[0].set_ylabel("lumbar [kN]")
    lower[1].set_ylabel("seat mount / absorber force [kN]")
    for ax in lower:
        ax.set_xlabel("time [ms]")
        ax.set_xlim(0, 250)
        ax.grid(alpha=0.3)
    lower[0].set_title("95M, 10 m/s uplift, roof 100 mm above the head", fontsize=9)
    lower[1].legend(fontsize=7)
    fig.savefig(ROOT / "docs" / "design_study.png", dpi=100)
    print(f"wrote {ROOT / 'docs' / 'design_study.png'}")


if __name__ == "__main__":
    {"models": models, "run": run, "table": table}[sys.argv[1] if len(sys.argv) > 1 else "table"]()
