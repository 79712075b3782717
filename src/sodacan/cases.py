"""The paper's cases: parameters and initial conditions of Figs 2, 3 and 6."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .model import Can

__all__ = ["Case", "CASES", "case"]


@dataclass(frozen=True)
class Case:
    """A named parameter set and initial state."""

    name: str
    can: Can
    state0: tuple[float, float, float, float, float, float]
    t_end: float
    description: str


_FIG23 = (0.0, 0.3, math.pi / 8, -0.8, math.pi, 0.0)
CASES: dict[str, Case] = {
    "fig2": Case("fig2", Can(m_o=0.0), _FIG23, 20.0, "axisymmetric cylinder, m_o = 0 (paper, Fig. 2)"),
    "fig3": Case("fig3", Can(m_o=0.3), _FIG23, 20.0, "asymmetric cylinder, m_o = 0.3 (paper, Fig. 3)"),
    "fig6": Case("fig6", Can(m_o=0.05), (0.0, 0.6, math.pi / 8, 0.1, math.pi, 0.0), 20.0,
                 "asymmetric cylinder, m_o = 0.05, psi_dot(0) = 0.6, phi_dot(0) = 0.1 (paper, Fig. 6)"),
}


def case(name: str) -> Case:
    """The case of that name (``fig2``, ``fig3`` or ``fig6``)."""
    try:
        return CASES[name]
    except KeyError:
        raise ValueError(f"unknown case {name!r}; choose one of {', '.join(CASES)}") from None
