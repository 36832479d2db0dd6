"""Built-in models (one module per published parameter set) and :func:`load_model`."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from sbhm.errors import InputError
from sbhm.library import boileau_rakheja_1998, sbhm_default, sbhm_yoganandan_2021, wan_schimmels_1995
from sbhm.library.attachments import Belt, Roof, with_belt, with_roof
from sbhm.library.seat import Seat, with_seat
from sbhm.model import Model
from sbhm.solvers.static import static_equilibrium

#: literature models: published form has the buttock element on the base (no seat)
_LITERATURE: dict[str, Callable[[], Model]] = {
    boileau_rakheja_1998.NAME: boileau_rakheja_1998.build,
    wan_schimmels_1995.NAME: wan_schimmels_1995.build,
}

#: SBHM parameter sets (always on their seat): the default tables, and the fit to a human body model
_SBHM: dict[str, Callable[[Seat | None], Model]] = {
    sbhm_default.NAME: sbhm_default.build,
    sbhm_yoganandan_2021.NAME: sbhm_yoganandan_2021.build,
}

MODEL_NAMES: tuple[str, ...] = tuple(_LITERATURE) + tuple(_SBHM)


def load_model(
    name: str | Path,
    *,
    seat: bool | Seat | None = None,
    headroom: float | None = None,
    belt: bool | Belt = False,
    roof: Roof | None = None,
) -> Model:
    """A built-in model by name, or a model JSON file, with optional attachments.

    Parameters
    ----------
    name : str or Path
        ``boileau-rakheja-1998``, ``wan-schimmels-1995``, ``sbhm`` (the default tables),
        ``sbhm-yoganandan-2021`` (buttock and lumbar fitted to a human body model,
        :mod:`sbhm.library.sbhm_yoganandan_2021`), or a path to a model JSON file (as
        written by :meth:`Model.save`).
    seat : bool or Seat, optional
        Put a literature model on the seat DOF (``True`` for the project's default
        :class:`Seat`, or a :class:`Seat`). Default: the published form (no seat) for the
        literature models; ``sbhm`` always has its seat (a :class:`Seat` sets it, ``False``
        is refused).
    headroom : float, optional
        Add a head-to-roof contact with this gap [m] above the head at the seated
        equilibrium (``roof`` sets its stiffness and damping).
    belt : bool or Belt
        Add a lap belt (seat → pelvis).
    roof : Roof, optional
        Roof contact properties; its ``headroom`` is used when ``headroom`` is not given.
    """
    if not (seat is None or isinstance(seat, (bool, Seat))):
        raise InputError(f"seat must be None, True, False or a sbhm.Seat, got {seat!r}")
    if not isinstance(belt, (bool, Belt)):
        raise InputError(f"belt must be True, False or a sbhm.Belt, got {belt!r}")
    key = str(name)
    if key in _LITERATURE:
        model = _LITERATURE[key]()
        if seat is True:
            model = with_seat(model, Seat())
        elif isinstance(seat, Seat):
            model = with_seat(model, seat)
    elif key in _SBHM:
        if seat is False:
            raise InputError(f"seat: the {key} model always has its seat DOF (k1 is the seat base); drop --no-seat")
        model = _SBHM[key](seat if isinstance(seat, Seat) else None)
    elif key.endswith(".json") or Path(key).is_file():
        model = Model.load(key)
        if seat is True or isinstance(seat, Seat):
            model = with_seat(model, seat if isinstance(seat, Seat) else Seat())
    else:
        raise InputError(f"unknown model {key!r}; choose one of {', '.join(MODEL_NAMES)} or a model .json file")
    if headroom is None and roof is None and not belt:
        return model
    # attachments act after settling and leave the seated equilibrium as it is: one solve
    eq = static_equilibrium(model)
    if headroom is not None or roof is not None:
        base_roof = roof or Roof(headroom if headroom is not None else 0.0)
        if headroom is not None:
            base_roof = Roof(headroom, base_roof.stiffness, base_roof.damping)
        model = with_roof(model, base_roof, eq)
    if belt:
        model = with_belt(model, belt if isinstance(belt, Belt) else Belt(), eq)
    return model


__all__ = ["Belt", "MODEL_NAMES", "Roof", "Seat", "load_model", "with_belt", "with_roof", "with_seat"]
