"""What a sweep is: its axes, the variables it stores and the settings that identify it.

The settings (:func:`settings`) are the sweep's fingerprint: stored with the map and
compared on every resume, so a store is only ever continued by the same computation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

__all__ = ["Axis", "axis_kind", "as_axis", "MAP_TOL", "STORE_FORMAT", "VARIABLES", "variables", "settings",
           "describe_mismatch"]

#: default tolerance of maps (rtol = atol); ~3x faster than 1e-12 with the same verdicts
MAP_TOL = 1e-10
#: identifies the layout of the store (attribute ``sodacan_sweep``)
STORE_FORMAT = "sodacan-sweep/1"

#: name: (dtype, long name, units) of every per-point variable a store can hold
VARIABLES: dict[str, tuple[str, str, str]] = {
    "max_exponent": ("f8", "finite-time maximal Lyapunov exponent (Benettin, one vector)", "1/time"),
    "megno": ("f8", "mean MEGNO <Y>(t_final): ~2 regular, ~lambda t/2 chaotic", ""),
    "megno_y": ("f8", "MEGNO Y(t_final)", ""),
    "fli": ("f8", "fast Lyapunov indicator sup log|v|", ""),
    "energy_drift": ("f8", "max |E - E0| / |E0| on the record", ""),
    "E0": ("f8", "initial energy", "energy"),
    "toppled": ("i1", "a terminal event of the model (the can: phi reached pi/2) ended the run (1) or not (0)", ""),
    "t_topple": ("f8", "time of that event (NaN: did not happen)", "time"),
    "t_final": ("f8", "end of the averaging (t_end or the last renormalisation before toppling)", "time"),
    "status": ("i1", "0 reached t_end, 1 toppled, -1 step size too small, -2 too many steps, -3 error, "
                     "-5 step budget (projected)", ""),
    "steps": ("i8", "accepted integrator steps", ""),
    "relaxed_passages": ("i4", "near-singular passages integrated at a loosened tolerance", ""),
    "quad_passages": ("i4", "of those, passages integrated in quad precision (heyoka)", ""),
    "t_stop": ("f8", "time the early verdict stopped the point, <Y> clearly chaotic "
                     "(NaN: it ran to t_end or toppled)", "time"),
}
_ALWAYS = ("max_exponent", "energy_drift", "E0", "toppled", "t_topple", "t_final", "status", "steps",
           "relaxed_passages", "quad_passages")
_BY_INDICATOR = {"megno": ("megno", "megno_y"), "fli": ("fli",)}


@dataclass(frozen=True)
class Axis:
    """One axis of a sweep: ``numpy.linspace(start, stop, n)`` of parameter or state ``name``."""

    name: str
    start: float
    stop: float
    n: int

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name):
            raise ValueError(f"an axis needs a name, got {self.name!r}")
        for k in ("start", "stop"):
            v = getattr(self, k)
            if isinstance(v, bool) or not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)):
                raise ValueError(f"axis {self.name}: {k} must be a finite number, got {v!r}")
            object.__setattr__(self, k, float(v))
        if isinstance(self.n, bool) or not (isinstance(self.n, (int, np.integer)) and self.n >= 1):
            raise ValueError(f"axis {self.name}: the number of points must be a positive integer, got {self.n!r}")
        object.__setattr__(self, "n", int(self.n))
        if self.n == 1 and self.start != self.stop:
            raise ValueError(f"axis {self.name}: with one point start and stop must be equal")

    @property
    def values(self) -> np.ndarray:
        """The grid values (``start`` alone when ``n = 1``)."""
        return np.linspace(self.start, self.stop, self.n)

    def kind(self, model: Any) -> str:
        """``"parameter"`` or ``"state"`` of ``model`` (see :func:`axis_kind`)."""
        return axis_kind(model, self.name)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "start": self.start, "stop": self.stop, "n": self.n}


def as_axis(a: Any) -> Axis:
    """An :class:`Axis` from an ``Axis`` or a ``(name, start, stop, n)`` tuple."""
    if isinstance(a, Axis):
        return a
    if isinstance(a, (tuple, list)) and len(a) == 4:
        return Axis(*a)
    raise TypeError(f"an axis is an Axis(name, start, stop, n) or a (name, start, stop, n) tuple, got {a!r}")


def axis_kind(model: Any, name: str) -> str:
    """``"parameter"`` (one of ``model.sweep_params()``) or ``"state"`` (an initial condition,
    one of ``model.initial_names()``: the state components, or the bicycle's speed, lean and
    steer); ``ValueError`` naming the choices otherwise."""
    if name in model.sweep_params():
        return "parameter"
    if name in model.initial_names():
        return "state"
    raise ValueError(f"cannot vary {name!r}: choose a parameter ({', '.join(model.sweep_params())}) "
                     f"or an initial condition ({', '.join(model.initial_names())})")


def variables(indicators: Sequence[str], *, early_stop: bool = False) -> list[str]:
    """The per-point variables stored for these indicators, in a fixed order (``t_stop``
    only with an early stop, so that a default store is unchanged)."""
    names = list(_ALWAYS) + (["t_stop"] if early_stop else [])
    for ind in indicators:
        names += list(_BY_INDICATOR[ind])
    return [v for v in VARIABLES if v in names]


def settings(model: Any, state0: Sequence[float], axes: Sequence[Axis], *, t_end: float, tol: float,
             interval: float, dt: float, seed: int, indicators: Sequence[str], stop_on_topple: bool,
             form: str | None, engine: str, early_stop: Any = None, refine: Any = None,
             error_control: str = "all") -> dict[str, Any]:
    """The fingerprint of a sweep: everything its values depend on (the base value of a
    varied parameter or state component does not count).  Options that are off add no
    key, so a default sweep keeps the fingerprint it always had."""
    varied = {a.name for a in axes}
    params = {k: (None if k in varied else v) for k, v in model.params().items()}
    state = {k: (None if k in varied else float(v)) for k, v in zip(model.state_names, state0)}
    return {"format": STORE_FORMAT, "model": model.name, "structure": repr(model.structure()),
            "params": params, "state0": state,
            "axes": [a.to_dict() for a in axes], "t_end": float(t_end), "tol": float(tol),
            "interval": float(interval), "dt": float(dt), "seed": int(seed), "indicators": list(indicators),
            "stop_on_topple": bool(stop_on_topple), "form": form or model.forms[0], "engine": engine,
            **({"early_stop": early_stop.to_dict()} if early_stop is not None else {}),
            **({"refine": refine.to_dict()} if refine is not None else {}),
            **({"error_control": error_control} if error_control != "all" else {})}


def describe_mismatch(old: dict[str, Any], new: dict[str, Any]) -> str:
    """The first few settings that differ, ``key: old in the store vs new now``."""
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    parts = []
    for k in keys[:4]:
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            sub = [s for s in sorted(set(a) | set(b)) if a.get(s) != b.get(s)]
            parts.append(", ".join(f"{k}.{s}: {a.get(s)!r} in the store vs {b.get(s)!r} now" for s in sub[:3]))
        else:
            parts.append(f"{k}: {a!r} in the store vs {b!r} now")
    return "; ".join(parts)
