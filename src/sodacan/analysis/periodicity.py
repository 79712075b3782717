"""Periodicity of phi and the rates, from the maxima of phi located as events."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..engine.simulate import DEFAULT_TOL
from ..engine.solver import Event, solve

__all__ = ["phi_maxima", "periodicity"]


def phi_maxima(model: Any, state0: Sequence[float], t_end: float, *, tol: float = DEFAULT_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Times and states at the maxima of ``phi`` (``phi_dot`` crossing 0 downwards).

    Crossings are located on the 7th-order dense output to round-off.
    """
    y0 = np.concatenate([model.check_state(state0), np.zeros(len(model.aux_names))])
    ev = Event(3, 0.0, -1, False, "phi_max")
    sol = solve(model, y0, 0.0, float(t_end), np.array([0.0]), rtol=tol, atol=tol, events=[ev])
    return sol.event_t, sol.event_y[:, :6]


def periodicity(model: Any, state0: Sequence[float], t_end: float, *, tol: float = DEFAULT_TOL) -> dict[str, Any]:
    """How periodic the motion is: spreads of the period and of the state at the maxima.

    Returns a dict with ``n_maxima``, ``period_mean``, ``period_spread`` (max - min of the
    intervals between maxima, relative to their mean) and, for ``phi``, ``psi_dot``,
    ``theta_dot``, the spread (max - min) of their values at the maxima.  For a periodic
    phi and periodic rates (the axisymmetric can) all spreads are at round-off level.
    """
    t, y = phi_maxima(model, state0, t_end, tol=tol)
    out: dict[str, Any] = {"n_maxima": int(len(t))}
    if len(t) >= 3:
        p = np.diff(t)
        out.update(period_mean=float(p.mean()), period_spread=float(np.ptp(p) / p.mean()))
    for k, name in ((2, "phi"), (1, "psi_dot"), (5, "theta_dot")):
        out[f"{name}_spread_at_maxima"] = float(np.ptp(y[:, k])) if len(t) else float("nan")
    return out
