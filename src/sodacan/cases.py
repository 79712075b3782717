"""Presets: a named model, initial state and horizon (the command line's ``--case``).

The can's are the paper's cases (Figs 2, 3 and 6); the bicycle's are the benchmark bicycle
of Meijaard et al. (2007) at 5 m/s and an asymmetric one with a pannier.  One structure,
:class:`Case`, holds both; :data:`PRESETS` has them all by name, :data:`CASES` the paper's.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .model import Can
from .model.bicycle import Bicycle
from .model.base import Model

__all__ = ["Case", "PRESETS", "CASES", "DEFAULT_CASES", "case", "presets", "default_case"]


@dataclass(frozen=True)
class Case:
    """A named model with its initial state and horizon.

    Attributes
    ----------
    name, description : str
        The preset's name (``--case NAME``) and one line about it.
    model : Model
        The body, e.g. ``Can(m_o=0.3)`` or ``Bicycle()``.
    start : sequence of float, or mapping of str to float
        The initial state itself (the can's presets: ``psi, psi_dot, phi, ...``), or the
        initial conditions it is made from, by the model's
        :meth:`~sodacan.model.base.Model.initial_names` (the bicycle's: ``speed, roll,
        steer, roll_rate, steer_rate``; a mapping must name all of them).  A state made
        from initial conditions follows the model it is made for: :meth:`state_for` a
        bicycle of another geometry solves its pitch anew.
    t_end : float
        The default horizon.
    """

    name: str
    model: Model
    start: Sequence[float] | Mapping[str, float]
    t_end: float
    description: str

    def __post_init__(self) -> None:
        if isinstance(self.start, Mapping):
            object.__setattr__(self, "start", types.MappingProxyType({k: float(v) for k, v in self.start.items()}))
        else:
            object.__setattr__(self, "start", tuple(float(v) for v in self.start))

    @property
    def can(self) -> Model:
        """The model (its name from when every preset was a can)."""
        return self.model

    @property
    def state0(self) -> tuple[float, ...]:
        """The initial state of :attr:`model`."""
        return self.state_for(self.model)

    def state_for(self, model: Model, changes: Mapping[str, float] | None = None) -> tuple[float, ...]:
        """The initial state for ``model`` (this preset's or a changed copy), with some initial
        conditions (``model.initial_names()``) changed.

        A preset given as a state returns it (with ``changes`` applied by
        :meth:`~sodacan.model.base.Model.with_initial`); one given as initial conditions
        makes the state with ``model.with_initial`` from all of them (the coordinates it
        keeps, the bicycle's position, heading and wheel angles, are 0).
        """
        changes = dict(changes or {})
        if not isinstance(self.start, Mapping):
            return tuple(float(v) for v in model.with_initial(self.start, changes)) if changes else tuple(self.start)
        missing = [n for n in model.initial_names() if n not in self.start]
        if missing:
            raise ValueError(f"case {self.name!r} does not give the initial condition(s) {', '.join(missing)}")
        y = model.with_initial(np.zeros(model.n_state), {**self.start, **changes})
        return tuple(float(v) for v in y)


_FIG23 = (0.0, 0.3, math.pi / 8, -0.8, math.pi, 0.0)
#: the bicycle's presets start at 5 m/s, in its self-stable range (4.29 to 6.02 m/s), leaning 0.05 rad
_RIDING = {"speed": 5.0, "roll": 0.05, "steer": 0.0, "roll_rate": 0.0, "steer_rate": 0.0}
#: a 5 kg pannier 0.2 m right of the plane of symmetry (rear-frame coordinates from the rear contact, z down)
PANNIER = (5.0, 0.3, 0.2, -0.5)

#: every preset by name
PRESETS: dict[str, Case] = {c.name: c for c in (
    Case("fig2", Can(m_o=0.0), _FIG23, 20.0, "axisymmetric cylinder, m_o = 0 (paper, Fig. 2)"),
    Case("fig3", Can(m_o=0.3), _FIG23, 20.0, "asymmetric cylinder, m_o = 0.3 (paper, Fig. 3)"),
    Case("fig6", Can(m_o=0.05), (0.0, 0.6, math.pi / 8, 0.1, math.pi, 0.0), 20.0,
         "asymmetric cylinder, m_o = 0.05, psi_dot(0) = 0.6, phi_dot(0) = 0.1 (paper, Fig. 6)"),
    Case("bicycle", Bicycle(), _RIDING, 10.0,
         "the benchmark bicycle of Meijaard et al. (2007) at 5 m/s (self-stable), leaning 0.05 rad"),
    Case("pannier", Bicycle(masses=(PANNIER,)), _RIDING, 10.0,
         "the benchmark bicycle with a 5 kg pannier 0.2 m right of its plane of symmetry (asymmetric), 5 m/s, "
         "leaning 0.05 rad: it leans ever more into the pannier's side (roll 0.89 rad at t = 10)"),
)}
#: the paper's cases (the can's presets)
CASES: dict[str, Case] = {n: c for n, c in PRESETS.items() if c.model.name == "can"}
#: the preset of each model used when no ``--case`` is given
DEFAULT_CASES: dict[str, str] = {"can": "fig3", "bicycle": "bicycle"}


def case(name: str) -> Case:
    """The preset of that name (``fig2``, ``fig3``, ``fig6``; ``bicycle``, ``pannier``)."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown case {name!r}; choose one of {', '.join(PRESETS)}") from None


def presets(model: str) -> dict[str, Case]:
    """The presets of one model (by its name, ``"can"`` or ``"bicycle"``)."""
    return {n: c for n, c in PRESETS.items() if c.model.name == model}


def default_case(model: str) -> Case:
    """The preset a model starts from when no case is named (``ValueError`` for an unknown model)."""
    if model not in DEFAULT_CASES:
        raise ValueError(f"unknown model {model!r}; choose one of {', '.join(DEFAULT_CASES)}")
    return PRESETS[DEFAULT_CASES[model]]
