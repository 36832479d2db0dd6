"""Optimisation measurements (plain script): ``sbhm optimise examples/absorber.toml`` end to
end, and the evaluation rate of its batches.

    PYTHONPATH=src python benchmarks/optimise.py [--file examples/absorber.toml] [--repeat 1]

* end to end: ``sbhm optimise FILE --out TMP --json --quiet`` in a fresh process (Python
  start, imports, the cached kernel loaded, the baseline, every generation, the outputs
  and figures, the DRI re-simulations of the verdicts): wall time, designs evaluated,
  runs (designs x scenarios), and designs/s and runs/s over the whole command;
* batches: in this process, the same problem's evaluator on one batch of ``P`` designs
  (P = the DE population), best of 3 after one warm-up: seconds per batch, designs/s and
  runs/s of the evaluation alone (model building, static equilibria and the one
  ``simulate_batch`` call).

Nothing here is a test; the figures go into the README by hand, with the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def end_to_end(file: Path) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "sbhm", "optimise", str(file), "--out", str(Path(tmp) / "out"), "--json",
                               "--quiet"], env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode not in (0, 1):
            raise SystemExit(done.stderr)
        out = json.loads(done.stdout)
    runs = out["history"][-1]["runs"]
    return {"wall_s": wall, "designs": out["evaluations"], "runs": runs, "designs_per_s": out["evaluations"] / wall,
            "runs_per_s": runs / wall, "feasible": out["best"]["feasible"], "objective": out["best"]["objective"]}


def batches(file: Path) -> dict[str, float]:
    import numpy as np

    from sbhm.optimise.evaluate import Evaluator
    from sbhm.optimise.spec import read_problem

    problem = read_problem(file)
    ev = Evaluator(problem)
    n = (problem.table.population or 15) * len(problem.variables)
    rng = np.random.default_rng(0)
    low, high = np.array(problem.bounds).T
    X = low + rng.random((n, len(low))) * (high - low)
    ev.run(X)  # warm-up: the kernel loaded
    best = min(_timed(ev, X) for _ in range(3))
    runs = n * ev.scenarios.count
    return {"designs": n, "scenarios": ev.scenarios.count, "s_per_batch": best, "designs_per_s": n / best, "runs_per_s": runs / best}


def _timed(ev, X) -> float:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    ev.run(X)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--file", type=Path, default=ROOT / "examples" / "absorber.toml")
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores; file {args.file}")
    for i in range(args.repeat):
        e = end_to_end(args.file)
        print(f"end to end #{i + 1}: {e['wall_s']:.1f} s, {e['designs']} designs, {e['runs']} runs: "
              f"{e['designs_per_s']:.2f} designs/s, {e['runs_per_s']:.1f} runs/s (feasible {e['feasible']}, "
              f"objective {e['objective']:.4g})")
    b = batches(args.file)
    print(f"one batch of {b['designs']} designs x {b['scenarios']} scenarios: {b['s_per_batch']:.2f} s "
          f"({b['designs_per_s']:.1f} designs/s, {b['runs_per_s']:.0f} runs/s)")


if __name__ == "__main__":
    main()
