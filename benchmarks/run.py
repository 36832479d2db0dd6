"""Benchmarks: one SBHM paper run with sbhm against straightforward baselines.

Run as ``python benchmarks/run.py [--quick]`` (a plain script, not a test). It prints the
machine and a table ``case | sbhm [s] | baseline [s] | ratio (baseline / sbhm)``:

* **one paper run** -- SBHM, 10 m/s upthrow, explicit Euler, dt = 1e-5 s, settle 3.0 s
  then a 0.5 s window (350 000 steps), peaks only. sbhm time: best in-process
  ``sbhm.simulate`` call after a first (compiling / cache-loading) call, and the kernel
  alone (``sbhm.solvers.kernel.run_euler`` on pre-packed arrays).
* **C loop** -- ``benchmarks/sbhm_loop.c``, the same equations in plain C, compiled now
  with ``cc -O2``; fed the SBHM tables exported from ``sbhm.load_model("sbhm")``. It times
  its own loop; its peaks are compared with sbhm's. The sbhm and C timings are taken in
  alternating rounds (5 x 4 calls each), so that a slow spell of a shared machine
  affects all of them alike; each figure is the best over all rounds.
* **pure Python** -- :func:`sbhm.solvers.reference.run_euler_reference` on a shorter run,
  scaled linearly per step to 350 000 steps.
* **scipy solve_ivp** RK45 and LSODA on the window only (from the static equilibrium),
  at the loosest tolerance whose error matches that of sbhm's adaptive solver at its
  default tolerances; against sbhm adaptive on the same case.

No expected numbers are built in: everything printed is measured now.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import sbhm
from sbhm.elements import Contact, SpringDamper, TabulatedStiffness
from sbhm.solvers import kernel as K
from sbhm.solvers.packing import pack_excitation, pack_model
from sbhm.solvers.reference import accelerations, element_forces, node_index, run_euler_reference
from sbhm.solvers.static import static_equilibrium

HERE = Path(__file__).resolve().parent
DT = 1e-5  # [s] the paper's step
SETTLE = 3.0  # [s] the paper's settling
WINDOW = 0.5  # [s] the paper's window
PEAK_VELOCITY = 10.0  # [m/s]
PAPER_STEPS = int(round((SETTLE + WINDOW) / DT))

ROWS: list[tuple[str, str, str, str, str]] = []


def row(case: str, ours: float | None, base: float | None, note: str = "") -> None:
    ratio = f"{base / ours:.3g}" if ours and base else "-"
    ROWS.append((case, _s(ours), _s(base), ratio, note))


def _s(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.4g}"


def best_of(fn, n: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    best, out = math.inf, None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy

    return (
        f"machine: {platform.platform()} | {cpu} | {os.cpu_count()} logical cores | "
        f"Python {platform.python_version()} | numpy {np.__version__} | scipy {scipy.__version__} | "
        f"numba {numba.__version__}"
    )


# --------------------------------------------------------------------------- sbhm


def paper_calls(model: sbhm.Model, exc):  # type: ignore[no-untyped-def]
    """``(simulate call, kernel-only call, peak array)`` of the paper run; the first
    simulate() call (compile or cache load) is made and timed here."""
    def call() -> sbhm.Result:
        return sbhm.simulate(model, exc, duration=WINDOW, solver="euler", dt=DT, settle=SETTLE, output_dt=None)

    t0 = time.perf_counter()
    first = call()
    print(f"  first simulate() call (numba compile or cache load): {time.perf_counter() - t0:.3g} s")

    pm, pe = pack_model(model), pack_excitation(exc)
    n = len(model.node_names)
    zeros, p0 = np.zeros(n), np.zeros(len(model.elements))
    n_settle, n_window = int(round(SETTLE / DT)), int(round(WINDOW / DT))

    def kernel_call():  # type: ignore[no-untyped-def]
        return K.run_euler(
            DT, n_settle, n_window, 1, 0, pm.minv, pm.ei, pm.ep, pm.tx, pm.ty, pm.S,
            pe.code, pe.params, pe.t, pe.a, pe.s, pe.v, pe.u, zeros, zeros, p0,
        )

    assert np.array_equal(np.asarray(kernel_call()[4]), first.peak_array), "kernel-only and simulate() peaks differ"
    return call, kernel_call, first.peak_array


def interleaved(model: sbhm.Model, exc, peaks: np.ndarray, sim_call, kernel_call, rounds: int, repeats: int):  # type: ignore[no-untyped-def]
    """Best times [s] of simulate(), the kernel alone and the C loop (None without a
    compiler), measured in ``rounds`` alternating rounds of ``repeats`` calls each, so
    that a slow spell of this shared machine hits all three alike."""
    t_sim = t_kernel = t_c = math.inf
    c_peaks = None
    with tempfile.TemporaryDirectory() as tmp:
        exe = build_c_loop(Path(tmp))
        for _ in range(rounds):
            t_sim = min(t_sim, best_of(sim_call, repeats)[0])
            t_kernel = min(t_kernel, best_of(kernel_call, repeats)[0])
            if exe is not None:
                seconds, c_peaks = run_c_loop(exe, model, exc, repeats)
                t_c = min(t_c, seconds)
    if c_peaks is not None:
        compare_c_peaks(model, c_peaks, peaks)
    return t_sim, t_kernel, (t_c if exe is not None else None)


# --------------------------------------------------------------------------- C baseline


def c_input(model: sbhm.Model, exc, n_settle: int, n_window: int, repeats: int) -> str:  # type: ignore[no-untyped-def]
    """The C program's stdin: the model's tables, the upthrow knots and the run."""
    index = node_index(model)
    lines = [f"{DT!r} {n_settle} {n_window} {repeats}"]
    minv = [0.0] + [1.0 / n.mass for n in model.nodes]
    lines.append(f"{len(minv)} " + " ".join(repr(x) for x in minv))
    lines.append(str(len(model.elements)))
    for el in model.elements:
        law = el.law
        if not isinstance(law, (SpringDamper, Contact)) or not isinstance(law.spring, TabulatedStiffness):
            raise SystemExit(f"the C baseline handles stiffness-table spring-dampers and contacts, not {el.name}")
        if el.after_settle:
            raise SystemExit("the C baseline has no after-settle elements")
        kind, gap = (1, law.gap) if isinstance(law, Contact) else (0, 0.0)
        table = " ".join(f"{x!r} {k!r}" for x, k in zip(law.spring.deflection, law.spring.stiffness))
        lines.append(
            f"{index[el.lower]} {index[el.upper]} {kind} {law.damping!r} {gap!r} {len(law.spring.deflection)} {table}"
        )
    if np.any(exc.s != 0.0):
        raise SystemExit("the C baseline takes piecewise-constant base acceleration")
    lines.append(str(len(exc.t)))
    lines += [f"{t!r} {a!r}" for t, a in zip(exc.t.tolist(), exc.a.tolist())]
    n = len(model.node_names)
    lines.append(" ".join(["0.0"] * n))
    lines.append(" ".join(["0.0"] * n))
    return "\n".join(lines) + "\n"


def build_c_loop(where: Path) -> Path | None:
    """Compile benchmarks/sbhm_loop.c into ``where``; None (and a message) without a compiler."""
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        print("  C loop: skipped (no C compiler `cc` found)")
        return None
    exe = where / "sbhm_loop"
    src = HERE / "sbhm_loop.c"
    # -ffp-contract=off: no fused multiply-add, so the C loop rounds like the kernel
    # (numba does not contract either); fall back to plain -O2 if the flag is unknown
    for flags in (["-O2", "-ffp-contract=off"], ["-O2"]):
        build = subprocess.run([cc, *flags, str(src), "-o", str(exe)], capture_output=True, text=True)
        if build.returncode == 0:
            break
    else:
        print(f"  C loop: skipped (compile failed: {build.stderr.strip()[:200]})")
        return None
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[:1]
    print(f"  C loop: {cc} {' '.join(flags)} ({version[0] if version else '?'})")
    return exe


def run_c_loop(exe: Path, model: sbhm.Model, exc, repeats: int) -> tuple[float, np.ndarray]:  # type: ignore[no-untyped-def]
    """Best loop time [s] the C program measured over ``repeats`` runs, and its peaks."""
    n_settle, n_window = int(round(SETTLE / DT)), int(round(WINDOW / DT))
    run = subprocess.run(
        [str(exe)], input=c_input(model, exc, n_settle, n_window, repeats), capture_output=True, text=True, check=True
    )
    seconds = None
    c_peaks = np.zeros((5, len(model.elements)))
    for line in run.stdout.splitlines():
        parts = line.split()
        if parts[0] == "loop_seconds":
            seconds = float(parts[1])
        elif parts[0] == "peak":
            c_peaks[:, int(parts[1])] = [float(x) for x in parts[2:7]]
    if seconds is None:
        raise SystemExit(f"the C loop printed no loop_seconds line:\n{run.stdout[:500]}")
    return seconds, c_peaks


def compare_c_peaks(model: sbhm.Model, c_peaks: np.ndarray, peaks: np.ndarray) -> None:
    ne = len(model.elements)
    ours = peaks[:, :ne]
    forces = [0, 1, 3]
    rel = np.max(np.abs(c_peaks[forces] - ours[forces]) / np.maximum(np.abs(ours[forces]), 1.0))
    dtime = np.max(np.abs(c_peaks[[2, 4]] - ours[[2, 4]]))
    lumbar = [e.name for e in model.elements].index("lumbar")
    print(
        f"  C loop peak lumbar compression {c_peaks[1, lumbar]:.10g} N at {c_peaks[2, lumbar] * 1e3:.5g} ms; "
        f"sbhm {ours[1, lumbar]:.10g} N at {ours[2, lumbar] * 1e3:.5g} ms"
    )
    print(f"  C loop vs sbhm, all element peaks: max relative force difference {rel:.2e}, max time difference {dtime:.2e} s")


# --------------------------------------------------------------------------- pure Python


def python_baseline(model: sbhm.Model, exc, settle: float, window: float, peaks_check: bool) -> tuple[float, int]:  # type: ignore[no-untyped-def]
    n_settle, n_window = int(round(settle / DT)), int(round(window / DT))
    n = len(model.node_names)
    t0 = time.perf_counter()
    ref = run_euler_reference(
        model, exc, dt=DT, n_settle=n_settle, n_window=n_window, u_init=np.zeros(n), v_init=np.zeros(n)
    )
    seconds = time.perf_counter() - t0
    if peaks_check:
        res = sbhm.simulate(model, exc, duration=window, solver="euler", dt=DT, settle=settle, output_dt=None)
        rel = np.max(np.abs(ref["peaks"] - res.peak_array) / np.maximum(np.abs(res.peak_array), 1.0))
        print(f"  pure Python vs sbhm on the short run: max relative peak difference {rel:.2e}")
    return seconds, n_settle + n_window


# --------------------------------------------------------------------------- scipy


def lumbar_series(model: sbhm.Model, exc, times: np.ndarray, y: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Lumbar force [N] from free-node states ``y`` (2*dof, len(times))."""
    index = node_index(model)
    e = [el.name for el in model.elements].index("lumbar")
    nf = model.dof
    u0, v0, _ = exc.evaluate(times)
    out = np.empty(len(times))
    for j, t in enumerate(times):
        u = [float(u0[j])] + y[:nf, j].tolist()
        v = [float(v0[j])] + y[nf:, j].tolist()
        out[j] = element_forces(model, index, float(t), u, v, [0.0] * len(model.elements))[e]
    return out


def scipy_run(model: sbhm.Model, exc, method: str, rtol: float, atol: float, grid: np.ndarray):  # type: ignore[no-untyped-def]
    """solve_ivp over the window, restarted at every excitation breakpoint (where the base
    acceleration jumps); rhs from the reference code. Returns (seconds, nfev, y on grid)."""
    from scipy.integrate import solve_ivp

    index = node_index(model)
    nf = model.dof
    sets = [0.0] * len(model.elements)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        u0, v0, _ = exc.evaluate(np.asarray(t))
        u = [float(u0)] + y[:nf].tolist()
        v = [float(v0)] + y[nf:].tolist()
        acc = accelerations(model, index, element_forces(model, index, t, u, v, sets))
        return np.concatenate([y[nf:], acc])

    eq = static_equilibrium(model)
    y0 = np.concatenate([eq.u[1:], np.zeros(nf)])
    t_end = grid[-1]
    knots = sorted({0.0, t_end, *[b for b in exc.breakpoints if 0.0 < b < t_end]})
    ys, nfev = [], 0
    t0 = time.perf_counter()
    for a, b in zip(knots[:-1], knots[1:]):
        sol = solve_ivp(rhs, (a, b), y0, method=method, rtol=rtol, atol=atol, dense_output=True, max_step=1e-3)
        if not sol.success:
            raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
        pts = grid[(grid >= a) & ((grid < b) | ((b == t_end) & (grid <= b)))]
        ys.append(sol.sol(pts))
        nfev += sol.nfev
        y0 = sol.y[:, -1]
    seconds = time.perf_counter() - t0
    return seconds, nfev, np.concatenate(ys, axis=1)


def scipy_rows(model: sbhm.Model, exc, quick: bool) -> None:  # type: ignore[no-untyped-def]
    window = 0.1 if quick else WINDOW
    out_dt = 1e-4
    grid = np.round(np.arange(int(round(window / out_dt)) + 1) * out_dt, 12)
    # reference: sbhm adaptive far tighter than anything compared
    ref = sbhm.simulate(model, exc, duration=window, solver="adaptive", rtol=1e-11, atol=1e-14, output_dt=out_dt)
    f_ref = ref.element("lumbar")
    scale = np.max(np.abs(f_ref))

    def err(f: np.ndarray) -> float:
        return float(np.max(np.abs(f - f_ref)) / scale)

    # the reference itself, checked against an independent integrator (scipy DOP853)
    _, _, y_chk = scipy_run(model, exc, "DOP853", 1e-11, 1e-14, grid)
    print(f"  accuracy reference: sbhm adaptive rtol 1e-11 atol 1e-14; scipy DOP853 at the same tolerances "
          f"differs from it by {err(lumbar_series(model, exc, grid, y_chk)):.1e} of the peak lumbar force")

    def ours():  # type: ignore[no-untyped-def]
        return sbhm.simulate(model, exc, duration=window, solver="adaptive", output_dt=out_dt)

    ours()
    t_ad, res = best_of(ours, 3 if quick else 5)
    e_ad = err(res.element("lumbar"))
    print(
        f"  sbhm adaptive (rtol 1e-6, atol 1e-9), {window:g} s window: {t_ad * 1e3:.3g} ms, "
        f"{res.solver.rhs_evaluations} rhs evaluations, {res.solver.steps} steps, "
        f"lumbar error {e_ad:.2e} of its peak (vs sbhm adaptive at rtol 1e-11)"
    )
    for method in ("RK45", "LSODA"):
        chosen = None
        for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
            seconds, nfev, y = scipy_run(model, exc, method, rtol, rtol * 1e-3, grid)
            e = err(lumbar_series(model, exc, grid, y))
            print(f"    solve_ivp {method} rtol {rtol:.0e} atol {rtol * 1e-3:.0e}: {seconds:.3g} s, nfev {nfev}, lumbar error {e:.2e}")
            chosen = (rtol, seconds, nfev, e)
            if e <= e_ad or seconds > (5 if quick else 20):
                break
        assert chosen is not None
        rtol, seconds, nfev, e = chosen
        matched = "matches" if e <= e_ad else "does NOT reach"
        row(
            f"solve_ivp {method} (window {window:g} s)", t_ad, seconds,
            f"rtol {rtol:.0e}: nfev {nfev} vs sbhm adaptive {res.solver.rhs_evaluations} rhs evals; "
            f"error {e:.1e} {matched} sbhm adaptive's {e_ad:.1e}",
        )


# --------------------------------------------------------------------------- main


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, shorter Python and scipy runs (< 30 s)")
    parser.add_argument("--no-scale", action="store_true", help="skip the batch and growth measurements (benchmarks/scale.py)")
    args = parser.parse_args()
    quick = args.quick
    t_start = time.perf_counter()
    print(machine())
    model = sbhm.load_model("sbhm")
    exc = sbhm.upthrow(peak_velocity=PEAK_VELOCITY)
    print(f"case: SBHM, upthrow {PEAK_VELOCITY:g} m/s, euler dt {DT:g} s, settle {SETTLE:g} s + window {WINDOW:g} s "
          f"= {PAPER_STEPS} steps, peaks only")

    rounds, repeats = (2, 3) if quick else (5, 4)
    sim_call, kernel_call, peaks = paper_calls(model, exc)
    t_sim, t_kernel, t_c = interleaved(model, exc, peaks, sim_call, kernel_call, rounds, repeats)
    how = f"best of {rounds} x {repeats}, rounds alternating with the C loop"
    row("one paper run: simulate()", t_sim, None, f"{how}, after a first call")
    row("one paper run: kernel only", t_kernel, None, f"run_euler on packed arrays, {how}")
    if t_c is not None:
        row("C loop (cc -O2) vs simulate()", t_sim, t_c, f"C times its own loop, {how}")
        row("C loop (cc -O2) vs kernel only", t_kernel, t_c, "")

    settle, window = (0.005, 0.005) if quick else (0.05, 0.05)
    t_py, steps = python_baseline(model, exc, settle, window, peaks_check=True)
    scaled = t_py / steps * PAPER_STEPS
    row("pure Python reference vs simulate()", t_sim, scaled,
        f"timed {steps} steps ({t_py:.3g} s, {t_py / steps * 1e6:.3g} us/step), scaled to {PAPER_STEPS}")

    scipy_rows(model, exc, quick)

    widths = [max(len(r[i]) for r in ROWS + [("case", "sbhm [s]", "baseline [s]", "ratio", "note")]) for i in range(5)]
    header = ("case", "sbhm [s]", "baseline [s]", "ratio", "note")
    print()
    print("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
    print("  ".join("-" * w for w in widths))
    for r in ROWS:
        print("  ".join(c.ljust(w) if i in (0, 4) else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))).rstrip())
    print("ratio = baseline time / sbhm time (higher: sbhm faster)")
    if not args.no_scale:
        print()
        import scale

        scale.main(["--quick"] if quick else [])
    print(f"benchmark total {time.perf_counter() - t_start:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
