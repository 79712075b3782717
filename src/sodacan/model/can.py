"""The paper's system: an upright cylinder rolling without slip on its bottom rim, with
an optional point mass ``m_o`` at ``r_GE = R e_x3`` (at the height of G).

::

          ___________          e_z2 (symmetry axis), tilted by phi from e_z
         |           |
         |     G  *--E   <- point mass m_o at R e_x3, height of G
         |     |H    |
         |_____|_____|
        P  <- R ->         contact point P = G - H e_z2 - R e_x2 on the table

State order: ``[psi, psi_dot, phi, phi_dot, theta, theta_dot]`` (radians, rad/s).

References
----------
.. [1] "Chaos in a soda can", Section 2 and appendix A.
.. [2] M. Srinivasan and A. Ruina, Phys. Rev. E 78, 066609 (2008).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from . import geometry as geo
from .appendix import appendix_Q_S
from .base import RollingModel, SymbolicSystem

__all__ = ["Can"]


@dataclass(frozen=True)
class Can(RollingModel):
    """An axisymmetric cylinder (plus an optional point mass) rolling on its bottom rim.

    Parameters
    ----------
    m : mass of the cylinder.
    R : radius of the flat circular bottom.
    H : height of the cylinder's centre of mass G above the bottom; ``H = 0`` is the thin
        disk of Chaplygin, Appell and Korteweg.
    A : moment of inertia about any axis through G perpendicular to the symmetry axis.
    C : moment of inertia about the symmetry axis.
    g : acceleration due to gravity.
    m_o : point mass at ``r_GE = R e_x3`` (paper, Fig. 1c).

    Defaults are the paper's cylinder (Section 3), consistent SI units.

    Raises
    ------
    ValueError
        naming the field, for non-finite values, non-positive ``m, R, A, C, g`` or
        negative ``H, m_o``.  ``C > 2A`` (no rigid body has it) only warns.
    """

    m: float = 1.0
    R: float = 0.051
    H: float = 0.069
    A: float = 5.13e-3
    C: float = 8e-3
    g: float = 9.8
    m_o: float = 0.0

    name: ClassVar[str] = "can"
    aux_names: ClassVar[tuple[str, ...]] = ("x_G", "y_G")
    forms: ClassVar[tuple[str, ...]] = ("appendix", "derived")

    def __post_init__(self) -> None:
        for field in self.param_names():
            value = getattr(self, field)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"Can: {field} must be a number, got {value!r}") from None
            if not math.isfinite(value):
                raise ValueError(f"Can: {field} must be finite, got {value}")
            if field in ("m", "R", "A", "C", "g") and value <= 0:
                raise ValueError(f"Can: {field} must be positive, got {value}")
            if field in ("H", "m_o") and value < 0:
                raise ValueError(f"Can: {field} must be non-negative, got {value}")
            object.__setattr__(self, field, value)
        if self.C > 2 * self.A * (1 + 1e-12):
            warnings.warn(f"Can: C = {self.C} > 2A = {2 * self.A}: no rigid body has these inertias "
                          "(perpendicular-axis theorem)", stacklevel=3)

    # -- derived constants -----------------------------------------------------------
    @property
    def total_mass(self) -> float:
        """``m + m_o``."""
        return self.m + self.m_o

    # -- symbolic equations --------------------------------------------------------------
    @classmethod
    def source_files(cls) -> tuple[str, ...]:
        from . import appendix, derivation

        return (__file__, geo.__file__, appendix.__file__, derivation.__file__)

    @classmethod
    def symbolic(cls, form: str | None = None) -> SymbolicSystem:
        """Equations of motion as SymPy expressions.

        ``form="appendix"`` (default): the paper's Eqs (1)-(4) as printed.
        ``form="derived"``: the first-principles derivation of :mod:`.derivation`.
        Energy and the rates of ``x_G, y_G`` come from :mod:`.geometry` in both.
        """
        import sympy as sp

        form = form or cls.forms[0]
        if form not in cls.forms:
            raise ValueError(f"unknown form {form!r}; choose one of {cls.forms}")
        params = sp.symbols("m R H A C g m_o")
        q = sp.symbols("q_psi q_phi q_theta")
        qd = sp.symbols("psi_d phi_d theta_d")
        if form == "appendix":
            Q, S = appendix_Q_S(q[1], q[2], *qd, *params, lib=sp)
            M, f = sp.Matrix(Q), sp.Matrix(S)
        else:
            from .derivation import derived_equations

            M, f, q2, qd2, p2 = derived_equations()
            M = M.subs(dict(zip(q2 + qd2 + p2, q + qd + params)))
            f = f.subs(dict(zip(q2 + qd2 + p2, q + qd + params)))
        energy = _energy(q, qd, params, sp)
        fr = geo.frames(q[0], q[1], q[2], sp)
        w = geo.omega(*qd, fr)
        v_G = geo.velocity_G(w, params[1], params[2], fr)
        return SymbolicSystem(q=q, qd=qd, params=params, M=M, f=f, energy=energy,
                              aux_rates=(v_G[0], v_G[1]))

    def check_state(self, state0: Any) -> np.ndarray:
        """Six finite numbers with the tilt ``0 < phi < pi/2``.

        ``phi = 0`` (upright) is the singularity of the Euler angles (psi and theta turn
        about the same axis).  For ``phi < 0`` the formulas would put the contact at the
        *highest* point of the rim: the same configuration is ``(psi + pi, -phi, theta + pi)``
        with ``phi_dot`` reversed.  ``phi >= pi/2`` has the wall on the table (toppled).
        """
        y = super().check_state(state0)
        if not 0.0 < y[2] < math.pi / 2:
            hint = ("the upright can is the singularity of the Euler angles; use a small tilt" if y[2] == 0 else
                    "a negative tilt is the configuration (psi + pi, -phi, theta + pi) with phi_dot reversed"
                    if y[2] < 0 else "the wall lies on the table (toppled)")
            raise ValueError(f"the tilt phi(0) must be in (0, pi/2), got {y[2]:.6g}: {hint}")
        return y

    # -- numpy physics ---------------------------------------------------------------------
    def accelerations(self, state: Any, form: str | None = None) -> np.ndarray:
        """``(psi_ddot, phi_ddot, theta_ddot)`` at one state.

        ``form="appendix"`` solves the paper's Eqs (1)-(4); ``form="derived"`` the
        first-principles equations (slow: evaluated through SymPy, for checks only).
        """
        y = np.asarray(state, dtype=float)
        form = form or self.forms[0]
        if form == "appendix":
            Q, S = appendix_Q_S(y[2], y[4], y[1], y[3], y[5], *self.param_vector(), lib=np)
        elif form == "derived":
            Q, S = _derived_numeric()(y, self.param_vector())
        else:
            raise ValueError(f"unknown form {form!r}; choose one of {self.forms}")
        return np.linalg.solve(np.array(Q, dtype=float), np.array(S, dtype=float).ravel())

    def energy(self, state: Any) -> Any:
        """Total energy ``T + V``; ``V = 0`` when the total centre of mass is on the table.

        ``state`` may be one state or an array whose last axis has length 6.
        """
        y = np.asarray(state, dtype=float)
        return _energy((y[..., 0], y[..., 2], y[..., 4]), (y[..., 1], y[..., 3], y[..., 5]),
                       self.param_vector(), np)

    def potential(self, phi: Any, theta: Any) -> Any:
        """Potential energy ``g (m z_G + m_o z_E)`` as a function of tilt and spin angle."""
        sf = np.sin(phi)
        z_G = self.H * np.cos(phi) + self.R * sf
        return self.g * (self.total_mass * z_G + self.m_o * self.R * np.cos(theta) * sf)

    def aux_rates(self, state: np.ndarray) -> np.ndarray:
        """``(x_G_dot, y_G_dot)`` from the no-slip condition."""
        y = np.asarray(state, dtype=float)
        fr = geo.frames(y[0], y[2], y[4], np)
        v = geo.velocity_G(geo.omega(y[1], y[3], y[5], fr), self.R, self.H, fr)
        return np.array([v[0], v[1]])

    def topple_threshold(self) -> tuple[float, float]:
        """Sufficient no-toppling conditions ``(phi_star, E_star)``: ``E < E_star`` and
        ``phi < phi_star`` keep ``phi < pi/2`` for ever.

        With ``p = m / (m + m_o)``::

            phi_star = arctan(p R / H)
            E_star   = (m + m_o) g sqrt(H**2 + p**2 R**2)

        ``E_star`` is the potential energy at the lowest saddle of ``V(phi, theta)``,
        at ``theta = pi`` (point mass above the contact point), ``phi = phi_star``: the
        lowest pass from the upright basin towards ``phi = pi/2``.  The paper prints
        ``E* = m g sqrt(H**2 + p**2 R**2)``; with its own convention (potential zero when
        the *total* centre of mass is on the ground) the prefactor must be the total mass
        ``m + m_o``.  The printed value is lower by the factor ``p``: still sufficient, but
        for ``m_o = 0.3`` it would flag the paper's own Fig. 3 orbit (E = 1.0078) as
        unsafe (printed E* = 0.778, saddle 1.0112).  Both agree for ``m_o = 0``.
        """
        p = self.m / self.total_mass
        phi_star = math.atan2(p * self.R, self.H)
        E_star = self.total_mass * self.g * math.hypot(self.H, p * self.R)
        return phi_star, E_star

    def kinematics(self, states: np.ndarray, aux: np.ndarray) -> dict[str, np.ndarray]:
        """Positions on and above the table from states ``(N, 6)`` and ``(x_G, y_G)``.

        Returns ``z_G``, the contact point ``x_P, y_P``, the total centre of mass
        ``x_com, y_com, z_com`` and the point mass ``x_E, y_E, z_E``.
        """
        y = np.asarray(states, dtype=float)
        fr = geo.frames(y[..., 0], y[..., 2], y[..., 4], np)
        gp = geo.r_GP(self.R, self.H, fr)
        ge = geo.r_GE(self.R, fr)
        x_G, y_G = aux[..., 0], aux[..., 1]
        z_G = -gp[2]
        k = self.m_o / self.total_mass
        return {
            "z_G": z_G,
            "x_P": x_G + gp[0], "y_P": y_G + gp[1],
            "x_com": x_G + k * ge[0], "y_com": y_G + k * ge[1], "z_com": z_G + k * ge[2],
            "x_E": x_G + ge[0], "y_E": y_G + ge[1], "z_E": z_G + ge[2],
        }


def _energy(q: Any, qd: Any, p: Any, lib: Any) -> Any:
    """Kinetic + potential energy from the geometry, for numpy or SymPy."""
    m, R, H, A, C, g, m_o = p
    fr = geo.frames(q[0], q[1], q[2], lib)
    w = geo.omega(*qd, fr)
    v_G = geo.velocity_G(w, R, H, fr)
    v_E = tuple(a + b for a, b in zip(v_G, geo.cross(w, geo.r_GE(R, fr))))
    w_axis = geo.dot(w, fr["e_z2"])
    T = (0.5 * m * geo.dot(v_G, v_G) + 0.5 * m_o * geo.dot(v_E, v_E)
         + 0.5 * (A * (geo.dot(w, w) - w_axis**2) + C * w_axis**2))
    z_G = -geo.r_GP(R, H, fr)[2]
    z_E = z_G + geo.r_GE(R, fr)[2]
    return T + g * (m * z_G + m_o * z_E)


_DERIVED_NUMERIC: Any = None


def _derived_numeric() -> Any:
    """Numeric (lambdified) first-principles ``(M, f)``, built once per process."""
    global _DERIVED_NUMERIC
    if _DERIVED_NUMERIC is None:
        import sympy as sp

        from .derivation import derived_equations

        M, f, q, qd, params = derived_equations()
        fun = sp.lambdify((q, qd, params), (M, f), "numpy")

        def evaluate(y: np.ndarray, p: np.ndarray) -> Any:
            return fun((y[0], y[2], y[4]), (y[1], y[3], y[5]), tuple(p))

        _DERIVED_NUMERIC = evaluate
    return _DERIVED_NUMERIC
