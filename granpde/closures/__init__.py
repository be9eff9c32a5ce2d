"""Layer 1: closures, one module and one registry per family.

.. autosummary::
   radial pressure viscosity divergence conductivity dissipation friction mu_i
   nonlocal_fluidity
"""

from ._registry import Closure, Registry
from .conductivity import CONDUCTIVITY
from .custom import custom_closure
from .dissipation import DISSIPATION
from .divergence import BOCQUET_2001
from .friction import FRICTIONAL_PRESSURE, FRICTIONAL_VISCOSITY
from .mu_i import MU_I
from .nonlocal_fluidity import NONLOCAL_FLUIDITY
from .pressure import PRESSURE
from .radial import RADIAL
from .viscosity import BULK_LUN, VISCOSITY

REGISTRIES = {
    r.family: r
    for r in (
        RADIAL,
        PRESSURE,
        VISCOSITY,
        CONDUCTIVITY,
        DISSIPATION,
        FRICTIONAL_PRESSURE,
        FRICTIONAL_VISCOSITY,
        MU_I,
        NONLOCAL_FLUIDITY,
    )
}

__all__ = [
    "BOCQUET_2001",
    "BULK_LUN",
    "CONDUCTIVITY",
    "DISSIPATION",
    "FRICTIONAL_PRESSURE",
    "FRICTIONAL_VISCOSITY",
    "MU_I",
    "NONLOCAL_FLUIDITY",
    "PRESSURE",
    "RADIAL",
    "REGISTRIES",
    "VISCOSITY",
    "Closure",
    "Registry",
    "custom_closure",
]
