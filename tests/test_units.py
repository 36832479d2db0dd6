"""The one unit table (sbhm.units): factors to SI, spellings, and the refusals."""

from __future__ import annotations

import numpy as np
import pytest

from sbhm import GRAVITY, InputError
from sbhm import units as U


@pytest.mark.parametrize(
    "value, unit, quantity, si",
    [
        (5.0, "kN", "force", 5000.0),
        (1.0, "lbf", "force", 4.4482216152605),  # NIST SP 811 B.8, exact by definition
        (2.0, "g", "acceleration", 2 * 9.80665),  # standard gravity, exact (3rd CGPM)
        (3.0, "m/s^2", "acceleration", 3.0),
        (3.0, "m_s2", "acceleration", 3.0),
        (250.0, "ms", "time", 0.25),
        (30.0, "mm", "displacement", 0.03),
        (30.0, "mm", "length", 0.03),
        (36.0, "km/h", "velocity", 10.0),
        (500.0, "mm/s", "velocity", 0.5),
        (162.8, "kN/m", "stiffness", 162_800.0),
        (162.8, "N/mm", "stiffness", 162_800.0),
        (2.5, "kN s/m", "damping", 2500.0),
        (2.5, "kNs/m", "damping", 2500.0),
    ],
)
def test_convert_to_si(value: float, unit: str, quantity: str, si: float) -> None:
    got = U.convert(value, unit, quantity)
    assert isinstance(got, float)
    assert got == pytest.approx(si, rel=1e-15)
    assert U.from_si(got, unit, quantity) == pytest.approx(value, rel=1e-15)


def test_g_is_the_models_gravity() -> None:
    assert U.UNITS["acceleration"]["g"] == GRAVITY == 9.80665


def test_arrays_are_converted_elementwise() -> None:
    out = U.convert(np.array([1.0, -2.0]), "kN", "force")
    np.testing.assert_array_equal(out, [1000.0, -2000.0])
    assert U.convert([1, 2], "g", "acceleration").dtype == float


@pytest.mark.parametrize("spelling, canon", [("KN", "kN"), ("n", "N"), ("m/s²", "m/s2"), ("G", "g"), ("lb", "lbf"),
                                             ("M/S", "m/s"), (" mm ", "mm"), ("N.s/m", "N s/m"), ("sec", "s")])
def test_spellings(spelling: str, canon: str) -> None:
    assert U.canonical(spelling) == canon


def test_si_units_and_quantities() -> None:
    assert [U.si_unit(q) for q in ("force", "acceleration", "velocity", "displacement", "time")] == ["N", "m/s2", "m/s", "m", "s"]
    assert U.unit_quantity("kN") == "force" and U.unit_quantity("ms") == "time"
    assert U.is_unit("mm") and not U.is_unit("furlong")


def test_unknown_unit_is_refused_naming_it() -> None:
    with pytest.raises(InputError, match=r"^lumbar: unknown unit 'furlong'; known units: force N, kN, lbf; acceleration m/s2, g"):
        U.convert(1.0, "furlong", "force", "lumbar")


def test_unit_of_the_wrong_quantity_is_refused() -> None:
    with pytest.raises(InputError, match=r"^column 'head' holds acceleration values but its unit is 'kN'; use m/s2 or g$"):
        U.factor("kN", "acceleration", "column 'head'")
    with pytest.raises(InputError, match="holds force values but its unit is 'g'"):
        U.convert(1.0, "g", "force")


def test_unknown_quantity_is_refused() -> None:
    with pytest.raises(InputError, match="quantity must be one of .*force.*got 'jerk'"):
        U.convert(1.0, "m", "jerk")


def test_the_table_is_read_only() -> None:
    with pytest.raises(TypeError):
        U.UNITS["force"]["kip"] = 4448.0  # type: ignore[index]
