"""Named columns of the kernel's packed arrays, and the codes of laws and excitations.

A packed model (:class:`sbhm.solvers.packing.PackedModel`) holds, per element ``e``:

* ``ei[e, :]`` (int64): ``LOWER``, ``UPPER`` node indices (node 0 is the driven base),
  ``KIND`` (element law code), ``SPRING`` (spring law code; an absorber's crush profile
  code), ``TABLE_OFFSET`` and ``TABLE_LENGTH`` (its lookup table inside the concatenated
  ``tx``/``ty``: a spring's table, or a tabulated absorber's stroke and crush force);
* ``ep[e, :]`` (float64): ``STIFFNESS`` (a linear spring's ``k`` or an absorber's elastic
  stiffness) [N/m], ``DAMPING`` [N s/m], ``OFFSET`` (a contact's gap or a strap's slack)
  [m], ``T_ON`` (window time [s] from which the element acts: ``NEVER`` for "always",
  0 for attachments placed after settling), ``CRUSH_FORCE`` [N], ``STROKE`` [m],
  ``BOTTOMING`` [N/m]; ``EXTRA`` and ``EXTRA + 1``: the numbers of a spring law
  registered from outside the compiled kernel (:func:`sbhm.elements.register_spring_law`).

Which law uses which column is declared with the law (``PARAMETERS`` of each class in
:mod:`sbhm.elements`); packing, linearisation and parameter variants read those
declarations. The compiled kernel (:mod:`sbhm.solvers.kernel`) reads these names.

numba's on-disk cache does not notice a change of these values by itself (it watches
each function's own file); :mod:`sbhm.solvers.kernel` hashes this file with its own
sources and drops its cache when any of them changed.
"""

from __future__ import annotations

# ei columns
LOWER = 0
UPPER = 1
KIND = 2
SPRING = 3
TABLE_OFFSET = 4
TABLE_LENGTH = 5
CALLBACK = 6
EI_WIDTH = 7

# ep columns
STIFFNESS = 0
DAMPING = 1
OFFSET = 2
T_ON = 3
CRUSH_FORCE = 4
STROKE = 5
BOTTOMING = 6
EXTRA = 7
EP_WIDTH = 9

#: ``T_ON`` of an element that acts during settling too
NEVER = -1e300

# element law codes (ei[:, KIND])
KIND_SPRING_DAMPER = 0
KIND_CONTACT = 1
KIND_STRAP = 2
KIND_ABSORBER = 3

# spring law codes (ei[:, SPRING]); absorbers carry no spring law
SPRING_LINEAR = 0
SPRING_FORCE_TABLE = 1
SPRING_STIFFNESS_TABLE = 2
#: the spring law codes the compiled kernel writes out; any other code is a registered
#: law whose compiled ``packed_force`` the kernel calls at the ``CALLBACK`` address
COMPILED_SPRINGS = (SPRING_LINEAR, SPRING_FORCE_TABLE, SPRING_STIFFNESS_TABLE)

# crush profile codes of an absorber (ei[:, SPRING] where ei[:, KIND] == KIND_ABSORBER):
# a constant crush force (ep CRUSH_FORCE up to ep STROKE), or a load-stroke table
CRUSH_CONSTANT = 0
CRUSH_TABLE = 1

# excitation codes
EXC_PIECEWISE = 0
EXC_HALF_SINE = 1
EXC_SINE = 2

# run status
STATUS_OK = 0
STATUS_DIVERGED = 1
