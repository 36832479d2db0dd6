"""Batch and growth measurements (plain script; also called by benchmarks/run.py).

    python benchmarks/scale.py [--quick] [--runs N]

* batch: N SBHM variants (seat-base damping, head mass, lumbar table scale drawn at
  random) x 0.5 s window at dt 1e-5 s, settle static, in one simulate_batch call: wall
  time and peak memory of a fresh process.
* growth: kernel time against window length and against the number of runs (should be
  linear), and peak memory against output_dt (bounded by the stored samples).

Each memory figure is the peak resident set of a separate Python process doing only that
case, so it includes Python, numpy, numba and the loaded kernel (the baseline row).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np

WORKER = r"""
import json, resource, sys, time
import numpy as np, sbhm
case = json.loads(sys.argv[1])
model = sbhm.load_model("sbhm")
exc = sbhm.upthrow(peak_velocity=10.0)
out = {}
if case["kind"] == "baseline":
    sbhm.simulate(model, exc, duration=0.01, output_dt=None, solver="euler")
elif case["kind"] == "batch":
    n = case["runs"]
    rng = np.random.default_rng(0)
    params = {"seat_base.damping": rng.uniform(1000, 4000, n), "head.mass": rng.uniform(4.5, 6.0, n),
              "lumbar.table_scale": rng.uniform(0.8, 1.3, n)}
    warm = sbhm.model_variants(model, {k: v[:2] for k, v in params.items()})
    sbhm.simulate_batch(warm, exc, duration=0.01, solver="euler")
    t = time.perf_counter()
    table = sbhm.simulate_batch(sbhm.model_variants(model, params), exc, duration=case["window"], solver="euler")
    out["wall"] = time.perf_counter() - t
    out["rows"] = len(table)
elif case["kind"] == "series":
    sbhm.simulate(model, exc, duration=0.01, output_dt=None, solver="euler")
    res = sbhm.simulate(model, exc, duration=case["window"], output_dt=case["output_dt"], solver="euler")
    out["samples"] = int(res.time.size)
    width = res.displacement.shape[1] * 3 + res.deflection.shape[1] * 2 + res.section_force.shape[1]
    out["stored_mib"] = res.time.size * width * 8 / 2**20
out["rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""


def run_case(case: dict) -> dict:  # type: ignore[type-arg]
    proc = subprocess.run([sys.executable, "-c", WORKER, json.dumps(case)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def kernel_time(window: float, repeats: int = 7) -> float:
    """Best in-process time [s] of one SBHM run with the given window, peaks only."""
    import sbhm

    model = sbhm.load_model("sbhm")
    exc = sbhm.upthrow(peak_velocity=10.0)
    sbhm.simulate(model, exc, duration=0.01, output_dt=None, solver="euler")
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        sbhm.simulate(model, exc, duration=window, output_dt=None, solver="euler")
        best = min(best, time.perf_counter() - t)
    return best


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (about 30 s)")
    parser.add_argument("--runs", type=int, default=None, help="runs in the batch case (default 10 000; quick 500)")
    args = parser.parse_args(argv)
    runs = args.runs or (500 if args.quick else 10_000)

    base = run_case({"kind": "baseline"})
    print(f"baseline process (python + sbhm + compiled kernel loaded): peak RSS {base['rss_mib']:.0f} MiB")
    b = run_case({"kind": "batch", "runs": runs, "window": 0.5})
    print(f"batch: {runs} SBHM variants x 0.5 s (50 000 euler steps each), settle static: "
          f"{b['wall']:.2f} s wall ({b['wall'] / runs * 1e3:.2f} ms/run), peak RSS {b['rss_mib']:.0f} MiB")

    print("growth with window length (one run, peaks only):")
    windows = (0.125, 0.25, 0.5) if args.quick else (0.125, 0.25, 0.5, 1.0, 2.0)
    times = []
    for w in windows:
        times.append(kernel_time(w))
        print(f"  window {w:6.3f} s: {times[-1] * 1e3:8.2f} ms")
    steps = [w / 1e-5 for w in windows]
    slope, intercept = np.polyfit(steps, times, 1)
    worst = max(abs(t - (slope * n + intercept)) / t for n, t in zip(steps, times))
    print(f"  least-squares line: {slope * 1e9:.1f} ns per window step + {intercept * 1e3:.2f} ms; "
          f"largest deviation from it {worst:.0%} of the time")

    print("growth with the number of runs (simulate_batch, 0.1 s window):")
    for n in ((50, 100, 200) if args.quick else (250, 500, 1000, 2000)):
        r = run_case({"kind": "batch", "runs": n, "window": 0.1})
        print(f"  {n:5d} runs: {r['wall']:7.3f} s, {r['wall'] / n * 1e3:6.3f} ms/run, peak RSS {r['rss_mib']:.0f} MiB")

    print("memory with output_dt (one run, 2 s window; stored = samples x columns x 8 B):")
    for odt in (None, 1e-3, 1e-4, 1e-5):
        r = run_case({"kind": "series", "window": 2.0, "output_dt": odt})
        stored = r.get("stored_mib", 0.0)
        print(f"  output_dt {str(odt):>6}: {r['samples']:8d} samples, stored {stored:8.1f} MiB, peak RSS {r['rss_mib']:.0f} MiB")


if __name__ == "__main__":
    main()
