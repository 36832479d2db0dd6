"""Channel names: what a column of a reference file is compared with in a model.

=========================  ==========================================  ============
channel name               model quantity                              default unit
=========================  ==========================================  ============
``<section>``              section force (``lumbar``, ``cervical``…)   N
``<element>.force``        element force                               N
``<element>.deflection``   element deflection (compression positive)   m
``<node>.a``               node acceleration (``head.a``, ``seat.a``)  m/s2
``<node>.v``               node velocity                               m/s
``<node>.u``               node displacement                           m
=========================  ==========================================  ============

Every channel is in SI units with the model's sign conventions (docs/physics.md §1):
forces compression positive, accelerations upward positive with gravity excluded (0 at
rest, as :attr:`sbhm.Result.acceleration`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm import units as U
from sbhm.errors import InputError
from sbhm.io import split_header as split_unit

#: channel suffix -> (quantity kind, what it reads in the model)
_NODE_QUANTITIES = {"a": "acceleration", "v": "velocity", "u": "length"}
_ELEMENT_QUANTITIES = {"force": "force", "deflection": "length"}
#: sections whose first excursion under an upward shock is compression (the sign check
#: of :mod:`sbhm.calibration.reference`)
SPINAL = ("seat_base", "buttock", "lumbar", "thoracic", "cervical", "head_roof")


@dataclass(frozen=True)
class ChannelKind:
    """What a channel name refers to in a model.

    ``target`` is ``"section"``, ``"element"`` or ``"node"``; ``name`` the section,
    element or node; ``quantity`` one of ``force``, ``length`` (deflection or
    displacement), ``velocity``, ``acceleration``; ``field`` the model result read:
    ``force``, ``deflection``, ``u``, ``v`` or ``a``.
    """

    target: str
    name: str
    quantity: str
    field: str

    @property
    def si_unit(self) -> str:
        return U.si_unit(self.quantity)


def channel_kind(channel: str) -> ChannelKind:
    """Parse a channel name (see the module table) into what it reads in the model."""
    if not isinstance(channel, str) or not channel.strip():
        raise InputError(f"a channel name must be a non-empty string, got {channel!r}")
    base, dot, suffix = channel.rpartition(".")
    if dot and base:
        if suffix in _NODE_QUANTITIES:
            return ChannelKind("node", base, _NODE_QUANTITIES[suffix], suffix)
        if suffix in _ELEMENT_QUANTITIES:
            return ChannelKind("element", base, _ELEMENT_QUANTITIES[suffix], suffix)
        raise InputError(
            f"channel {channel!r}: unknown quantity {suffix!r}; use a section name, <element>.force, "
            "<element>.deflection, <node>.a, <node>.v or <node>.u"
        )
    return ChannelKind("section", channel, "force", "force")


def channel_quantity(channel: str) -> str:
    """The quantity a channel name stands for (``"head.a"`` → ``"acceleration"``)."""
    return channel_kind(channel).quantity


def split_header(header: str) -> tuple[str, str | None]:
    """``'lumbar [kN]'`` → ``('lumbar', 'kN')``; ``'head.a_m_s2'`` → ``('head.a', 'm/s2')``;
    ``'lumbar'`` → ``('lumbar', None)``. A suffix is taken as a unit only where it fits
    the quantity the rest of the name stands for (``head.u_m`` is a displacement in m,
    ``seat_m`` stays a section named ``seat_m``)."""
    return split_unit(header, channel_quantity)


def channel_series(result: Any, channel: str) -> np.ndarray:
    """The history of ``channel`` in a :class:`~sbhm.Result` (SI units)."""
    kind = channel_kind(channel)
    if kind.target == "section":
        return np.asarray(result.section(kind.name))
    if kind.target == "element":
        if kind.field == "force":
            return np.asarray(result.element(kind.name))
        names = tuple(result.element_names)
        if kind.name not in names:
            raise InputError(f"no element named {kind.name!r}; have {', '.join(names)}")
        return np.asarray(result.deflection[:, names.index(kind.name)])
    return np.asarray(result.node(kind.name, kind.field))


__all__ = ["SPINAL", "ChannelKind", "channel_kind", "channel_quantity", "channel_series", "split_header"]
