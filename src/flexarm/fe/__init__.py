"""The finite-element engine: Hermite beam elements for one link and the whole arm.

A second physics, independent of the assumed modes: it imports only the arm
description and the base, so that every assumed-mode result can be checked against it.

``beam`` holds one link (Hermite cubic elements, mesh convergence), ``arm`` the
whole arm (its frequencies and modes, held or free shafts), ``response`` its time
response, ``servo`` its eigenvalues under joint PD loops; the package exports each
module's ``__all__``.
"""

from flexarm.fe import arm as _arm
from flexarm.fe import beam as _beam
from flexarm.fe import response as _response
from flexarm.fe import servo as _servo
from flexarm.fe.arm import *  # noqa: F403 (the names of arm.__all__)
from flexarm.fe.beam import *  # noqa: F403
from flexarm.fe.response import *  # noqa: F403
from flexarm.fe.servo import *  # noqa: F403

__all__ = sorted([*_arm.__all__, *_beam.__all__, *_response.__all__, *_servo.__all__])
