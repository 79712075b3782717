"""What every model provides to the engine and the analysis.

A model is a frozen parameter object (e.g. :class:`sodacan.Can`) whose class knows

* its symbolic equations of motion ``M(q) q_ddot = f(q, q_dot)`` in SymPy
  (:meth:`RollingModel.symbolic`), from which :mod:`sodacan.engine` generates and caches
  compiled code (right-hand side, Jacobian of the flow, energy);
* a numpy route to the same quantities (:meth:`RollingModel.accelerations`,
  :meth:`RollingModel.energy`) used by the scipy oracle and by tests;
* the quadratures integrated alongside the state (``aux_names``, e.g. the position of G
  on the table) and any derived kinematic variables (:meth:`RollingModel.kinematics`).

A new model is one new module in ``sodacan/model`` subclassing :class:`RollingModel`;
nothing in the engine or the analysis needs to change.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

__all__ = ["RollingModel", "SymbolicSystem", "STATE_NAMES"]

#: State order everywhere in sodacan (paper, Section 3).
STATE_NAMES: tuple[str, ...] = ("psi", "psi_dot", "phi", "phi_dot", "theta", "theta_dot")


@dataclass(frozen=True)
class SymbolicSystem:
    """Symbolic equations of motion handed to the code generator.

    Attributes
    ----------
    q, qd : the three coordinates (psi, phi, theta) and their rates, SymPy symbols.
    params : parameter symbols, in the order of ``RollingModel.param_names``.
    M : 3 x 3 SymPy matrix, the coefficients of ``q_ddot`` (may depend on q, params).
    f : 3-vector, the right-hand side (may depend on q, qd, params).
    energy : total energy expression.
    aux_rates : rates of the quadratures named by ``RollingModel.aux_names``.
    """

    q: tuple[Any, Any, Any]
    qd: tuple[Any, Any, Any]
    params: tuple[Any, ...]
    M: Any
    f: Any
    energy: Any
    aux_rates: tuple[Any, ...]


class RollingModel(ABC):
    """Base class of the models: a frozen dataclass of parameters plus its physics."""

    #: short identifier, used in file names of the compiled-code cache
    name: ClassVar[str]
    #: quadratures integrated alongside the six states, with their initial value 0
    aux_names: ClassVar[tuple[str, ...]] = ()
    #: forms of the equations of motion this model can give (first is the default)
    forms: ClassVar[tuple[str, ...]] = ("default",)
    state_names: ClassVar[tuple[str, ...]] = STATE_NAMES

    # -- parameters ---------------------------------------------------------------
    @classmethod
    def param_names(cls) -> tuple[str, ...]:
        """Names of the parameters, in dataclass field order."""
        return tuple(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]

    def params(self) -> dict[str, float]:
        """The parameters as a dict."""
        return {n: float(getattr(self, n)) for n in self.param_names()}

    def param_vector(self) -> np.ndarray:
        """The parameters as a float64 array, the order of :meth:`param_names`."""
        return np.array([getattr(self, n) for n in self.param_names()], dtype=np.float64)

    def replace(self, **changes: float) -> "RollingModel":
        """A copy with some parameters changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    # -- physics ------------------------------------------------------------------
    @classmethod
    @abstractmethod
    def symbolic(cls, form: str | None = None) -> SymbolicSystem:
        """Symbolic equations of motion in the given form."""

    @classmethod
    def source_files(cls) -> tuple[str, ...]:
        """Files whose contents define :meth:`symbolic` (they key the code cache)."""
        import inspect

        return (inspect.getfile(cls),)

    @abstractmethod
    def accelerations(self, state: Any, form: str | None = None) -> np.ndarray:
        """``(psi_ddot, phi_ddot, theta_ddot)`` at a state (numpy)."""

    @abstractmethod
    def energy(self, state: Any) -> Any:
        """Total energy at a state or an array of states (last axis of length 6)."""

    def aux_rates(self, state: np.ndarray) -> np.ndarray:
        """Rates of the quadratures ``aux_names`` at a state (numpy)."""
        return np.zeros(len(self.aux_names))

    def kinematics(self, states: np.ndarray, aux: np.ndarray) -> dict[str, np.ndarray]:
        """Derived positions (e.g. contact point) from states and quadratures."""
        return {}

    def check_state(self, state0: Any) -> np.ndarray:
        """Validate an initial state: six finite numbers."""
        y = np.asarray(state0, dtype=np.float64)
        if y.shape != (6,):
            raise ValueError(f"the state must have 6 components {list(STATE_NAMES)}, got shape {y.shape}")
        if not np.all(np.isfinite(y)):
            raise ValueError("all components of the initial state must be finite")
        return y
