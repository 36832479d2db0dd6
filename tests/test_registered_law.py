"""A new spring law added in one place (its class, registered) runs everywhere.

The toy law is a hardening cubic spring ``F = k x + k3 x^3`` (a Duffing spring), declared
below and nowhere else: model files, packing, the compiled kernel (through its
``packed_force``), static equilibrium, every solver, the batch, variants, linearisation,
step bounds and occupant scaling read the declaration (docs/architecture.md).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

import sbhm
from sbhm import elements
from sbhm.declarations import Parameter, check_parameters
from sbhm.elements import Element, SpringDamper, describe_law, register_spring_law
from sbhm.model import GRAVITY, Model, Node, Section
from sbhm.solvers import layout as L


@dataclass(frozen=True)
class CubicSpring:
    """Hardening cubic spring ``F = k x + k3 x^3`` [N] (``k`` [N/m], ``k3`` [N/m^3])."""

    k: float
    k3: float

    CODE: ClassVar[int] = 41
    LAW: ClassVar[str] = "cubic"
    PARAMETERS: ClassVar[tuple[Parameter, ...]] = (
        Parameter("k", "stiffness k", "N/m", column=L.STIFFNESS),
        Parameter("k3", "cubic stiffness k3", "N/m^3", column=L.EXTRA),
    )

    def __post_init__(self) -> None:
        check_parameters(self)

    def force(self, x: float) -> float:
        return self.k * x + self.k3 * x**3

    def tangent(self, x: float) -> float:
        return self.k + 3.0 * self.k3 * x * x

    def to_dict(self) -> dict[str, Any]:
        return {"law": self.LAW, "k": self.k, "k3": self.k3}

    @classmethod
    def from_dict(cls, data: dict[str, Any], path: str) -> "CubicSpring":
        return cls(*(p.read(data, path) for p in cls.PARAMETERS))

    def pack(self, ei_row: np.ndarray, ep_row: np.ndarray, tx: list[float], ty: list[float]) -> None:
        ei_row[L.SPRING] = self.CODE
        ep_row[L.STIFFNESS] = self.k
        ep_row[L.EXTRA] = self.k3

    @staticmethod
    def packed_force(x: float, ep_row: np.ndarray) -> float:
        return float(ep_row[L.STIFFNESS] * x + ep_row[L.EXTRA] * x**3)

    @staticmethod
    def packed_tangent(x: np.ndarray, ep: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        return ep[:, L.STIFFNESS] + 3.0 * ep[:, L.EXTRA] * x**2  # type: ignore[no-any-return]

    @staticmethod
    def max_tangent(ep: np.ndarray, xs: np.ndarray, ys: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return ep[:, L.STIFFNESS] + 3.0 * ep[:, L.EXTRA] * np.maximum(lo**2, hi**2)  # type: ignore[no-any-return]

    def scaled(self, lam_l: float) -> "CubicSpring":
        # the same material at every size (F = A sigma(x / L), A ~ lam^2, L ~ lam): k x lam, k3 / lam
        return CubicSpring(self.k * lam_l, self.k3 / lam_l)


M, K1, K3, C = 50.0, 2.0e4, 4.0e6, 300.0
PULSE = (60.0, 0.04)  # half-sine: peak [m/s^2], duration [s]


@pytest.fixture(scope="module", autouse=True)
def registered() -> Iterator[None]:
    laws, codes = dict(elements.SPRING_LAWS), dict(elements.SPRING_BY_CODE)
    register_spring_law(CubicSpring)
    yield
    for table, saved in ((elements.SPRING_LAWS, laws), (elements.SPRING_BY_CODE, codes)):
        table.clear()
        table.update(saved)


def _model(k3: float = K3) -> Model:
    law = SpringDamper(CubicSpring(K1, k3), C)
    return Model("duffing", (Node("body", M),), (Element("mount", "base", "body", law),), (Section("mount", ("mount",)),))


def _static_deflection(k3: float = K3) -> float:
    return brentq(lambda d: K1 * d + k3 * d**3 - M * GRAVITY, 0.0, 1.0)


def _exact_peak(k3: float = K3) -> tuple[float, float]:
    """Largest mount force [N] and its time [s] under the half-sine, from the relative
    equation d'' = a0(t) + g - F(d, d')/m integrated by DOP853 at rtol 1e-12."""
    peak, dur = PULSE

    def rhs(t: float, y: np.ndarray) -> list[float]:
        a0 = peak * math.sin(math.pi * t / dur) if t < dur else 0.0
        force = K1 * y[0] + k3 * y[0] ** 3 + C * y[1]
        return [y[1], a0 + GRAVITY - force / M]

    y0 = [_static_deflection(k3), 0.0]
    first = solve_ivp(rhs, (0.0, dur), y0, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    second = solve_ivp(rhs, (dur, 0.5), first.y[:, -1], method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)

    def force(t: float) -> float:
        y = (first if t <= dur else second).sol(t)
        return K1 * y[0] + k3 * y[0] ** 3 + C * y[1]

    grid = np.linspace(0.0, 0.5, 50001)
    values = np.array([force(t) for t in grid])
    i = int(values.argmax())
    best = minimize_scalar(lambda t: -force(t), bounds=(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]),
                           method="bounded", options={"xatol": 1e-12})
    return -float(best.fun), float(best.x)


def _excitation() -> sbhm.HalfSine:
    return sbhm.half_sine(peak=PULSE[0], duration=PULSE[1])


def test_model_file_and_description_read_the_declaration(tmp_path) -> None:  # type: ignore[no-untyped-def]
    model = _model()
    path = tmp_path / "duffing.json"
    model.save(path)
    assert sbhm.load_model(str(path)) == model
    name, rows = describe_law(model.element("mount").law)
    assert name == "spring_damper / cubic"
    assert ("cubic stiffness k3", "N/m^3", K3) in rows
    with pytest.raises(sbhm.InputError, match="k3"):
        CubicSpring(K1, float("nan"))


def test_static_equilibrium_solves_the_cubic() -> None:
    eq = sbhm.static_equilibrium(_model())
    assert -eq.u[1] == pytest.approx(_static_deflection(), rel=1e-10)


@pytest.mark.parametrize("solver,dt,rel", [("adaptive", None, 1e-5), ("rk4", 1e-4, 1e-5), ("euler", 1e-5, 2e-3)])
def test_every_solver_runs_the_law(solver: str, dt: float | None, rel: float) -> None:
    # against an independent integration of the Duffing equation (scipy DOP853 at rtol
    # 1e-12); rel: the adaptive solver's rtol 1e-6 and RK4's (w h)^4 leave ~1e-6, explicit
    # Euler's first-order error at 1e-5 s is ~1e-4 (the same bounds as the built-in laws)
    exact, t_exact = _exact_peak()
    res = sbhm.simulate(_model(), _excitation(), solver=solver, dt=dt, output_dt=None)  # type: ignore[arg-type]
    peak = res.peaks()["mount"]
    assert peak.max_compression_N == pytest.approx(exact, rel=rel)
    assert peak.t_max_compression_s == pytest.approx(t_exact, abs=2e-3)


def test_batch_and_variants_equal_single_runs() -> None:
    k3s = (1.0e6, 4.0e6, 1.6e7)
    singles = [sbhm.simulate(_model(k3), _excitation(), output_dt=None).peaks()["mount"].max_compression_N for k3 in k3s]
    batch = sbhm.simulate_batch([_model(k3) for k3 in k3s], _excitation())
    assert batch["mount.max_compression_N"].tolist() == singles  # bit for bit
    variants = sbhm.simulate_batch(sbhm.model_variants(_model(), {"mount.k3": k3s}), _excitation())
    assert np.allclose(variants["mount.max_compression_N"], singles, rtol=1e-9, atol=0.0)
    assert singles[0] < singles[1] < singles[2]  # a harder spring, a harder hit
    assert [_exact_peak(k3)[0] for k3 in k3s] == pytest.approx(singles, rel=1e-5)


def test_linearisation_uses_the_declared_tangent() -> None:
    d0 = _static_deflection()
    expected = math.sqrt((K1 + 3.0 * K3 * d0**2) / M) / (2.0 * math.pi)
    assert sbhm.modes(_model()).natural_frequencies_hz[0] == pytest.approx(expected, rel=1e-9)


def test_step_bound_uses_the_declared_largest_tangent() -> None:
    # a step far above 2/w at the stiffest reachable slope is refused, naming the bound
    with pytest.raises(sbhm.InputError, match="stable"):
        sbhm.simulate(_model(k3=1e12), _excitation(), solver="euler", dt=5e-3, output_dt=None)


def test_occupant_scaling_uses_the_declared_rule() -> None:
    lam = (95.0 / 75.4) ** (1.0 / 3.0)
    scaled = sbhm.scale_occupant(_model(), total_mass=95.0, reference_mass=75.4)
    spring = scaled.element("mount").law.spring
    assert isinstance(spring, CubicSpring)
    for x in (0.01, 0.05, 0.2):  # the same material, lam times larger: F'(lam x) = lam^2 F(x)
        assert spring.force(lam * x) == pytest.approx(lam**2 * CubicSpring(K1, K3).force(x), rel=1e-12)


def test_a_law_that_declares_too_little_is_refused() -> None:
    class Half:
        CODE, LAW, PARAMETERS = 42, "half", ()

    with pytest.raises(sbhm.InputError, match="must declare force"):
        register_spring_law(Half)
    with pytest.raises(sbhm.InputError, match="taken"):
        register_spring_law(CubicSpring)


def test_a_packed_model_carries_the_callback_of_its_own_process() -> None:
    # the address of the compiled force is per process: an unpickled packed model (a Dask
    # worker's) writes its own process's address instead of the one it was sent with
    import pickle

    from sbhm.solvers.packing import pack_model

    packed = pack_model(_model())
    address = int(packed.ei[0, L.CALLBACK])
    assert address != 0
    packed.ei[0, L.CALLBACK] = 12345  # as if from another process
    assert int(pickle.loads(pickle.dumps(packed)).ei[0, L.CALLBACK]) == address
    variants = sbhm.model_variants(_model(), {"mount.k3": [K3]})
    variants.packed.ei[0, L.CALLBACK] = 12345
    again = pickle.loads(pickle.dumps(variants))
    assert int(again.packed.ei[0, L.CALLBACK]) == address
    assert sbhm.simulate_batch(again, _excitation())["mount.max_compression_N"].iloc[0] > 0
