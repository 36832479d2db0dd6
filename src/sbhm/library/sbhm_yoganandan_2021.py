"""SBHM with buttock and lumbar tables fitted to the thoracolumbar forces of a human body model
under vertical seat pulses (Yoganandan et al., 2021): the project's second SBHM parameter set.

What it stands for: the SBHM default tables (:mod:`sbhm.library.sbhm_default`) are a
dummy-like stiffening rule of the project's own; this set is **a fit to a human body
finite-element model**, the closest the SBHM's structure allows. Everything but the buttock
and lumbar elements is the default SBHM (masses and the other damping Boileau–Rakheja's, the
seat the project's default).

How it was fitted (``python docs/make_validation.py --refit`` repeats it and prints the
tables below): three peak-target cases, the 50, 100 and 200 ms seat pulses of
docs/data/yoganandan2021 applied as the base motion **under the SBHM's seat mount**, with
the published peak T12–L1 disc force as the target of the ``lumbar`` section's largest
compression (7 640, 5 280 and 3 300 N; the lumbar section is the SBHM's cut between the
pelvis and the torso above it, docs/validation.md); windows of the pulse plus 0.25 s. The
unknowns: the buttock and lumbar tables beyond their linear range (ten knots each, spaced
geometrically from the end of the linear range to 0.3 m, started from the linear
Boileau–Rakheja stiffness) and the buttock and lumbar damping, by
:func:`sbhm.calibration.fit` (roughness penalty 1e-4, peak tolerance 2 %). The linear range
stays the Boileau–Rakheja stiffness (R = 1), the force monotonic, the buttock a contact.

**It does not reproduce the targets** (:data:`FITTED`): the 50, 100 and 200 ms lumbar peaks
come out 8.8 %, 20 % and 32 % above the published forces, with the buttock compressed by
up to 0.39 m. No SBHM table set can do much better: the lumbar section carries 42.4 kg,
and giving that mass the pulses' 12.5 m/s at the published forces takes a relative travel
of more than 0.2 m of the seat against the torso even with an ideal force limiter
(:func:`sbhm.calibration.bounds.least_peak_force`, docs/validation.md). Use this set as
what it is — the SBHM pushed as close to a human body model as its masses allow — and
prefer ``wan-schimmels-1995`` (within 1-21 % of the same forces) where this anchor matters.

References
----------
Yoganandan N. et al. (2021): a 50th-percentile male human body finite-element model under
vertical seat pulses of one velocity change (about 12.5 m/s) and different durations; peak
T12–L1 forces of their Table 2 (male model); pulse shapes as digitised by the open project
hyperknot/spine-sim (docs/data/yoganandan2021/README.md).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from sbhm.elements import TabulatedStiffness
from sbhm.library import sbhm_default
from sbhm.library.seat import Seat
from sbhm.model import Model

NAME = "sbhm-yoganandan-2021"
CITATION = (
    "SBHM structure, masses and damping as sbhm (source paper; Boileau-Rakheja 1998); buttock and lumbar "
    "tables and damping fitted by sbhm.calibration to the peak T12-L1 forces of Yoganandan N. et al. (2021), "
    "human body FE model under vertical seat pulses (Table 2, male model)."
)

#: the fitted tables: deflection [m] -> stiffness [N/m] (force k(delta) delta), and damping [N s/m]
TABLES: dict[str, dict[str, Any]] = {
    "buttock": {
        "deflection": (0.0, 0.018044235999999998, 0.023901038651287936, 0.03165884377761188, 0.041934679239608044,
                       0.05554584795583663, 0.07357493323136624, 0.09745590353223124, 0.12908816516920127,
                       0.17098763423028393, 0.22648684347900913, 0.3),
        "stiffness": (90000.0, 90000.0, 72286.6124410603, 58059.4916879917, 46632.4872496731, 37454.49374694651,
                      30082.87105464236, 24162.09759306259, 19406.623792047518, 15587.10057768872,
                      12519.318521208355, 12519.318521208359),
        "damping": 1063.4811064648447,
    },
    "lumbar": {
        "deflection": (-0.007665812524570025, 0.0, 0.007665812524570025, 0.011061512132170761, 0.015961393558476554,
                       0.023031759246335545, 0.033234061426889186, 0.047955643644632784, 0.06919839642320451,
                       0.09985098110718169, 0.1440816397982802, 0.20790500700917253, 0.3),
        "stiffness": (162800.0, 162800.0, 162800.0, 124760.20225071844, 95548.02769648177, 73586.42076632941,
                      60726.326814816115, 50284.97475500591, 48714.74945436434, 69861.60407860053,
                      58328.67545474618, 50404.85891592374, 50404.85892114931),
        "damping": 8868.236224159624,
    },
}

#: the targets: pulse file, published peak T12-L1 force [N] (the lumbar section's target), window [s]
TARGETS = (
    ("pulse_50ms.csv", 7640.0, 0.30),
    ("pulse_100ms.csv", 5280.0, 0.35),
    ("pulse_200ms.csv", 3300.0, 0.45),
)

#: what the fit left (sbhm.simulate, its default solver, over each window): pulse file ->
#: (lumbar peak compression [N], its time [s], error against the target [-])
FITTED = {
    "pulse_50ms.csv": (8313.3, 0.0436, 0.0881),
    "pulse_100ms.csv": (6350.6, 0.0867, 0.2028),
    "pulse_200ms.csv": (4346.4, 0.1254, 0.3171),
}
# (the 200 ms pulse's lumbar force has two crests 0.05 N apart, at 125 and 149 ms: which of
# them the solver reports as the peak moves with its steps, the value does not)

PROVENANCE: dict[str, Any] = {
    "tool": "sbhm.calibration.fit (docs/make_validation.py --refit)",
    "source": "Yoganandan N. et al. (2021), Table 2 (male model), T12-L1 peak force",
    "mapping": "T12-L1 disc force <-> the lumbar section's largest compression; pulse under the seat mount",
    "pulses_sha256": {
        "pulse_50ms.csv": "142dc55ada7a1c0b1554e107f81cdf0cf834d4faeb7a32cb5dae499d581bcb83",
        "pulse_100ms.csv": "38e72604ff6281ef56f7d9e05432ef84d69e0cb431d8872ddde4cf030cd5bb3f",
        "pulse_200ms.csv": "558cc736c207edadb44c9fd454018c6b91d03904bb7eb2b7205b3b8b64d11c5f",
    },
    "largest_compression_m": {"buttock": 0.390, "lumbar": 0.049},
    "start": "sbhm default; buttock and lumbar tables linear (Boileau-Rakheja k) on 10 geometric knots to 0.3 m",
    "unknowns": "buttock and lumbar tables beyond the linear range; buttock and lumbar damping",
    "settings": {"smoothing": 1e-4, "knots": "table", "peak_tolerance": 0.02, "max_evaluations": 500},
    "success": False,
    "message": "the fit cannot match the targets: +8.8 %, +20.3 %, +31.7 % (50, 100, 200 ms)",
}


def build(seat: Seat | None = None) -> Model:
    """The SBHM on ``seat`` (default :class:`Seat`, the seat of the fit) with the fitted
    buttock and lumbar tables and damping (:data:`TABLES`)."""
    model = sbhm_default.build(seat)
    for name, fitted in TABLES.items():
        el = model.element(name)
        spring = TabulatedStiffness(fitted["deflection"], fitted["stiffness"])
        law = dataclasses.replace(el.law, spring=spring, damping=fitted["damping"])  # type: ignore[call-arg, arg-type]
        model = model.with_element(dataclasses.replace(el, law=law))
    return model.replace(
        name=NAME,
        description="SBHM 5-DOF, buttock and lumbar tables and damping fitted to a human body FE model "
        "(Yoganandan et al. 2021 T12-L1 peaks; the fit misses them by 9-32 %, see docs/validation.md)",
        citation=CITATION,
    )


__all__ = ["CITATION", "FITTED", "NAME", "PROVENANCE", "TABLES", "TARGETS", "build"]
