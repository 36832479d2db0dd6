"""Write the stand-in "dummy" reference runs of the calibration example (docs/calibration.md).

No real dummy data ship with sbhm, so the reference is a stand-in: an SBHM whose buttock and
lumbar stiffen along other curves, on other knots, than the default tables (docs/models.md):
beyond the end of the linear range ``delta_L``

    buttock  k / k_lin = 1 + 0.5 (delta / delta_L - 1)^1.8
    lumbar   k / k_lin = 1 + 0.9 (delta / delta_L - 1)^1.5

tabulated at ``delta_L x (1, 1.5, 2.5, 3.5, 5, 7, 10)`` (the default tables bend at
``delta_L x (1, 2, 4, 8)``); everything else is the default SBHM. It is run with
``sbhm.simulate`` (default solver, static start) under 5, 7.5 and 10 m/s upthrows over 0.2 s
and written like crash data: ``time [s],lumbar [kN],cervical [kN]``, **tension positive**
(SAE J211 style, so the calibration needs ``--tension-positive``), sampled at 10 kHz.

    python examples/calibration/make_dummy.py [--out examples/calibration]

writes ``dummy_5.csv``, ``dummy_7.5.csv`` and ``dummy_10.csv`` (about 60 kB each); the
committed files are its output.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

import sbhm
from sbhm.calibration import linear_block
from sbhm.elements import TabulatedStiffness

#: element -> (a, p) of k / k_lin = 1 + a (delta / delta_L - 1)^p beyond delta_L
CURVES = {"buttock": (0.5, 1.8), "lumbar": (0.9, 1.5)}
#: the dummy's knots beyond the linear range, in units of delta_L
RATIOS = (1.5, 2.5, 3.5, 5.0, 7.0, 10.0)
VELOCITIES = (5.0, 7.5, 10.0)
WINDOW = 0.2
OUTPUT_DT = 1e-4


def dummy() -> sbhm.Model:
    """The stand-in dummy (module docstring)."""
    model = sbhm.load_model("sbhm")
    for name, (a, p) in CURVES.items():
        el = model.element(name)
        spring = el.law.spring
        _, hi = linear_block(spring, name)
        d_l, k_l = spring.deflection[hi], spring.stiffness[hi]
        xs = tuple(spring.deflection[: hi + 1]) + tuple(r * d_l for r in RATIOS)
        ks = tuple(spring.stiffness[: hi + 1]) + tuple(k_l * (1 + a * (r - 1) ** p) for r in RATIOS)
        law = dataclasses.replace(el.law, spring=TabulatedStiffness(xs, ks))
        model = model.with_element(dataclasses.replace(el, law=law))
    return model.replace(name="dummy", description="stand-in dummy of the calibration example (examples/calibration)")


def write(model: sbhm.Model, velocity: float, folder: Path) -> Path:
    """Run one upthrow and write it as a tension-positive kN reference CSV."""
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=velocity), duration=WINDOW, output_dt=OUTPUT_DT)
    df = res.to_pandas()
    t = np.asarray(df.index, dtype=float)
    lumbar = -np.asarray(df["lumbar"], dtype=float) / 1e3  # tension positive, kN
    cervical = -np.asarray(df["cervical"], dtype=float) / 1e3
    path = folder / f"dummy_{velocity:g}.csv"
    lines = ["time [s],lumbar [kN],cervical [kN]"]
    lines += [f"{a:.4f},{b:.6g},{c:.6g}" for a, b, c in zip(t, lumbar, cervical)]
    path.write_text("\n".join(lines) + "\n")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent, help="folder for the CSV files")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    model = dummy()
    for v in VELOCITIES:
        print(write(model, v, args.out))


if __name__ == "__main__":
    main()
