"""Pack a :class:`~sbhm.model.Model` and an excitation into the kernel's plain arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm.elements import callback_address
from sbhm.excitation import Excitation, HalfSine, PiecewiseAcceleration, Sine
from sbhm.model import BASE, Model
from sbhm.solvers import layout as L

NEVER = L.NEVER  # t_on of an element that acts during settling too


@dataclass(frozen=True)
class PackedModel:
    """Arrays for the kernel, columns named in :mod:`sbhm.solvers.layout`."""

    minv: np.ndarray
    ei: np.ndarray
    ep: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    S: np.ndarray
    node_names: tuple[str, ...]
    element_names: tuple[str, ...]
    section_names: tuple[str, ...]

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickled (in another process, e.g. a Dask worker): the addresses of registered
        spring laws' compiled forces (``ei[:, CALLBACK]``) are those of this process."""
        self.__dict__.update(state)
        set_callbacks(self.ei)

    def where(self, index: int) -> str:
        """Where the kernel says a run diverged (its ``fail_where``): an element ``e >= 0``,
        a node ``-(i + 1)``, or the whole state."""
        if index >= 0:
            return f"element {self.element_names[index]!r}"
        node = -index - 1
        if node < len(self.node_names):
            return f"node {self.node_names[node]!r}"
        return "the model state"

    def kernel_args(self) -> tuple[np.ndarray, ...]:
        """``(minv, ei, ep, tx, ty, S)``: the model's part of every kernel call."""
        return (self.minv, self.ei, self.ep, self.tx, self.ty, self.S)


def set_callbacks(ei: np.ndarray) -> None:
    """Write into ``ei[:, CALLBACK]`` the address, in this process, of the compiled force of
    every element's registered spring law (0 for the laws the kernel writes out)."""
    for e in range(ei.shape[0]):
        if ei[e, L.KIND] != L.KIND_ABSORBER:
            ei[e, L.CALLBACK] = callback_address(ei[e, L.SPRING])


def pack_model(model: Model) -> PackedModel:
    """The model's arrays; each law packs itself (its ``pack`` declaration)."""
    index = {name: i for i, name in enumerate(model.node_names)}
    ne = len(model.elements)
    ei = np.zeros((ne, L.EI_WIDTH), dtype=np.int64)
    ep = np.zeros((ne, L.EP_WIDTH))
    tx: list[float] = []
    ty: list[float] = []
    for e, el in enumerate(model.elements):
        ei[e, L.LOWER] = index[el.lower]
        ei[e, L.UPPER] = index[el.upper]
        ep[e, L.T_ON] = 0.0 if el.after_settle else NEVER
        el.law.pack(ei[e], ep[e], tx, ty)
    set_callbacks(ei)
    minv = np.zeros(len(model.node_names))
    for n in model.nodes:
        minv[index[n.name]] = 1.0 / n.mass
    element_index = {el.name: e for e, el in enumerate(model.elements)}
    S = np.zeros((len(model.sections), ne))
    for s, sec in enumerate(model.sections):
        for name in sec.elements:
            S[s, element_index[name]] = 1.0
    if not tx:
        tx, ty = [0.0, 1.0], [0.0, 0.0]
    return PackedModel(
        minv,
        ei,
        ep,
        np.asarray(tx, dtype=float),
        np.asarray(ty, dtype=float),
        S,
        model.node_names,
        tuple(el.name for el in model.elements),
        tuple(s.name for s in model.sections),
    )


@dataclass(frozen=True)
class PackedExcitation:
    code: int
    params: np.ndarray
    t: np.ndarray
    a: np.ndarray
    s: np.ndarray
    v: np.ndarray
    u: np.ndarray
    breakpoints: np.ndarray

    def kernel_args(self) -> tuple[Any, ...]:
        """``(code, params, t, a, s, v, u)``: the excitation's part of every kernel call."""
        return (self.code, self.params, self.t, self.a, self.s, self.v, self.u)


def pack_excitation(exc: Excitation) -> PackedExcitation:
    dummy = np.zeros(1)
    if isinstance(exc, PiecewiseAcceleration):
        return PackedExcitation(
            L.EXC_PIECEWISE, dummy, exc.t.copy(), exc.a.copy(), exc.s.copy(), exc.v.copy(), exc.u.copy(),
            np.unique(np.asarray(exc.breakpoints + (0.0,))),
        )
    if isinstance(exc, HalfSine):
        params = np.array([exc.peak, exc.duration, exc.start])
        code = L.EXC_HALF_SINE
    elif isinstance(exc, Sine):
        params = np.array([exc.amplitude, exc.frequency])
        code = L.EXC_SINE
    else:
        raise TypeError(f"not an excitation: {exc!r}")
    return PackedExcitation(code, params, dummy, dummy, dummy, dummy, dummy, np.unique(np.asarray(exc.breakpoints)))


__all__ = ["BASE", "PackedModel", "PackedExcitation", "pack_model", "pack_excitation"]
