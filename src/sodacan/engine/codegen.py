"""Generate, cache on disk and import the compiled engine of a model.

From a model's :class:`~sodacan.model.base.SymbolicSystem` this writes one Python module
of numba functions:

* ``rhs_state(t, y, p, dy)``: the six first-order equations plus the model's quadratures
  (``aux_names``), ``q_ddot = M^-1 f`` with ``M^-1`` from its adjugate;
* ``jac6(y, p, J)``: the 6 x 6 Jacobian of the flow's vector field, exact, from SymPy
  derivatives ``d q_ddot / d x = M^-1 (df/dx - dM/dx q_ddot)``;
* ``rhs_tangent(t, Y, p, dY)``: the state plus ``k`` tangent vectors (variational
  equations ``dV/dt = J V``), ``Y = [y, V[:, 0], ..., V[:, k-1]]``;
* ``energy(y, p)``;
* the DOP853 integrator of :mod:`._dop853_template`, instantiated for ``rhs_state``
  (suffix ``_state``) and ``rhs_tangent`` (suffix ``_tangent``).

The module is written to ``$SODACAN_CACHE_DIR`` (default ``~/.cache/sodacan``) under a
name keyed by the SHA-256 of the model's source files, this file, the template and the
numba version, and numba caches its machine code beside it: a new process loads both
without SymPy or LLVM compilation.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

__all__ = ["cache_dir", "load_engine_module", "generate_source"]

_TEMPLATE = Path(__file__).with_name("_dop853_template.py")
_LOADED: dict[str, ModuleType] = {}


def cache_dir() -> Path:
    """Directory of generated code: ``$SODACAN_CACHE_DIR`` or ``~/.cache/sodacan``."""
    env = os.environ.get("SODACAN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sodacan"


def _key(model_cls: type, form: str) -> str:
    import numba

    h = hashlib.sha256()
    for f in (*model_cls.source_files(), __file__, str(_TEMPLATE)):
        h.update(Path(f).read_bytes())
    h.update(f"{model_cls.__name__}|{form}|{numba.__version__}|{sys.version_info[:2]}".encode())
    return h.hexdigest()[:16]


_BY_CLASS: dict[tuple[type, str], ModuleType] = {}


def load_engine_module(model_cls: type, form: str | None = None) -> ModuleType:
    """The compiled engine module of a model class in a form (generated if not cached)."""
    form = form or model_cls.forms[0]
    if (model_cls, form) in _BY_CLASS:  # hot path: no hashing of source files
        return _BY_CLASS[(model_cls, form)]
    if form not in model_cls.forms:
        raise ValueError(f"unknown form {form!r}; choose one of {model_cls.forms}")
    module = _load(model_cls, form)
    _BY_CLASS[(model_cls, form)] = module
    return module


def _load(model_cls: type, form: str) -> ModuleType:
    key = _key(model_cls, form)
    modname = f"sodacan_gen_{model_cls.name}_{form}_{key}"
    if modname in _LOADED:
        return _LOADED[modname]
    directory = cache_dir()
    path = directory / f"{modname}.py"
    if not path.exists():
        directory.mkdir(parents=True, exist_ok=True)
        source = generate_source(model_cls.symbolic(form), len(model_cls.aux_names))
        fd, tmp = tempfile.mkstemp(dir=directory, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        os.replace(tmp, path)  # atomic: concurrent workers never see half a file
    spec = importlib.util.spec_from_file_location(modname, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    spec.loader.exec_module(module)
    _LOADED[modname] = module
    return module


# --------------------------------------------------------------------------------------
def _emit(sp: Any, exprs: list[Any], names: list[str], indent: str = "    ") -> list[str]:
    """Common-subexpression-eliminated assignments ``name = expr``."""
    from sympy.printing.pycode import pycode

    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_x"), optimizations="basic")
    lines = [f"{indent}{s} = {pycode(e, fully_qualified_modules=True)}" for s, e in repl]
    lines += [f"{indent}{n} = {pycode(e, fully_qualified_modules=True)}" for n, e in zip(names, reduced)]
    return lines


def generate_source(system: Any, n_aux: int) -> str:
    """Python source of the numba engine module for a symbolic system."""
    import sympy as sp

    q, qd, params = system.q, system.qd, system.params
    xs = [q[0], qd[0], q[1], qd[1], q[2], qd[2]]  # state order
    names = {q[0]: "psi", q[1]: "phi", q[2]: "theta", qd[0]: "psi_d", qd[1]: "phi_d", qd[2]: "theta_d"}
    trig: dict[Any, Any] = {}
    for c, nm in ((q[0], "psi"), (q[1], "phi"), (q[2], "theta")):
        trig[sp.sin(c)] = sp.Symbol(f"s_{nm}")
        trig[sp.cos(c)] = sp.Symbol(f"c_{nm}")
    ren = {s: sp.Symbol(names[s]) for s in names}
    ren.update({s: sp.Symbol(f"p_{s.name}") for s in params})

    def prep(e: Any) -> Any:
        return sp.sympify(e).subs(trig).subs(ren)

    M = sp.Matrix(system.M)
    f = sp.Matrix(system.f)
    a = sp.symbols("a0 a1 a2")
    header = ["    " + ", ".join(f"p_{s.name}" for s in params) + " = " + ", ".join(f"p[{i}]" for i in range(len(params))),
              "    psi, psi_d, phi, phi_d, theta, theta_d = y[0], y[1], y[2], y[3], y[4], y[5]",
              "    s_psi, c_psi = math.sin(psi), math.cos(psi)",
              "    s_phi, c_phi = math.sin(phi), math.cos(phi)",
              "    s_theta, c_theta = math.sin(theta), math.cos(theta)"]
    Mf_names = [f"M{i}{j}" for i in range(3) for j in range(3)] + ["f0", "f1", "f2"]
    Mf = [prep(M[i, j]) for i in range(3) for j in range(3)] + [prep(f[i]) for i in range(3)]
    solve = ["    (a0, a1, a2), det, inv = _solve3(M00, M01, M02, M10, M11, M12, M20, M21, M22, f0, f1, f2)"]

    # Jacobian: r_j = df/dx_j - dM/dx_j a
    r_exprs, r_names = [], []
    for j, x in enumerate(xs):
        for i in range(3):
            e = sp.diff(f[i], x) - sum(sp.diff(M[i, k], x) * a[k] for k in range(3))
            r_exprs.append(prep(e))
            r_names.append(f"r{j}_{i}")

    out = ["# Generated by sodacan.engine.codegen: do not edit (regenerated when the model changes).",
           "import math", "import numpy as np", "from numba import njit", "",
           f"N_AUX = {n_aux}", "",
           "@njit(cache=True, error_model='numpy', inline='always')",
           "def _solve3(m00, m01, m02, m10, m11, m12, m20, m21, m22, b0, b1, b2):",
           "    c00 = m11 * m22 - m12 * m21",
           "    c01 = m12 * m20 - m10 * m22",
           "    c02 = m10 * m21 - m11 * m20",
           "    det = m00 * c00 + m01 * c01 + m02 * c02",
           "    d = 1.0 / det",
           "    i00, i01, i02 = c00 * d, (m02 * m21 - m01 * m22) * d, (m01 * m12 - m02 * m11) * d",
           "    i10, i11, i12 = c01 * d, (m00 * m22 - m02 * m20) * d, (m02 * m10 - m00 * m12) * d",
           "    i20, i21, i22 = c02 * d, (m01 * m20 - m00 * m21) * d, (m00 * m11 - m01 * m10) * d",
           "    x0 = i00 * b0 + i01 * b1 + i02 * b2",
           "    x1 = i10 * b0 + i11 * b1 + i12 * b2",
           "    x2 = i20 * b0 + i21 * b1 + i22 * b2",
           "    return (x0, x1, x2), det, (i00, i01, i02, i10, i11, i12, i20, i21, i22)", "",
           "@njit(cache=True, error_model='numpy')",
           "def accel(y, p):",
           *header, *_emit(sp, Mf, Mf_names), *solve,
           "    return a0, a1, a2", "",
           "@njit(cache=True, error_model='numpy')",
           "def rhs_state(t, y, p, dy):",
           *header, *_emit(sp, Mf, Mf_names), *solve,
           "    dy[0] = psi_d", "    dy[1] = a0", "    dy[2] = phi_d", "    dy[3] = a1",
           "    dy[4] = theta_d", "    dy[5] = a2"]
    if n_aux:
        aux = [prep(e) for e in system.aux_rates]
        out += _emit(sp, aux, [f"dy[{6 + i}]" for i in range(n_aux)])
    out += ["", "@njit(cache=True, error_model='numpy')",
            "def jac6(y, p, J):",
            "    \"\"\"Fill J with the 6 x 6 Jacobian of the vector field; return the accelerations.\"\"\"",
            *header, *_emit(sp, Mf, Mf_names), *solve,
            "    (i00, i01, i02, i10, i11, i12, i20, i21, i22) = inv",
            *_emit(sp, r_exprs, r_names),
            "    for i in range(6):",
            "        for j in range(6):",
            "            J[i, j] = 0.0",
            "    J[0, 1] = 1.0", "    J[2, 3] = 1.0", "    J[4, 5] = 1.0"]
    for j in range(6):
        for row, irow in ((1, 0), (3, 1), (5, 2)):
            out.append(f"    J[{row}, {j}] = i{irow}0 * r{j}_0 + i{irow}1 * r{j}_1 + i{irow}2 * r{j}_2")
    out += ["    return a0, a1, a2", "",
            "@njit(cache=True, error_model='numpy')",
            "def rhs_tangent(t, Y, p, dY):",
            "    J = np.empty((6, 6))",
            "    a = jac6(Y, p, J)",
            "    dY[0] = Y[1]", "    dY[2] = Y[3]", "    dY[4] = Y[5]",
            "    dY[1] = a[0]", "    dY[3] = a[1]", "    dY[5] = a[2]",
            "    k = (Y.size - 6) // 6",
            "    for v in range(k):",
            "        o = 6 + 6 * v",
            "        # rows 0, 2, 4 of J select the rates: d(dq)/dt = d(qdot)",
            "        dY[o] = Y[o + 1]", "        dY[o + 2] = Y[o + 3]", "        dY[o + 4] = Y[o + 5]",
            "        for i in (1, 3, 5):",
            "            acc = 0.0",
            "            for j in range(6):",
            "                acc += J[i, j] * Y[o + j]",
            "            dY[o + i] = acc", "",
            "@njit(cache=True, error_model='numpy')",
            "def energy(y, p):",
            *header, *_emit(sp, [prep(system.energy)], ["E"]),
            "    return E", ""]
    template = _TEMPLATE.read_text()
    common, per_system = template.split("# ---- per-system ----")
    common = common.split("# ---- common ----")[1]
    out.append(common)
    for fname, suf in (("rhs_state", "_state"), ("rhs_tangent", "_tangent")):
        out.append(per_system.replace("__F__", fname).replace("__SUF__", suf))
    return "\n".join(out)
