"""Exceptions of the strut physics.

Every error names the quantity and the value that caused it, so that an FMU wrapper can pass
the message to its host log unchanged.
"""


class StrutModelError(Exception):
    """Base class of every error raised by the strut physics."""


class InvalidParameterError(StrutModelError, ValueError):
    """A parameter is out of its physical range (non-positive volume, pressure, time constant...)."""


class InvalidInputError(StrutModelError, ValueError):
    """An input signal is NaN, infinite or otherwise unusable."""


class GasStateError(StrutModelError):
    """A gas model was asked for a state outside its valid range."""


class BottomingError(StrutModelError):
    """An accumulator's gas volume fell below its floor: the floating piston would bottom out."""


class StrokeLimitError(StrutModelError):
    """The strut was driven past its end stops by more than the allowed penetration."""


class DamperTableError(StrutModelError, ValueError):
    """A damper table is malformed (non-monotonic speeds, non-finite forces, wrong sign)."""


class ActuatorLimitError(StrutModelError):
    """The rig's actuator was asked for more force than it has (the seed's sweep aborted so)."""
