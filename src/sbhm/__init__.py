"""sbhm — seated-operator vertical shock and vibration with lumped-mass human models.

Importing sbhm compiles nothing; the numba kernel compiles on first use and is cached
on disk.
"""

from sbhm.batch import simulate_batch
from sbhm.elements import (
    Contact,
    CrushAbsorber,
    Element,
    LinearSpring,
    SpringDamper,
    Strap,
    TabulatedAbsorber,
    TabulatedForce,
    TabulatedStiffness,
)
from sbhm.errors import DivergenceError, InputError
from sbhm.excitation import (
    acceleration_record,
    displacement_record,
    from_csv,
    half_sine,
    no_motion,
    sine,
    upthrow,
    velocity_table,
)
from sbhm.library import MODEL_NAMES, Belt, Roof, Seat, load_model
from sbhm.model import BASE, GRAVITY, Model, Node, Roles, Section
from sbhm.result import Peak, Result, SolverInfo
from sbhm.simulate import simulate
from sbhm.solvers.static import static_equilibrium
from sbhm.variants import ModelVariants, model_variants

__version__ = "0.1.0"

#: names loaded on first use: their modules import scipy.signal / scipy.linalg, which
#: would add about a second to every `import sbhm` (and every command-line call)
_LAZY = {
    "Assessment": "sbhm.assessment",
    "assess": "sbhm.assessment",
    "assess_signal": "sbhm.assessment",
    "cfc_filter": "sbhm.criteria",
    "RideReport": "sbhm.ride",
    "ride": "sbhm.ride",
    "FrequencyResponse": "sbhm.frequency",
    "LinearModel": "sbhm.frequency",
    "Modes": "sbhm.frequency",
    "apparent_mass": "sbhm.frequency",
    "frequency_response": "sbhm.frequency",
    "impedance": "sbhm.frequency",
    "linearise": "sbhm.frequency",
    "modes": "sbhm.frequency",
    "transmissibility": "sbhm.frequency",
    "OCCUPANT_PRESETS": "sbhm.studies.population",
    "scale_occupant": "sbhm.studies.population",
    "load_study": "sbhm.studies.store",
}


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    """Load the names of :data:`_LAZY` on first use (PEP 562)."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sbhm' has no attribute {name!r}")

__all__ = [
    "Assessment",
    "OCCUPANT_PRESETS",
    "BASE",
    "Belt",
    "Contact",
    "CrushAbsorber",
    "DivergenceError",
    "Element",
    "GRAVITY",
    "FrequencyResponse",
    "InputError",
    "LinearModel",
    "LinearSpring",
    "MODEL_NAMES",
    "Model",
    "ModelVariants",
    "Modes",
    "Node",
    "Peak",
    "Result",
    "RideReport",
    "Roles",
    "Roof",
    "Seat",
    "Section",
    "SolverInfo",
    "SpringDamper",
    "Strap",
    "TabulatedAbsorber",
    "TabulatedForce",
    "TabulatedStiffness",
    "acceleration_record",
    "apparent_mass",
    "assess",
    "assess_signal",
    "cfc_filter",
    "displacement_record",
    "frequency_response",
    "from_csv",
    "half_sine",
    "impedance",
    "linearise",
    "load_model",
    "load_study",
    "model_variants",
    "modes",
    "no_motion",
    "ride",
    "scale_occupant",
    "simulate",
    "simulate_batch",
    "sine",
    "static_equilibrium",
    "transmissibility",
    "upthrow",
    "velocity_table",
]
