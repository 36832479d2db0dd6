"""Side-by-side comparison of sbhm's criteria with independent implementations and with the
standards' printed values (docs/criteria.md, "Comparison").

Run from a checkout (it uses the checkout's ``src/``)::

    python docs/compare_criteria.py            # prints the table (Markdown)
    python docs/compare_criteria.py --update   # also writes it into docs/criteria.md

The optional comparison libraries are imported here only: ``crashmetrics`` (SAE J211 CFC
filter, HIC; ``pip install crashmetrics``) and ``phonometry`` (ISO 2631-1 weightings, ISO 2631-5;
``pip install phonometry``, Python >= 3.13). A row whose library is missing prints "skipped"
and the script goes on. Rows against a standard's printed value or a closed form always run.

Columns: quantity; sbhm's value; the other value (its source in brackets); the difference
(relative unless marked); the convention that explains a difference.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal as sps

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from sbhm.criteria import cfc_filter, dri, hic  # noqa: E402
from sbhm.criteria.iso2631_1 import vibration_metrics, weighting_response  # noqa: E402
from sbhm.criteria.iso2631_5 import (  # noqa: E402
    SEX_CONSTANTS,
    acceleration_dose,
    injury_probability,
    positive_peaks,
    risk_factor,
    spine_response,
    spine_response_function,
)

G = 9.80665

#: ISO 2631-5:2018 Annex D, Table D.1: the standard's digital realisation of the spine model at
#: fs = 256 Hz (numerator b, denominator a), as transcribed in the phonometry library's tests; the
#: project has not seen the printed table. Its agreement with the analog model is one of the rows.
ANNEX_D_FS = 256.0
ANNEX_D_B = [-0.000005710, 0.000020010, 0.001373900, 0.014541920, 0.025152310, -0.014242050,
             -0.044262840, -0.008888510, 0.017715720, 0.010216420, 0.002030740, 0.000055980]
ANNEX_D_A = [1.000000000, -3.323217600, 4.256126150, -1.980417270, -1.488735470, 3.329511290,
             -2.949072140, 1.653403410, -0.635677800, 0.167519420, -0.028076980, 0.002348730]

#: ISO 2631-1:1997 Table 3, weighting factors x 1000 (the entries the project's tests use).
TABLE3: dict[str, dict[float, float]] = {
    "k": {0.5: 418, 1.0: 482, 2.0: 531, 4.0: 967, 6.3: 1054, 8.0: 1036, 16.0: 768, 31.5: 405, 63.0: 186, 80.0: 132},
    "d": {0.5: 853, 1.0: 1011, 2.0: 890, 8.0: 253, 31.5: 63.2, 80.0: 21.1}}

#: ISO 2631-5:2018 Annex C worked example as quoted in issue 16 / the phonometry tests.
ANNEX_C = {"dzd": 55.97, "r_male": 1.22, "p_male": 0.37, "sd_female": 1.40, "r_female": 0.97}

Row = tuple[str, str, str, str, str]


def rel(a: float, b: float) -> str:
    return "0" if a == b else f"{(a / b - 1) * 100:+.2g} %"


def rounded(a: float, printed: float) -> str:
    """How the value compares with a value printed to 2 decimals."""
    return "rounds to it" if round(a, 2) == printed else f"rounds to {round(a, 2):g}"


def skipped(quantity: str, library: str, why: str) -> Row:
    return (quantity, "", f"skipped ({library}: {why})", "", "")


def guarded(library: str, quantity: str, make: Callable[[Any], list[Row]]) -> list[Row]:
    """Rows from an optional library; 'skipped' when it is missing or its API differs."""
    try:
        module = __import__(library)
    except ImportError:
        return [skipped(quantity, library, "not installed")]
    try:
        return make(module)
    except Exception as exc:  # a different version of the optional library: say so, go on
        return [skipped(quantity, library, f"{type(exc).__name__}: {exc}")]


# --------------------------------------------------------------------------- signals


def shock_record(fs: float, duration: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """A head-strike-like record [g]: two half-sines on a small vibration."""
    t = np.arange(int(duration * fs)) / fs
    a = 3.0 * np.sin(2 * np.pi * 17.0 * t) + 1.5 * np.sin(2 * np.pi * 230.0 * t + 0.4)
    for t0, d, peak in ((0.08, 0.012, 90.0), (0.17, 0.004, 140.0)):
        on = (t >= t0) & (t < t0 + d)
        a[on] += peak * np.sin(np.pi * (t[on] - t0) / d)
    return t, a


def step_50g() -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0, 0.031, 1e-3)
    return t, np.where((t > 0.0095) & (t < 0.0205), 50.0, 0.0)


def triangle_9() -> tuple[np.ndarray, np.ndarray]:
    rise, fall = 0.007, 0.013
    t = np.concatenate([rise * np.array([0.0, 0.31, 0.55, 1.0]), rise + fall * np.array([0.2, 0.5, 0.93, 1.0]), [0.024]])
    return t, np.interp(t, [0.0, rise, rise + fall], [0.0, 100.0, 0.0])


def spine_shocks(fs: float, duration: float = 0.02) -> np.ndarray:
    t = np.arange(int(2.0 * fs)) / fs
    x = np.zeros_like(t)
    for t0 in (0.3, 0.9, 1.5):
        on = (t >= t0) & (t < t0 + duration)
        x[on] = 30.0 * np.sin(np.pi * (t[on] - t0) / duration)
    return x - x.mean()


# --------------------------------------------------------------------------- rows


def cfc_rows() -> list[Row]:
    def make(cm: Any) -> list[Row]:
        from crashmetrics.signals import cfc_filter as cm_cfc

        rows: list[Row] = []
        for cfc, fs in ((1000, 10_000.0), (600, 10_000.0), (180, 2_000.0), (60, 1_000.0)):
            t, a = shock_record(fs)
            ours = cfc_filter(a, fs, cfc)
            theirs = cm_cfc(t, a, cfc, pad_ms=10.0)
            edge = int(0.02 * fs)
            inner = float(np.max(np.abs(ours[edge:-edge] - theirs[edge:-edge])))
            ends = float(np.max(np.abs(ours - theirs)))
            peak = float(np.max(np.abs(a)))
            rows.append((f"CFC {cfc} at {fs / 1000:g} kHz, shock record: max abs difference / peak, beyond 20 ms of the ends (at the ends)",
                         "cfc_filter", "crashmetrics 0.6 cfc_filter", f"{inner / peak:.1e} ({ends / peak:.1e})",
                         "same J211-1 Appendix C coefficients, forward-backward; start-up: sbhm pads 20 time constants, "
                         "crashmetrics 10 ms (both odd reflection)"))
        return rows

    return guarded("crashmetrics", "SAE J211 CFC filters", make)


def hic_rows() -> list[Row]:
    rows: list[Row] = []
    t, a = step_50g()
    value = hic(a, t, 0.015).value
    L, h = 0.010, 1e-3
    eps = (-(L - 0.8 * h) + math.sqrt((L - 0.8 * h) ** 2 + 2.24 * L * h)) / 2.8
    closed = (50 * L + 100 * (eps - eps * eps / (2 * h))) ** 2.5 / (L + 2 * eps) ** 1.5
    rows.append(("HIC15, 10 ms step of 50 g sampled at 1 kHz", f"{value:.2f}", f"{closed:.2f} (closed form of the trapezoid)",
                 rel(value, closed), "signal linear between samples, window ends anywhere"))
    pairs = max(
        (t[j] - t[i]) * ((np.trapezoid(a[i:j + 1], t[i:j + 1]) / (t[j] - t[i])) ** 2.5)
        for i in range(t.size) for j in range(i + 1, t.size) if t[j] - t[i] <= 0.015 + 1e-12
    )
    rows.append(("HIC15, the same step, windows between sample instants only", f"{value:.2f}", f"{pairs:.2f} (sbhm before issue 16)",
                 rel(value, pairs), "the earlier search took t1, t2 at samples only"))
    t, a = triangle_9()
    value = hic(a, t, 0.015).value
    closed = 100.0**2.5 * 0.020 * (20 / 49) ** 2.5 / (4 / 7) ** 1.5
    rows.append(("HIC15, triangle 100 g, 7 + 13 ms, 9 uneven samples", f"{value:.2f}", f"{closed:.2f} (closed form)",
                 rel(value, closed), "as above"))

    def make(cm: Any) -> list[Row]:
        from crashmetrics.pedestrian.hic import calculate_hic

        out: list[Row] = []
        cases = [("HIC15, 10 ms step of 50 g sampled at 1 kHz", *step_50g(), 15.0),
                 ("HIC15, triangle on 9 uneven samples", *triangle_9(), 15.0)]
        ts, as_ = shock_record(10_000.0)
        cases += [("HIC15, shock record at 10 kHz", ts, np.abs(as_), 15.0), ("HIC36, shock record at 10 kHz", ts, np.abs(as_), 36.0)]
        for name, tt, aa, w in cases:
            ours = hic(aa, tt, w / 1000).value
            theirs = calculate_hic(tt, aa, window_ms=w, resolution_ms=0.1).value
            out.append((name, f"{ours:.2f}", f"{theirs:.2f} (crashmetrics 0.6 calculate_hic, 0.1 ms grid)", rel(ours, theirs),
                        "crashmetrics searches a 0.1 ms grid of the interpolated signal (a lower bound); sbhm the exact supremum"))
        tz = np.array([0.0, 0.010])
        az = np.array([-80.0, 80.0])
        ours = hic(az, tz, 0.015).value
        theirs = calculate_hic(tz, np.abs(az), window_ms=15.0, resolution_ms=0.01).value
        out.append(("HIC15, a = -80 g to +80 g in one 10 ms step", f"{ours:.2f}", f"{theirs:.2f} (crashmetrics on |a| of the samples)",
                    rel(ours, theirs), "sbhm adds the zero crossing as a knot (|a| is a V); |a| of the samples is the constant 80 g"))
        return out

    return rows + guarded("crashmetrics", "HIC", make)


def iso2631_1_rows() -> list[Row]:
    rows: list[Row] = []
    for w, table in TABLE3.items():
        for f, printed in table.items():
            ours = 1000 * abs(complex(weighting_response(f, w)))
            unit = 0.1 if printed < 100 else 1.0
            note = "printed one unit below the formula (the table's rounding)" if (w, f) == ("k", 16.0) else "within the printed rounding"
            rows.append((f"W{w} at {f:g} Hz (nominal band centre), x 1000", f"{ours:.2f}", f"{printed:g} (ISO 2631-1:1997 Table 3)",
                         f"{(ours - printed) / unit:+.2f} of the last printed digit", note))
    ours = abs(complex(weighting_response(100 / (2 * math.pi), "d")))
    rows.append(("Wd at the ISO 8041 reference frequency 100 rad/s", f"{ours:.5f}", "0.1261 (ISO 8041 reference table)", rel(ours, 0.1261), ""))
    for fs in (250.0, 1000.0):
        t = np.arange(int(20 * fs)) / fs
        m = vibration_metrics(np.sin(2 * np.pi * 50.0 * t), fs, "k", check_start=False)
        exact = abs(complex(weighting_response(50.0, "k"))) / math.sqrt(2)
        rows.append((f"a_w of a unit 50 Hz sine sampled at {fs:g} Hz (Wk)", f"{m.a_w:.4f}", f"{exact:.4f} (|Wk(50 Hz)|/√2)", rel(m.a_w, exact),
                     "time-domain filter run at 1 kHz or more (bilinear, prewarped at 6.17 Hz); the rest is its loss near 50 Hz"))

    def make(ph: Any) -> list[Row]:
        import phonometry.vibration as pv

        out: list[Row] = []
        f = np.array([0.5, 1.0, 4.0, 8.0, 16.0, 31.5, 80.0])
        for w in ("k", "d"):
            theirs = np.asarray(pv.weighting_factors(f"W{w}", f))
            ours = np.abs(weighting_response(f, w))
            out.append((f"W{w} magnitude 0.5–80 Hz, max relative difference", "", "phonometry weighting_factors",
                        f"{float(np.max(np.abs(ours / theirs - 1))):.1e}", "same analog definition"))
        fs = 1000.0
        t = np.arange(int(20 * fs)) / fs
        x = np.cos(2 * np.pi * 1.0 * t) + 0.5 * np.cos(2 * np.pi * 6.0 * t + 0.3)
        theirs = np.asarray(pv.apply_weighting(x, fs, name="Wk"))
        ours = vibration_metrics(x, fs, "k", initial="periodic").weighted
        out.append(("Wk-weighted periodic record at 1 kHz, r.m.s. of the difference / r.m.s.", "", "phonometry apply_weighting (FFT)",
                    f"{float(np.sqrt(np.mean((ours - theirs) ** 2) / np.mean(theirs**2))):.1e}",
                    "phonometry applies the analog response by FFT (periodic); sbhm initial='periodic', bilinear filter"))
        return out

    return rows + guarded("phonometry", "ISO 2631-1 weightings", make)


def iso2631_5_rows() -> list[Row]:
    rows: list[Row] = []
    dzd = acceleration_dose(np.full(5, 40.0))
    rows.append(("Annex C: Dzd of five 40 m/s² peaks [m/s²]", f"{dzd:.3f}", f"{ANNEX_C['dzd']} (ISO 2631-5:2018 Annex C)",
                 rounded(dzd, ANNEX_C["dzd"]), ""))
    for conv in ("annex_c", "mz_g"):
        sd_m = SEX_CONSTANTS["male"].mz * dzd
        sd_f = SEX_CONSTANTS["female"].mz * dzd
        r_m = risk_factor(sd_m, sex="male", days_per_year=120, years=20, start_age=20, convention=conv)  # type: ignore[arg-type]
        r_f = risk_factor(sd_f, sex="female", days_per_year=120, years=20, start_age=20, convention=conv)  # type: ignore[arg-type]
        p_m = injury_probability(r_m, sex="male")
        note = ("Sstat = 0.25 MPa, ages b+1 … b+n (sbhm's default)" if conv == "annex_c"
                else "Sstat = mz·9.81, ages b … b+n−1 (the other reading)")
        rows.append((f"Annex C male: R ({conv})", f"{r_m:.4f}", f"{ANNEX_C['r_male']} (Annex C)", rounded(r_m, ANNEX_C["r_male"]), note))
        rows.append((f"Annex C male: P ({conv})", f"{p_m:.4f}", f"{ANNEX_C['p_male']} (Annex C)", rounded(p_m, ANNEX_C["p_male"]), note))
        rows.append((f"Annex C female: R ({conv})", f"{r_f:.4f}", f"{ANNEX_C['r_female']} (Annex C NOTE)", rounded(r_f, ANNEX_C["r_female"]), note))
    rows.append(("Annex C female: Sd [MPa]", f"{SEX_CONSTANTS['female'].mz * dzd:.4f}", f"{ANNEX_C['sd_female']} (Annex C NOTE)",
                 rounded(SEX_CONSTANTS["female"].mz * dzd, ANNEX_C["sd_female"]), ""))
    f = np.linspace(0.5, 80.0, 400)
    _, hd = sps.freqz(ANNEX_D_B, ANNEX_D_A, worN=f, fs=ANNEX_D_FS)
    dev = float(np.max(np.abs(np.abs(hd) - np.abs(spine_response_function(f)))))
    rows.append(("spine model |H|, 0.5–80 Hz: max abs difference", "analog model", "Annex D filter at 256 Hz (Table D.1)", f"{dev:.4f} (abs)",
                 f"Annex D is a fit of the same model; its DC gain is {sum(ANNEX_D_B) / sum(ANNEX_D_A):.4f}"))
    for dur in (0.02, 0.05):
        x = spine_shocks(ANNEX_D_FS, dur)
        ours = acceleration_dose(positive_peaks(spine_response(x, ANNEX_D_FS)))
        theirs = acceleration_dose(positive_peaks(sps.lfilter(ANNEX_D_B, ANNEX_D_A, x)))
        rows.append((f"Dz of three {dur * 1000:g} ms shocks of 30 m/s² at 256 Hz [m/s²]", f"{ours:.3f}", f"{theirs:.3f} (Annex D filter)",
                     rel(ours, theirs),
                     "sbhm runs the analog model's bilinear realisation at 1024 Hz and reads the peaks at the 256 Hz samples"))

    def make(ph: Any) -> list[Row]:
        from phonometry.vibration.human import multiple_shock as ms

        out: list[Row] = []
        for sex in ("male", "female"):
            sd = float(ms.compression_dose(ms.dose_from_peaks([40.0] * 5), mz=SEX_CONSTANTS[sex].mz))
            try:
                theirs = float(ms.injury_risk(sd, start_age=20, exposure_duration_years=20, days_per_year=120, sex=sex))
            except TypeError:
                theirs = float(ms.injury_risk(sd, start_age=20, years=20, days_per_year=120, sex=sex))
            ours = risk_factor(sd, sex=sex, days_per_year=120, years=20, start_age=20)
            out.append((f"Annex C {sex}: R", f"{ours:.4f}", f"{theirs:.4f} (phonometry injury_risk)", rel(ours, theirs),
                        "phonometry: Sstat = mz·9.81, ages b … b+n−1; sbhm: 0.25 MPa, b+1 … b+n"))
        return out

    return rows + guarded("phonometry", "ISO 2631-5", make)


def dri_rows() -> list[Row]:
    fs = 100_000.0
    d = 0.0005
    t = np.arange(int(0.2 * fs)) / fs
    peak = math.pi / (2 * d)  # half-sine with ΔV = 1 m/s
    a = np.where(t < d, peak * np.sin(np.pi * t / d), 0.0)
    ours = dri(a, t).value
    w, z = 52.9, 0.224
    wd = w * math.sqrt(1 - z * z)
    tm = math.atan(wd / (z * w)) / wd
    impulse = w * w * math.exp(-z * w * tm) * math.sin(wd * tm) / wd / G
    return [("DRI of a 0.5 ms half-sine with ΔV = 1 m/s", f"{ours:.4f}", f"{impulse:.4f} (impulse limit, ≈ 3.96 per m/s)", rel(ours, impulse),
             "the pulse is not an impulse: 0.5 ms against the model's 119 ms period")]


def table(rows: list[Row]) -> str:
    lines = ["| quantity | sbhm | independent or printed | difference | convention |", "|---|---|---|---|---|"]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--update", action="store_true", help="write the table into docs/criteria.md")
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the libraries' own notes (e.g. a record shorter than the HIC window)
        rows = cfc_rows() + hic_rows() + iso2631_1_rows() + iso2631_5_rows() + dri_rows()
    text = table(rows)
    print(text)
    if args.update:
        path = HERE / "criteria.md"
        doc = path.read_text(encoding="utf-8")
        begin, end = "<!-- compare_criteria.py: begin -->", "<!-- compare_criteria.py: end -->"
        i, j = doc.index(begin) + len(begin), doc.index(end)
        path.write_text(doc[:i] + "\n" + text + "\n" + doc[j:], encoding="utf-8")


if __name__ == "__main__":
    main()
