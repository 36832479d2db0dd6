"""Study measurements (plain script): the study path against simulate_batch, a large
study's throughput and memory, and Dask against local.

    PYTHONPATH=src python benchmarks/study.py [--runs N] [--large N] [--duration S] [--solver adaptive|euler|rk4]

* overhead: the same N runs (SBHM, 0.5 s window, upthrow 7.5 m/s, seat-base damping
  varied) through ``simulate_batch`` on ``model_variants`` directly, and through the
  study's chunk function (:func:`sbhm.studies.runner.compute_chunk`) with section peaks
  only (``outputs.elements = false``) and with element peaks and deflection ranges
  (the default; the batch's own columns, docs/studies.md); ``--rounds`` interleaved
  rounds (the order of the cases reversed every other round), best and median, ms per
  run, wall time and CPU time of the process.
* large: ``sbhm study run`` of a grid of ``--large`` runs (occupants x velocities x
  dampings) in a fresh process, at two sizes (``--large`` and a quarter of it): wall
  time of the study, runs/s, the peak resident set of the process (so it includes
  Python, numpy, numba and the loaded kernel) and the CPU time of the whole process
  (all threads; less sensitive to other load on the machine than the wall time).
* dask: the same study of ``--runs`` runs locally and on a ``LocalCluster`` of 2
  worker processes (1 thread each), in fresh processes: wall time of the run itself and
  of the whole command (cluster start included).

Nothing here is a test; the figures go into the README by hand, with the machine.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

STUDY = """\
[study]
name = "bench"
solver = "{solver}"
duration = {duration}
[model]
name = "sbhm"
[occupants]
presets = ["5F", "50M", "95M"]
[excitation]
kind = "upthrow"
peak_velocity = {{ low = 5.0, high = 10.0, num = {n_v} }}
[parameters]
"elements.seat_base.law.damping" = {{ low = 1000.0, high = 4000.0, num = {n_c} }}
[outputs]
elements = {elements}
"""

WORKER = r"""
import json, resource, sys, time
from sbhm.studies.runner import run_study
from sbhm.studies.spec import read_study_file
args = json.loads(sys.argv[1])
study = read_study_file(args["file"])
t = time.perf_counter()
store = run_study(study, args["out"], scheduler=args["scheduler"], workers=args.get("workers"), chunk=args.get("chunk"))
wall = time.perf_counter() - t
use = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"wall": wall, "runs": store.runs, "rss_mib": use.ru_maxrss / 1024, "cpu": use.ru_utime + use.ru_stime}))
"""


def _study_file(folder: Path, runs: int, duration: float, solver: str, elements: bool = True) -> Path:
    n_v = 10
    n_c = max(1, round(runs / (3 * n_v)))
    path = folder / f"study-{runs}-{int(elements)}-{solver}.toml"
    text = STUDY.format(solver=solver, duration=duration, n_v=n_v, n_c=n_c, elements=str(elements).lower())
    if n_c == 1:  # a single damping: a number, not a grid of one point
        text = text.replace("{ low = 1000.0, high = 4000.0, num = 1 }", "2000.0")
    path.write_text(text)
    return path


def _fresh(args: dict) -> dict:  # type: ignore[type-arg]
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", WORKER, json.dumps(args)], capture_output=True, text=True, env=dict(os.environ))
    if proc.returncode != 0:
        raise SystemExit(proc.stderr)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["command_wall"] = time.perf_counter() - t
    return out


def overhead(runs: int, duration: float, solver: str, folder: Path, rounds: int = 5) -> None:
    import statistics

    import numpy as np

    import sbhm
    from sbhm.studies.runner import compute_chunk, prepare
    from sbhm.studies.spec import read_study_file

    model = sbhm.load_model("sbhm")
    damping = np.linspace(1000.0, 4000.0, runs)
    exc = sbhm.upthrow(7.5)
    path = folder / "overhead.toml"
    text = (f'[study]\nsolver = "{solver}"\nduration = {duration}\n[model]\nname = "sbhm"\n[excitation]\nkind = "upthrow"\n'
            f'peak_velocity = 7.5\n[parameters]\n"elements.seat_base.law.damping" = {{ low = 1000.0, high = 4000.0, num = {runs} }}\n')
    path.write_text(text + "[outputs]\nelements = false\n")
    bare = prepare(read_study_file(path))
    path.write_text(text)
    full = prepare(read_study_file(path))

    def batch() -> None:
        sbhm.simulate_batch(sbhm.model_variants(model, {"seat_base.damping": damping}), exc, duration=duration,
                            solver=solver)  # type: ignore[arg-type]

    cases = {"simulate_batch(model_variants)": batch,
             "study chunk, section peaks only": lambda: compute_chunk(bare, 0, runs),
             "study chunk, + element peaks and deflections": lambda: compute_chunk(full, 0, runs)}
    for f in cases.values():  # warm: compile or load the kernel
        f()
    wall: dict[str, list[float]] = {name: [] for name in cases}
    cpu: dict[str, list[float]] = {name: [] for name in cases}
    for k in range(rounds):  # interleaved rounds, every other one in reverse order
        for name, f in (list(cases.items()) if k % 2 == 0 else list(cases.items())[::-1]):
            c, t = time.process_time(), time.perf_counter()
            f()
            wall[name].append(time.perf_counter() - t)
            cpu[name].append(time.process_time() - c)
    base = "simulate_batch(model_variants)"
    print(f"overhead: {runs} runs, SBHM, {duration:g} s window, {solver}, upthrow 7.5 m/s, seat-base damping varied;")
    print(f"  wall time and CPU time of this process (all threads), {rounds} interleaved rounds: best | median, ms/run (ratio)")
    for name in cases:
        parts = []
        for what, data in (("wall", wall), ("cpu", cpu)):
            b, m = min(data[name]), statistics.median(data[name])
            rb, rm = b / min(data[base]), m / statistics.median(data[base])
            parts.append(f"{what} {b / runs * 1e3:6.3f} (x{rb:.3f}) | {m / runs * 1e3:6.3f} (x{rm:.3f})")
        print(f"  {name:46s} " + "   ".join(parts))


def large(runs: int, duration: float, solver: str, folder: Path) -> None:
    print(f"large: grid studies (3 occupants x 10 velocities x dampings), SBHM, {duration:g} s window, {solver}, local, fresh process")
    rows = []
    for n in (max(30, runs // 4), runs):
        path = _study_file(folder, n, duration, solver)
        out = _fresh({"file": str(path), "out": str(folder / f"large-{n}"), "scheduler": "local"})
        rows.append(out)
        print(f"  {out['runs']:7d} runs: {out['wall']:8.2f} s  {out['runs'] / out['wall']:8.1f} runs/s  peak RSS {out['rss_mib']:7.1f} MiB"
              f"  CPU {out['cpu']:8.1f} s ({out['cpu'] / out['runs'] * 1e3:.2f} ms/run, the whole process)")
    (a, b) = rows
    print(f"  marginal rate between the two: {(b['runs'] - a['runs']) / (b['wall'] - a['wall']):.1f} runs/s "
          "(the fixed cost of the first chunk -- kernel load, models -- taken out)")


def dask(runs: int, duration: float, solver: str, folder: Path) -> None:
    import logging

    from distributed import LocalCluster

    from sbhm.studies.runner import run_study
    from sbhm.studies.spec import read_study_file

    path = _study_file(folder, runs, duration, solver)
    warm = _study_file(folder, 30, 0.01, solver)
    n = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"dask: the same {runs}-run study locally and on a LocalCluster of 2 worker processes x 1 thread ({n} cores here),")
    print("  each after a warm-up study that loads the kernel (steady throughput; cold starts below)")
    run_study(read_study_file(warm), folder / "warm-local")
    t = time.perf_counter()
    run_study(read_study_file(path), folder / "local")
    local = time.perf_counter() - t
    t = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        start = time.perf_counter() - t
        run_study(read_study_file(warm), folder / "warm-dask", scheduler="dask", address=cluster.scheduler_address)
        t = time.perf_counter()
        run_study(read_study_file(path), folder / "dask", scheduler="dask", address=cluster.scheduler_address)
        remote = time.perf_counter() - t
    print(f"  local            {local:7.2f} s  {runs / local:7.1f} runs/s")
    print(f"  dask, 2 workers  {remote:7.2f} s  {runs / remote:7.1f} runs/s   (cluster start {start:.1f} s)")
    print(f"  dask / local throughput: {local / remote:.2f}")
    cold_local = _fresh({"file": str(path), "out": str(folder / "cold-local"), "scheduler": "local"})
    cold_dask = _fresh({"file": str(path), "out": str(folder / "cold-dask"), "scheduler": "dask", "workers": 2})
    print(f"  cold, fresh process: local {cold_local['command_wall']:.1f} s, dask --workers 2 {cold_dask['command_wall']:.1f} s "
          "(interpreter, imports, kernel load and cluster start included)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=300, help="runs of the overhead and dask cases")
    parser.add_argument("--large", type=int, default=3000, help="runs of the large study")
    parser.add_argument("--duration", type=float, default=0.5, help="window [s]")
    parser.add_argument("--solver", default="adaptive", choices=["adaptive", "euler", "rk4"])
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds of the overhead case")
    parser.add_argument("--cases", default="overhead,large,dask", help="comma-separated subset of overhead, large, dask")
    args = parser.parse_args()
    Case = Callable[[int, float, str, Path], None]
    cases: dict[str, tuple[Case, int]] = {
        "overhead": (functools.partial(overhead, rounds=args.rounds), args.runs), "large": (large, args.large),
        "dask": (dask, args.runs)}
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start")
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.cases.split(","):
            f, runs = cases[name.strip()]
            f(runs, args.duration, args.solver, Path(tmp))
            load = os.getloadavg()
            print(f"  (load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} after {name.strip()})")


if __name__ == "__main__":
    main()
