"""Many parameter variants of one model, written straight into the kernel's arrays.

``model_variants(model, {"seat_base.k": ks, "head.mass": ms})`` builds the stacked
arrays that :func:`sbhm.simulate_batch` runs, without a Python ``Model`` per run.

Parameter names are ``<element>.<parameter>`` or ``<node>.mass``. The parameters an
element offers are those its law declares with a packed column (``PARAMETERS`` in
:mod:`sbhm.elements`), with the law's bounds:

=========================  =======================================  =================
parameter                  applies to                               unit
=========================  =======================================  =================
``k``                      linear springs (any law); an absorber's   N/m
                           elastic ``stiffness`` (alias)
``damping``                every element                             N s/m
``gap``                    contacts                                  m
``slack``                  straps                                    m
``stiffness``              crush absorbers (elastic)                 N/m
``crush_force``            crush absorbers                           N
``stroke``                 crush absorbers                           m
``bottoming_stiffness``    crush absorbers                           N/m
``table_scale``            tabulated springs: multiplies the table   --
                           ordinates (force or stiffness)
``mass``                   nodes                                     kg
=========================  =======================================  =================
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sbhm.elements import ElementLaw, Parameter, TabulatedForce, TabulatedStiffness
from sbhm.errors import InputError
from sbhm.model import Model, Node
from sbhm.solvers import layout as L
from sbhm.solvers.packing import PackedModel, pack_model


def variable_parameters(law: ElementLaw) -> dict[str, tuple[Parameter, Any]]:
    """What ``law`` lets variants vary: name (and alias) -> (declaration, owner), the owner
    being the law itself or its spring law. ``table_scale`` is handled apart."""
    out: dict[str, tuple[Parameter, Any]] = {}
    spring = getattr(law, "spring", None)
    for owner in (law, spring):
        if owner is None:
            continue
        for p in owner.PARAMETERS:
            if p.column is not None:
                for name in (p.name, *p.aliases):
                    out[name] = (p, owner)
    return out


@dataclass(frozen=True, eq=False)
class ModelVariants:
    """Runs of one model structure with per-run parameters (rows = runs).

    ``minv`` (runs, nodes), ``ep`` (runs, elements, 7) and ``ty`` (runs, table points)
    are the kernel's per-run arrays; ``packed`` holds the shared structure.
    """

    model: Model
    parameters: dict[str, np.ndarray]
    packed: PackedModel = field(repr=False)
    minv: np.ndarray = field(repr=False)
    ep: np.ndarray = field(repr=False)
    ty: np.ndarray = field(repr=False)

    @property
    def runs(self) -> int:
        return self.minv.shape[0]

    def model_at(self, run: int) -> Model:
        """The run's parameters as an ordinary :class:`Model` (for checks and single runs)."""
        if not 0 <= run < self.runs:
            raise InputError(f"run must be from 0 to {self.runs - 1}, got {run}")
        model = self.model
        for name, values in self.parameters.items():
            target, param = name.rsplit(".", 1)
            value = float(values[run])
            if param == "mass":
                model = model.replace(nodes=tuple(Node(n.name, value) if n.name == target else n for n in model.nodes))
                continue
            el = model.element(target)
            model = model.with_element(dataclasses.replace(el, law=_changed_law(el.law, param, value)))
        return model


def _changed_law(law: ElementLaw, param: str, value: float) -> ElementLaw:
    spring = getattr(law, "spring", None)
    if param == "table_scale":
        if isinstance(spring, TabulatedForce):
            spring = TabulatedForce(spring.deflection, tuple(value * y for y in spring.force_values))
        elif isinstance(spring, TabulatedStiffness):
            spring = TabulatedStiffness(spring.deflection, tuple(value * y for y in spring.stiffness))
        return dataclasses.replace(law, spring=spring)  # type: ignore[arg-type, type-var]
    declared, owner = variable_parameters(law)[param]
    if owner is law:
        return dataclasses.replace(law, **{declared.name: value})  # type: ignore[type-var]
    return dataclasses.replace(law, spring=dataclasses.replace(owner, **{declared.name: value}))  # type: ignore[arg-type, type-var]


def model_variants(model: Model, parameters: Mapping[str, Sequence[float] | np.ndarray]) -> ModelVariants:
    """Variants of ``model`` from a table of parameter values (columns of equal length).

    ``parameters`` maps names (see the module table) to one value per run; a
    ``pandas.DataFrame`` works as it is. Unlisted parameters keep the model's values.
    """
    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model, got {type(model).__name__}")
    columns = {str(k): np.asarray(v, dtype=float).ravel() for k, v in dict(parameters).items()}
    if not columns:
        raise InputError("parameters: give at least one column of values")
    lengths = {v.size for v in columns.values()}
    if len(lengths) != 1 or 0 in lengths:
        raise InputError(f"parameters: every column needs the same number (>= 1) of values, got {sorted(lengths)}")
    runs = lengths.pop()
    packed = pack_model(model)
    minv = np.repeat(packed.minv[None], runs, axis=0)
    ep = np.repeat(packed.ep[None], runs, axis=0)
    ty = np.repeat(packed.ty[None], runs, axis=0)
    for name, values in columns.items():
        target, _, param = name.rpartition(".")
        if not np.all(np.isfinite(values)):
            raise InputError(f"parameters: {name} must be finite")
        if param == "mass":
            if target not in packed.node_names[1:]:
                raise InputError(f"parameters: {name}: the model has no free node {target!r}")
            if np.any(values <= 0):
                raise InputError(f"parameters: {name} must be > 0 kg")
            minv[:, packed.node_names.index(target)] = 1.0 / values
            continue
        if target not in packed.element_names:
            raise InputError(f"parameters: {name}: the model has no element or node {target!r}")
        e = packed.element_names.index(target)
        law = model.elements[e].law
        spring = getattr(law, "spring", None)
        if param == "table_scale":
            if not isinstance(spring, (TabulatedForce, TabulatedStiffness)):
                raise InputError(f"parameters: {name}: element {target!r} has no table")
            if np.any(values <= 0):
                raise InputError(f"parameters: {name} must be > 0")
            off, n = (int(x) for x in packed.ei[e, [L.TABLE_OFFSET, L.TABLE_LENGTH]])
            ty[:, off : off + n] *= values[:, None]
            continue
        offered = variable_parameters(law)
        if param not in offered:
            tables = ["table_scale"] if isinstance(spring, (TabulatedForce, TabulatedStiffness)) else []
            known = ", ".join(sorted(offered) + tables)
            raise InputError(f"parameters: {name}: element {target!r} ({law.TYPE}) has no parameter {param!r}; it has {known}")
        declared, _ = offered[param]
        low = declared.minimum
        if low is not None and (np.any(values < low) or (declared.strict and np.any(values <= low))):
            raise InputError(f"parameters: {name} must be {'>' if declared.strict else '>='} {low:g} {declared.unit}")
        ep[:, e, declared.column] = values
    return ModelVariants(model, columns, packed, minv, ep, ty)


__all__ = ["ModelVariants", "model_variants"]
