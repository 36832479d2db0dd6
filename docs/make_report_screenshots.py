"""Regenerate the report screenshots in docs/: ``python docs/make_report_screenshots.py``.

Runs the issue's example (``sbhm simulate --model sbhm --peak-velocity 10 --headroom 0.05
--assess --out DIR --report``) in a temporary folder and photographs ``report.html`` with
headless Chromium (Debian's ``chromium``) at a desktop and at a phone width.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).parent
SHOTS = {"report_run.png": (1280, 1500), "report_run_phone.png": (390, 844)}


def main() -> None:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        sys.exit("chromium is not installed (apt-get install -y chromium)")
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run1"
        subprocess.run([sys.executable, "-m", "sbhm", "simulate", "--model", "sbhm", "--peak-velocity", "10",
                        "--headroom", "0.05", "--assess", "--out", str(run), "--report"], check=True, stdout=subprocess.DEVNULL)
        for name, (w, h) in SHOTS.items():
            subprocess.run([chromium, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
                            f"--user-data-dir={tmp}/profile", f"--window-size={w},{h}", f"--screenshot={HERE / name}",
                            (run / "report.html").as_uri()], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            print("wrote", HERE / name)


if __name__ == "__main__":
    main()
