"""The physics: parameters, equations of motion, energy, kinematics, toppling."""

from .base import STATE_NAMES as STATE_NAMES
from .base import RollingModel as RollingModel
from .base import SymbolicSystem as SymbolicSystem
from .can import Can as Can

MODELS: dict[str, type[RollingModel]] = {"can": Can}
