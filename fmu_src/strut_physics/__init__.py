"""Physics of the seed's four-state switchable hydro-pneumatic strut (Giliomee 2005).

Pure Python on ``math`` (numpy only for result arrays), SI units throughout, no FMI: the FMUs
wrap this package. One module per component:

- :mod:`.gas`          equations of state of nitrogen (BWR, ideal, CoolProp)
- :mod:`.accumulator`  gas charge and energy equation; polytropic alternative
- :mod:`.hydraulics`   branch flows with inertia and losses, junction pressure
- :mod:`.damper`       two-state damper tables
- :mod:`.valves`       variable transport delays of the spring and damper valves
- :mod:`.friction`     smoothed dry friction and end stops
- :mod:`.parameters`   typed, checked parameters and the seed's two rig presets
- :mod:`.strut`        the assembly: state, derivatives, outputs, stepping
- :mod:`.rig`          the single-degree-of-freedom sprung mass
- :mod:`.quarter_car`  body, wheel and tyre (lift-off) on the strut
- :mod:`.sdof`         strut and rig coupled (co-simulation loop, monolithic reference)
- :mod:`.controller`   the semi-active control unit of four struts (switching laws, ride/handling mode)
"""

from .controller import ControllerParameters, StrutController
from .damper import DamperTables, default_tables
from .errors import (ActuatorLimitError, BottomingError, DamperTableError, GasStateError, InvalidInputError,
                     InvalidParameterError, StrokeLimitError, StrutModelError)
from .gas import BWRGas, CoolPropGas, IdealGas, make_gas_model
from .parameters import GAS_MODELS, StrutParameters, characterisation_rig, sdof_rig
from .quarter_car import QuarterCar, QuarterCarParameters
from .rig import RigParameters, SprungMass
from .strut import STATE_NAMES, Strut, StrutOutputs

# The project's one version: pyproject.toml, cosim, the FMUs (strut_fmi/registry.py), the report and
# the results sidecars all read it from here.
__version__ = "0.3.0"

__all__ = [
    "ActuatorLimitError", "BWRGas", "ControllerParameters", "StrutController",
    "BottomingError", "CoolPropGas", "DamperTableError", "DamperTables", "GAS_MODELS",
    "GasStateError", "IdealGas", "InvalidInputError", "InvalidParameterError", "QuarterCar", "QuarterCarParameters",
    "RigParameters",
    "STATE_NAMES", "SprungMass", "StrokeLimitError", "Strut", "StrutModelError", "StrutOutputs",
    "StrutParameters", "characterisation_rig", "default_tables", "make_gas_model", "sdof_rig",
    "__version__",
]
