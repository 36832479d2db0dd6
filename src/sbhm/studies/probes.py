"""Element peaks and deflection ranges from a kernel that reports section peaks only.

:func:`sbhm.simulate_batch` returns the peaks of sections. A study also reports every
element's force peaks and its deflection range (an absorber's used stroke), taken at
every solver step like all peaks (docs/physics.md §7). Until the batch kernel reports
them itself, this module gets them from section peaks, exactly:

* element force — a section of that element alone (``__element__.<name>``);
* deflection — a *probe*: a linear spring of stiffness ``2**-900`` N/m between the
  element's nodes with a section of its own (``__deflection__.<name>``). Its force is
  ``2**-900 * delta``: multiplying by a power of two is exact in binary floating point
  (for ``|delta| > 2**-122`` m, far below any deflection of interest), so dividing
  the section peak by ``2**-900`` gives the deflection peak bit for bit. The probe's
  force (about 1e-272 N) is below the last bit of every acceleration it is added to,
  so the run is unchanged (tested: section peaks identical with and without probes).

When ``simulate_batch`` reports ``<element>.max_compression_m`` itself, the runner
stops adding probes (:func:`needs_probes`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sbhm.elements import Element, LinearSpring, SpringDamper
from sbhm.errors import InputError
from sbhm.model import Model, Section

PROBE_STIFFNESS = 2.0**-900  # [N/m], an exact power of two
ELEMENT = "__element__."
DEFLECTION = "__deflection__."
PEAK_FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")


def with_probes(model: Model, elements: Sequence[str]) -> Model:
    """``model`` with an element section and a deflection probe for each of ``elements``."""
    extra_elements = []
    extra_sections = []
    for name in elements:
        e = model.element(name)
        probe = DEFLECTION + name
        if probe in {x.name for x in model.elements}:
            raise InputError(f"model {model.name!r} already has an element named {probe!r}")
        extra_elements.append(Element(probe, e.lower, e.upper, SpringDamper(LinearSpring(PROBE_STIFFNESS), 0.0)))
        extra_sections += [Section(ELEMENT + name, (name,)), Section(probe, (probe,))]
    return model.replace(elements=model.elements + tuple(extra_elements), sections=model.sections + tuple(extra_sections))


def output_columns(
    peaks: Mapping[str, np.ndarray], model: Model, sections: Sequence[str], elements: Sequence[str]
) -> dict[str, np.ndarray]:
    """Study columns from section-peak columns ``peaks`` (``<section>.<field>``, as
    ``simulate_batch`` names them) of a probed model.

    Sections give ``<section>.<field>``; elements ``<element>.<field>`` (an element that
    is the whole of a section of its own name shares that section's columns; an element
    named like a different section is ``elements.<element>.<field>``), and
    ``<element>.max_compression_m`` / ``<element>.max_extension_m`` [m], the largest
    shortening and the largest extension (non-negative; 0 when never reached).
    """
    out: dict[str, np.ndarray] = {}
    own = {s.name: s.elements for s in model.sections}
    for s in sections:
        for f in PEAK_FIELDS:
            out[f"{s}.{f}"] = peaks[f"{s}.{f}"]
    for e in elements:
        same = own.get(e) == (e,)
        if same and e in sections:
            continue  # the section of this element alone: its columns are the element's
        prefix = e if (e not in own or same) else f"elements.{e}"
        for f in PEAK_FIELDS:
            out[f"{prefix}.{f}"] = peaks[f"{ELEMENT}{e}.{f}"]
    for e in elements:
        out[f"{e}.max_compression_m"] = peaks[f"{DEFLECTION}{e}.max_compression_N"] / PROBE_STIFFNESS
        out[f"{e}.max_extension_m"] = peaks[f"{DEFLECTION}{e}.max_tension_N"] / PROBE_STIFFNESS
    return out


def needs_probes(columns: Sequence[str], elements: Sequence[str]) -> bool:
    """Whether a batch frame with ``columns`` lacks the element columns (then probe)."""
    return any(f"{e}.max_compression_m" not in columns for e in elements)


__all__ = ["DEFLECTION", "ELEMENT", "PEAK_FIELDS", "PROBE_STIFFNESS", "needs_probes", "output_columns", "with_probes"]
