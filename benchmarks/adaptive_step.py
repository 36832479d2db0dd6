"""The adaptive solver's step bound (plain script, not a test): accuracy and work against
``max_step``.

    PYTHONPATH=src python benchmarks/adaptive_step.py

For each case and each ``max_step`` it prints the accepted steps, the right-hand-side
evaluations, the best wall time of one run (``sbhm.simulate``, peaks and samples), and the
errors against a reference run of the same case at ``rtol`` 1e-11, ``atol`` 1e-14 and a
2e-5 s bound: the largest section-peak error (max compression) relative to each peak, and
the largest sample error of the section forces and of the node accelerations (0.1 ms
samples) relative to each channel's largest value. docs/physics.md §6 quotes these figures
for the default bound; nothing here is built in, everything is measured now.
"""

from __future__ import annotations

import time

import numpy as np

import sbhm

CASES = [
    ("sbhm", "upthrow 7.5 m/s", sbhm.upthrow(peak_velocity=7.5), {}),
    ("sbhm", "upthrow 10 m/s, roof 0.1 m", sbhm.upthrow(peak_velocity=10.0), {"headroom": 0.1}),
    ("boileau-rakheja-1998", "half-sine 100 m/s2, 20 ms", sbhm.half_sine(peak=100.0, duration=0.02), {}),
    ("wan-schimmels-1995", "sine 5 m/s2, 5 Hz", sbhm.sine(amplitude=5.0, frequency=5.0), {}),
]
BOUNDS = (1e-3, 2e-3, 5e-3, 1e-2, 1.0)


def _relative_error(ref: np.ndarray, run: np.ndarray) -> float:
    scale = np.abs(ref).max()
    return float(np.abs(ref - run).max() / scale) if scale > 0 else 0.0


def main() -> None:
    print("model | case | max_step [s] | steps | rhs evals | one run [ms] | peak error | force samples | accelerations")
    for name, label, exc, options in CASES:
        model = sbhm.load_model(name, **options)
        ref = sbhm.simulate(model, exc, rtol=1e-11, atol=1e-14, max_step=2e-5, output_dt=1e-4)
        ref_peaks = ref.peaks()
        for bound in BOUNDS:
            run = sbhm.simulate(model, exc, max_step=bound, output_dt=1e-4)
            best = np.inf
            for _ in range(5):
                start = time.perf_counter()
                sbhm.simulate(model, exc, max_step=bound, output_dt=1e-4)
                best = min(best, time.perf_counter() - start)
            peaks = run.peaks()
            peak_error = max(
                abs(peaks[s].max_compression_N - ref_peaks[s].max_compression_N) / max(1.0, abs(ref_peaks[s].max_compression_N))
                for s in ref.section_names
            )
            forces = max(_relative_error(ref.section(s), run.section(s)) for s in ref.section_names)
            accelerations = max(_relative_error(ref.node(n, "a"), run.node(n, "a")) for n in ref.node_names[1:])
            print(
                f"{name} | {label} | {bound:g} | {run.solver.steps} | {run.solver.rhs_evaluations} | {best * 1e3:.2f} | "
                f"{peak_error:.1e} | {forces:.1e} | {accelerations:.1e}"
            )


if __name__ == "__main__":
    main()
