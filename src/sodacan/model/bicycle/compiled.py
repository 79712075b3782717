"""The bicycle's compiled engine module: the source :meth:`Bicycle.engine_source` returns.

The can's engine is generated from ``M(q) q_ddot = f`` in the interleaved state layout
(:func:`sodacan.engine.codegen.generate_source`).  The bicycle's equations are Kane's
nonholonomic equations in the independent speeds, with the dependent speeds from a linear
solve (:mod:`.derivation`), so it writes its own module with the same functions:

* ``_field(y, p, dy)``: ``d state / dt`` of the 11-component state, written once for any
  number type: the entries of ``A(q)`` (5 x 8) from SymPy with common subexpressions; the
  dependent speeds ``u_d = C_d u_i`` with ``C_d = -A_d^{-1} A_i`` (Gauss-Jordan inverse of the
  5 x 5 block ``A_d``, partial pivoting on the real part); ``M, F, b`` at the full speeds;
  ``p_d = A_d^{-1} b``; Kane's reduced equations ``C^T M C u_i_dot = C^T (F - M p)`` solved by
  the adjugate; the coordinates' rates from the kinematic equations;
* ``rhs_state``: ``_field`` in float64;
* ``jac`` and ``rhs_tangent``: the 11 x 11 Jacobian by complex-step differentiation,
  ``J e_j = Im f(y + i h e_j) / h`` with ``h = 1e-30`` (Squire and Trapp 1998): exact to
  rounding, no subtraction error, because every operation of ``_field`` is analytic (the
  pivot choice reads only real parts, so it is the same as the real evaluation's);
* ``rhs_direction``: ``J v = Im f(y + i h v) / h``, one complex evaluation per vector;
* ``energy(y, p)`` and ``constraint(y, p)`` (the front contact's height: the holonomic
  constraint's residual);
* the DOP853 integrators (:func:`sodacan.engine.codegen.integrators_source`).

References
----------
.. [1] W. Squire and G. Trapp, "Using complex variables to estimate derivatives of real
   functions", SIAM Review 40, 110-112 (1998).
.. [2] T. R. Kane and D. A. Levinson, *Dynamics: Theory and Applications* (1985), Ch. 4.
"""

from __future__ import annotations

from typing import Any

from .derivation import DEPENDENT, INDEPENDENT, Q_NAMES, U_NAMES, whipple_equations

__all__ = ["engine_source", "COMPLEX_STEP"]

#: the complex step of the derivatives
COMPLEX_STEP = 1e-30

_N = len(Q_NAMES) + len(INDEPENDENT)          # 11
_IND = [U_NAMES.index(n) for n in INDEPENDENT]
_DEP = [U_NAMES.index(n) for n in DEPENDENT]


def _printer() -> Any:
    from sympy.printing.numpy import NumPyPrinter

    return NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})


def _block(sp: Any, exprs: list[Any], names: list[str], prefix: str, indent: str = "    ") -> list[str]:
    """CSE'd assignments ``name = expr`` printed for numpy functions (complex-safe)."""
    printer = _printer()
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), optimizations="basic")
    lines = [f"{indent}{s} = {printer.doprint(e)}" for s, e in repl]
    lines += [f"{indent}{nm} = {printer.doprint(e)}" for nm, e in zip(names, reduced)]
    return lines


def engine_source(n_masses: int) -> str:
    """Python source of the bicycle's numba engine module with ``n_masses`` point masses."""
    import sympy as sp

    from ...engine.codegen import _INVERT, integrators_source

    eq = whipple_equations(n_masses)
    qn = {s: sp.Symbol(f"q_{s.name}") for s in eq.q}
    un = {s: sp.Symbol(f"u_{i}") for i, s in enumerate(eq.u)}
    pn = {s: sp.Symbol(f"p_{s.name}") for s in eq.params}
    trig = {}
    for s in eq.q:
        trig[sp.sin(s)] = sp.Symbol(f"s_{s.name}")
        trig[sp.cos(s)] = sp.Symbol(f"c_{s.name}")
    ren = {**qn, **un, **pn}

    def prep(e: Any) -> Any:
        return sp.sympify(e).subs(trig).xreplace(ren)

    header = [f"    p_{s.name} = p[{i}]" for i, s in enumerate(eq.params)]
    coords = [f"    q_{s.name} = y[{i}]" for i, s in enumerate(eq.q)]
    coords += [f"    s_{s.name} = numpy.sin(q_{s.name})\n    c_{s.name} = numpy.cos(q_{s.name})"
               for s in eq.q if s.name in ("yaw", "roll", "pitch", "steer")]
    nq = len(eq.q)

    A = sp.Matrix(eq.A)
    a_names = [f"A{i}_{j}" for i in range(A.rows) for j in range(A.cols)]
    a_block = _block(sp, [prep(A[i, j]) for i in range(A.rows) for j in range(A.cols)], a_names, "_a")
    M, F, b = sp.Matrix(eq.M), sp.Matrix(eq.F), sp.Matrix(eq.b)
    m_names = [f"M{i}_{j}" for i in range(8) for j in range(8)]
    mfb = ([prep(M[i, j]) for i in range(8) for j in range(8)] + [prep(F[i]) for i in range(8)]
           + [prep(b[i]) for i in range(b.rows)] + [prep(k) for k in eq.kinematics])
    mfb_names = m_names + [f"F{i}" for i in range(8)] + [f"b{i}" for i in range(b.rows)] + \
        [f"qd{i}" for i in range(nq)]
    mfb_block = _block(sp, mfb, mfb_names, "_m")

    nd, ni = len(_DEP), len(_IND)
    body = ["@njit(cache=True, error_model='numpy')",
            "def _field(y, p, dy):",
            "    \"\"\"d state / dt at y (float64 or complex128), written into dy.\"\"\"",
            *header, *coords, *a_block,
            f"    Ad = np.empty(({nd}, {nd}), dtype=y.dtype)",
            f"    Ai = np.empty(({nd}, {ni}), dtype=y.dtype)"]
    for r in range(nd):
        body += [f"    Ad[{r}, {c}] = A{r}_{j}" for c, j in enumerate(_DEP)]
        body += [f"    Ai[{r}, {c}] = A{r}_{j}" for c, j in enumerate(_IND)]
    body += ["    inv = _invert(Ad)",
             f"    Cd = np.zeros(({nd}, {ni}), dtype=y.dtype)",
             f"    for r in range({nd}):",
             f"        for c in range({ni}):",
             "            acc = 0.0 * Ad[0, 0]",
             f"            for k in range({nd}):",
             "                acc -= inv[r, k] * Ai[k, c]",
             "            Cd[r, c] = acc"]
    # full speeds
    for k, i in enumerate(_IND):
        body.append(f"    u_{i} = y[{nq + k}]")
    for r, i in enumerate(_DEP):
        body.append(f"    u_{i} = " + " + ".join(f"Cd[{r}, {c}] * y[{nq + c}]" for c in range(ni)))
    body += mfb_block
    body += [f"    bv = np.empty({nd}, dtype=y.dtype)"]
    body += [f"    bv[{r}] = b{r}" for r in range(nd)]
    # C (8 x 3) and p (8) as scalars
    for i in range(8):
        for c in range(ni):
            if i in _IND:
                body.append(f"    C{i}_{c} = {1.0 if _IND.index(i) == c else 0.0}")
            else:
                body.append(f"    C{i}_{c} = Cd[{_DEP.index(i)}, {c}]")
    body.append(f"    pd = np.zeros({nd}, dtype=y.dtype)")
    body += [f"    for r in range({nd}):",
             f"        for k in range({nd}):",
             "            pd[r] += inv[r, k] * bv[k]"]
    for i in range(8):
        body.append(f"    P{i} = " + ("0.0" if i in _IND else f"pd[{_DEP.index(i)}]"))
    # MC = M C (8 x 3), r = F - M p (8)
    for i in range(8):
        for c in range(ni):
            body.append(f"    MC{i}_{c} = " + " + ".join(f"M{i}_{k} * C{k}_{c}" for k in range(8)))
        body.append(f"    R{i} = F{i} - (" + " + ".join(f"M{i}_{k} * P{k}" for k in range(8)) + ")")
    for a in range(ni):
        for c in range(ni):
            body.append(f"    m{a}{c} = " + " + ".join(f"C{k}_{a} * MC{k}_{c}" for k in range(8)))
        body.append(f"    f{a} = " + " + ".join(f"C{k}_{a} * R{k}" for k in range(8)))
    body += ["    (a0, a1, a2), det, _ = _solve3(m00, m01, m02, m10, m11, m12, m20, m21, m22, f0, f1, f2)"]
    body += [f"    dy[{i}] = qd{i}" for i in range(nq)]
    body += [f"    dy[{nq + k}] = a{k}" for k in range(ni)]
    body.append("")

    energy_block = _block(sp, [prep(eq.energy)], ["E"], "_e")
    hol_block = _block(sp, [prep(eq.holonomic)], ["h"], "_h")
    speeds = []
    for i in range(8):
        speeds.append(f"    u_{i} = uu[{i}]")
    h = repr(COMPLEX_STEP)
    out = ["# Generated by sodacan.model.bicycle.compiled: do not edit (regenerated when the model changes).",
           "import math", "import numpy", "import numpy as np", "from numba import njit", "",
           f"N_STATE = {_N}", f"N_DOF = {ni}", "N_AUX = 0", f"COMPLEX_STEP = {h}", "",
           *_SOLVE3_GENERIC, *_INVERT, *body,
           "@njit(cache=True, error_model='numpy')",
           "def rhs_state(t, y, p, dy):",
           "    _field(y, p, dy)", "",
           "@njit(cache=True, error_model='numpy')",
           "def jac(y, p, J):",
           f"    \"\"\"Fill J with the {_N} x {_N} Jacobian (complex step).\"\"\"",
           f"    yc = np.empty({_N}, dtype=np.complex128)",
           f"    dc = np.empty({_N}, dtype=np.complex128)",
           f"    for j in range({_N}):",
           f"        for i in range({_N}):",
           "            yc[i] = y[i]",
           f"        yc[j] = complex(y[j], {h})",
           "        _field(yc, p, dc)",
           f"        for i in range({_N}):",
           f"            J[i, j] = dc[i].imag / {h}", "",
           "@njit(cache=True, error_model='numpy')",
           "def rhs_tangent(t, Y, p, dY):",
           f"    J = np.empty(({_N}, {_N}))",
           f"    jac(Y[:{_N}], p, J)",
           f"    _field(Y[:{_N}], p, dY[:{_N}])",
           f"    k = (Y.size - {_N}) // {_N}",
           "    for v in range(k):",
           f"        o = {_N} + {_N} * v",
           f"        for i in range({_N}):",
           "            acc = 0.0",
           f"            for j in range({_N}):",
           "                acc += J[i, j] * Y[o + j]",
           "            dY[o + i] = acc", "",
           "@njit(cache=True, error_model='numpy')",
           "def rhs_direction(t, Y, p, dY):",
           "    \"\"\"As rhs_tangent, each J v = Im f(y + i h v) / h (one complex evaluation).\"\"\"",
           f"    _field(Y[:{_N}], p, dY[:{_N}])",
           f"    yc = np.empty({_N}, dtype=np.complex128)",
           f"    dc = np.empty({_N}, dtype=np.complex128)",
           f"    k = (Y.size - {_N}) // {_N}",
           "    for v in range(k):",
           f"        o = {_N} + {_N} * v",
           f"        for i in range({_N}):",
           f"            yc[i] = complex(Y[i], {h} * Y[o + i])",
           "        _field(yc, p, dc)",
           f"        for i in range({_N}):",
           f"            dY[o + i] = dc[i].imag / {h}", "",
           "@njit(cache=True, error_model='numpy')",
           "def energy_at(y, uu, p):",
           "    \"\"\"Total energy at coordinates y[:8] and all 8 speeds uu.\"\"\"",
           *header, *coords, *speeds, *energy_block,
           "    return E", "",
           "@njit(cache=True, error_model='numpy')",
           "def speeds(y, p):",
           "    \"\"\"All 8 generalised speeds at a state (the dependent ones from the constraints).\"\"\"",
           *header, *coords, *a_block,
           f"    Ad = np.empty(({nd}, {nd}))",
           f"    rhs = np.zeros({nd})"]
    for r in range(nd):
        out += [f"    Ad[{r}, {c}] = A{r}_{j}" for c, j in enumerate(_DEP)]
        out.append(f"    rhs[{r}] = -(" + " + ".join(f"A{r}_{j} * y[{nq + c}]" for c, j in enumerate(_IND)) + ")")
    out += ["    ud = np.linalg.solve(Ad, rhs)",
            "    uu = np.empty(8)"]
    out += [f"    uu[{i}] = y[{nq + _IND.index(i)}]" if i in _IND else f"    uu[{i}] = ud[{_DEP.index(i)}]"
            for i in range(8)]
    out += ["    return uu", "",
            "@njit(cache=True, error_model='numpy')",
            "def energy(y, p):",
            "    return energy_at(y, speeds(y, p), p)", "",
            "@njit(cache=True, error_model='numpy')",
            "def energies(Y, p):",
            "    out = np.empty(Y.shape[0])",
            "    for i in range(Y.shape[0]):",
            "        out[i] = energy(Y[i], p)",
            "    return out", "",
            "@njit(cache=True, error_model='numpy')",
            "def constraint(y, p):",
            "    \"\"\"The front contact's height above the ground (m): the holonomic residual.\"\"\"",
            *header, *coords, *hol_block,
            "    return -h", "",
            "@njit(cache=True, error_model='numpy')",
            "def constraints(Y, p):",
            "    out = np.empty(Y.shape[0])",
            "    for i in range(Y.shape[0]):",
            "        out[i] = constraint(Y[i], p)",
            "    return out", ""]
    out.append(integrators_source())
    return "\n".join(out)


#: Cramer's rule with the cofactors applied to ``b`` before the division (the bicycle's
#: rounding; the can's ``_solve3`` in codegen forms the inverse, which its Jacobian reuses)
_SOLVE3_GENERIC = [
    "@njit(cache=True, error_model='numpy', inline='always')",
    "def _solve3(m00, m01, m02, m10, m11, m12, m20, m21, m22, b0, b1, b2):",
    "    c00 = m11 * m22 - m12 * m21",
    "    c01 = m12 * m20 - m10 * m22",
    "    c02 = m10 * m21 - m11 * m20",
    "    det = m00 * c00 + m01 * c01 + m02 * c02",
    "    d = 1.0 / det",
    "    x0 = (c00 * b0 + (m02 * m21 - m01 * m22) * b1 + (m01 * m12 - m02 * m11) * b2) * d",
    "    x1 = (c01 * b0 + (m00 * m22 - m02 * m20) * b1 + (m02 * m10 - m00 * m12) * b2) * d",
    "    x2 = (c02 * b0 + (m01 * m20 - m00 * m21) * b1 + (m00 * m11 - m01 * m10) * b2) * d",
    "    return (x0, x1, x2), det, d", ""]

