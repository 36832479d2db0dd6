"""Regenerate the report screenshots in docs/: ``python docs/make_report_screenshots.py``.

1. The run report of the issue's example (``sbhm simulate --model sbhm --peak-velocity 10
   --headroom 0.05 --assess --out DIR --report``).
2. A study report of a 27-run grid computed here with ``sbhm.simulate`` and ``sbhm.assess``
   (peak velocity x seat damping x headroom), written in the study-folder layout of
   docs/report.md (``results.parquet`` and ``study.toml``), then ``sbhm report DIR``.

Each page is photographed with headless Chromium (Debian's ``chromium``).
"""

from __future__ import annotations

import itertools
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).parent
RUN_SHOTS = {"report_run.png": (1280, 1500), "report_run_phone.png": (390, 844)}
STUDY_SHOTS = {"report_study.png": (1280, 2550)}
STUDY_TOML = """[study]
name = "seat-damping-headroom"
duration = 0.5
[model]
name = "sbhm"
[excitation]
kind = "upthrow"
peak_velocity = [5.0, 7.5, 10.0]
[parameters]
"seat.damping" = [1000.0, 2000.0, 4000.0]
"roof.headroom" = [0.03, 0.05, 0.08]
"""


def study_results() -> Any:
    """One row per run of the grid, in the results.parquet layout of docs/report.md."""
    import pandas as pd

    import sbhm
    from sbhm.assessment import assess

    rows = []
    grid = itertools.product([5.0, 7.5, 10.0], [1000.0, 2000.0, 4000.0], [0.03, 0.05, 0.08])
    for run, (v, c, h) in enumerate(grid):
        model = sbhm.load_model("sbhm", seat=sbhm.Seat(damping=c), headroom=h)
        res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=v), duration=0.5)
        row: dict[str, Any] = {"run": run, "excitation.peak_velocity": v, "seat.damping": c, "roof.headroom": h}
        for kind in ("sections", "elements"):
            for name, peak in res.peaks(kind).items():  # type: ignore[arg-type]
                row[f"{name}.max_compression_N"] = peak.max_compression_N
                row[f"{name}.t_max_compression_s"] = peak.t_max_compression_s
                row[f"{name}.max_tension_N"] = peak.max_tension_N
        for name, crit in assess(res).criteria.items():
            row.update({f"criteria.{name}.value": crit.value, f"criteria.{name}.limit": crit.limit,
                        f"criteria.{name}.passed": crit.passed, f"criteria.{name}.margin": crit.margin})
        row["status"] = "ok"
        rows.append(row)
        print(f"run {run}: v = {v:g} m/s, seat damping {c:g} N s/m, headroom {h * 1e3:g} mm", flush=True)
    return pd.DataFrame(rows)


def shoot(chromium: str, page: Path, shots: dict[str, tuple[int, int]], profile: Path) -> None:
    for name, (w, h) in shots.items():
        subprocess.run([chromium, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", f"--user-data-dir={profile}",
                        f"--window-size={w},{h}", f"--screenshot={HERE / name}", page.as_uri()],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        print("wrote", HERE / name)


def main() -> None:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        sys.exit("chromium is not installed (apt-get install -y chromium)")
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run1"
        subprocess.run([sys.executable, "-m", "sbhm", "simulate", "--model", "sbhm", "--peak-velocity", "10",
                        "--headroom", "0.05", "--assess", "--out", str(run), "--report"], check=True, stdout=subprocess.DEVNULL)
        shoot(chromium, run / "report.html", RUN_SHOTS, Path(tmp) / "profile")
        study = Path(tmp) / "study"
        study.mkdir()
        study_results().to_parquet(study / "results.parquet")
        (study / "study.toml").write_text(STUDY_TOML)
        subprocess.run([sys.executable, "-m", "sbhm", "report", str(study)], check=True, stdout=subprocess.DEVNULL)
        shoot(chromium, study / "report.html", STUDY_SHOTS, Path(tmp) / "profile")


if __name__ == "__main__":
    main()
