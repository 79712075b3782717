"""``sodacan reproduce --bicycle``: the benchmark bicycle checked, and the paper's conjecture asked.

The paper ends: "Perhaps one might conjecture that many other simple conservative
nonholonomic mechanical systems, say an idealized bicycle (e.g., Meijaard et al., 2007) will
also exhibit chaos when the mass distribution is asymmetric."  This part of the
reproduction

1. checks the Whipple bicycle (:class:`sodacan.Bicycle`) against the published benchmark:
   the eigenvalues of Table 2 of Meijaard et al. (2007) at ``v = 0 ... 10`` m/s and the weave
   and capsize speeds, computed from the nonlinear model's linearisation;
2. measures the self-stable speed range twice: from those eigenvalues, and from nonlinear
   runs of a small lean (does it die out or does the bicycle fall?);
3. asks the conjecture of a symmetric bicycle and of the same bicycle with a pannier to one
   side (a point mass on the rear frame, ``y != 0``): MEGNO and the maximal Lyapunov
   exponent over (forward speed, the pannier's lateral offset) and over (initial lean,
   initial steer) at a fixed speed, on bounded motions (runs that fall are marked, as
   toppled cans are), and Lyapunov spectra of representative motions;
4. writes ``BICYCLE.md`` (claims against measurements, the verdict on the conjecture with
   its evidence), ``bicycle_summary.json`` and the figures ``bicycle_eigenvalues``,
   ``bicycle_stability``, ``bicycle_maps``, ``bicycle_spectra`` (PNG and PDF).

A motion counts as chaotic when it stays up to the horizon, its MEGNO exceeds
:data:`MEGNO_CHAOTIC` and a longer maximal-exponent run gives ``lambda`` more than three
batch-means errors above zero.  The verdict says what was found, "not found" included.

References
----------
.. [1] J. P. Meijaard, J. M. Papadopoulos, A. Ruina and A. L. Schwab, Proc. R. Soc. A 463,
   1955-1982 (2007): Table 1 (the bicycle), Table 2 (eigenvalues, characteristic speeds).
.. [2] P. M. Cincotta and C. Simo, Astron. Astrophys. Suppl. Ser. 147, 205-228 (2000):
   MEGNO (~2 for regular quasi-periodic motion, growing as lambda t / 2 for chaotic motion,
   towards 0 for motion attracted to a stable one).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ._io import make_directory
from ._json import jsonable
from ._version import __version__

__all__ = ["BicycleHorizons", "DEFAULT", "QUICK", "MEGNO_CHAOTIC", "PANNIER", "reproduce_bicycle",
           "benchmark_check", "nonlinear_stability", "figure_eigenvalues"]

#: a run whose MEGNO exceeds this is a candidate for chaos (regular motion: ~2 or less)
MEGNO_CHAOTIC = 8.0
#: the pannier: 10 kg on the rear frame, 0.6 m above the rear contact, over the rear axle;
#: its lateral offset y is what the maps vary (y = 0: the symmetric bicycle)
PANNIER = (10.0, 0.0, 0.0, -0.6)
#: the published characteristic speeds the report compares with (Table 2 (a))
LEAN = 0.01  # the small lean (rad) of the nonlinear stability runs


@dataclass(frozen=True)
class BicycleHorizons:
    """Horizons and grid sizes of the bicycle part."""

    stability_t: float        # nonlinear stability runs: horizon
    stability_n: int          # ... and number of speeds in (0.5, 10]
    map_t: float              # MEGNO maps: horizon of every point
    map_n: int                # ... points per axis
    spectrum_t: float         # Lyapunov spectra: horizon
    confirm_t: float          # longer maximal-exponent runs of the candidates for chaos
    confirm_max: int          # ... at most this many candidates


DEFAULT = BicycleHorizons(stability_t=60.0, stability_n=39, map_t=100.0, map_n=24, spectrum_t=400.0,
                          confirm_t=1000.0, confirm_max=6)
QUICK = BicycleHorizons(stability_t=30.0, stability_n=20, map_t=40.0, map_n=8, spectrum_t=100.0,
                        confirm_t=200.0, confirm_max=2)

#: the map axes: (name, start, stop) of each of the two maps' two axes
SPEED_OFFSET_AXES = (("speed", 1.0, 10.0), ("mass1.y", -0.3, 0.3))
LEAN_STEER_AXES = (("roll", -0.6, 0.6), ("steer", -0.6, 0.6))
#: the fixed speed (m/s) of the lean/steer maps: in the benchmark's self-stable range
MAP_SPEED = 5.0
#: lateral offset (m) of the asymmetric bicycle's pannier in the lean/steer map and the spectra
OFFSET = 0.2


def bicycles() -> dict[str, Any]:
    """The bicycles of the study: the benchmark, and the benchmark with a pannier on the
    plane of symmetry (``symmetric``) or :data:`OFFSET` to its right (``asymmetric``)."""
    from .model.bicycle import Bicycle

    m, x, _, z = PANNIER
    return {"benchmark": Bicycle(), "symmetric": Bicycle(masses=((m, x, 0.0, z),)),
            "asymmetric": Bicycle(masses=((m, x, OFFSET, z),))}


# ---- 1. the benchmark --------------------------------------------------------------------------
def benchmark_check(bike: Any | None = None) -> dict[str, Any]:
    """Eigenvalues at the speeds of Table 2 and the weave and capsize speeds of ``bike``
    (default the benchmark), against the published values."""
    from .model.bicycle import Bicycle
    from .model.bicycle import benchmark as pub

    bike = Bicycle() if bike is None else bike
    ours = bike.eigenvalues(pub.TABLE2_SPEEDS)
    published = np.array([_sorted(row) for row in pub.TABLE2_EIGENVALUES])
    diff = np.abs(ours - published)
    speeds = bike.stability_speeds()
    weave, capsize = (speeds + (math.nan, math.nan))[:2]
    return {"speeds": pub.TABLE2_SPEEDS.tolist(), "ours": ours, "published": published,
            "max_abs_diff": float(np.max(diff)), "weave": weave, "capsize": capsize,
            "weave_published": pub.V_WEAVE, "capsize_published": pub.V_CAPSIZE}


def _sorted(lam: np.ndarray) -> np.ndarray:
    lam = np.asarray(lam)
    return lam[np.lexsort((lam.imag, lam.real))]


# ---- 2. the stable speed range, linear and nonlinear ---------------------------------------------
def nonlinear_stability(bike: Any, speeds: Any, t_end: float, lean: float = LEAN) -> list[dict[str, Any]]:
    """For each speed, a run from upright straight running with a lean of ``lean`` rad:
    whether it fell (and when), the largest lean over the last fifth of the run relative to
    the initial lean, the verdict ``"decays"`` (below 1/2), ``"falls"`` or ``"persists"``,
    and the linearisation's largest real part there."""
    from .engine.simulate import simulate

    rows = []
    for v in np.asarray(speeds, dtype=float):
        ds = simulate(bike, bike.upright(float(v), roll=lean), t_end, dt=0.05)
        roll = np.asarray(ds["roll"].values)
        fell = bool(ds.attrs["toppled"])
        tail = roll[int(0.8 * len(roll)):]
        ratio = float(np.max(np.abs(tail)) / lean) if len(tail) else math.nan
        verdict = "falls" if fell else ("decays" if ratio < 0.5 else "persists")
        rows.append({"speed": float(v), "fell": fell, "t_fall": float(ds.attrs["t_topple"]),
                     "tail_ratio": ratio, "verdict": verdict,
                     "max_real_eig": float(np.max(bike.eigenvalues(float(v)).real)),
                     "energy_drift": float(ds.attrs["energy_drift"]),
                     "constraint_violation": float(ds.attrs["constraint_violation"])})
    return rows


def stable_range(rows: list[dict[str, Any]], key: str) -> tuple[float, float] | None:
    """The smallest and largest speed of the longest run of consecutive stable speeds
    (``key="verdict"``: nonlinear runs that decay; ``key="max_real_eig"``: negative)."""
    ok = [(r["verdict"] == "decays") if key == "verdict" else (r[key] < 0) for r in rows]
    best: tuple[int, int] | None = None
    i = 0
    while i < len(ok):
        if ok[i]:
            j = i
            while j + 1 < len(ok) and ok[j + 1]:
                j += 1
            if best is None or j - i > best[1] - best[0]:
                best = (i, j)
            i = j + 1
        else:
            i += 1
    return None if best is None else (rows[best[0]]["speed"], rows[best[1]]["speed"])


# ---- 3. the conjecture --------------------------------------------------------------------------
def conjecture_maps(h: BicycleHorizons, root: Path, progress: bool = False) -> dict[str, Any]:
    """The MEGNO maps: (speed, pannier offset) from a small lean, and (lean, steer) at
    :data:`MAP_SPEED` for the symmetric and the asymmetric bicycle (stores under ``root``,
    resumable)."""
    from .analysis.sweep import open_map, sweep

    b = bicycles()
    maps = {}
    jobs = {
        "speed_offset": (b["symmetric"], b["symmetric"].upright(5.0, roll=LEAN),
                         [(n, a, z, h.map_n) for n, a, z in SPEED_OFFSET_AXES]),
        "lean_steer_symmetric": (b["symmetric"], b["symmetric"].upright(MAP_SPEED),
                                 [(n, a, z, h.map_n) for n, a, z in LEAN_STEER_AXES]),
        "lean_steer_asymmetric": (b["asymmetric"], b["asymmetric"].upright(MAP_SPEED),
                                  [(n, a, z, h.map_n) for n, a, z in LEAN_STEER_AXES]),
    }
    for name, (bike, y0, axes) in jobs.items():
        store = root / f"{name}.zarr"
        sweep(bike, y0, axes, h.map_t, store=store, workers=None, progress=progress)
        maps[name] = open_map(store)
    return maps


def candidates(maps: dict[str, Any], limit: int) -> list[dict[str, Any]]:
    """The map points that stayed up and whose MEGNO exceeds :data:`MEGNO_CHAOTIC`, largest
    MEGNO first (at most ``limit``)."""
    out = []
    for name, ds in maps.items():
        meg = np.asarray(ds["megno"].values)
        up = np.asarray(ds["toppled"].values) == 0
        hits = np.argwhere(up & np.isfinite(meg) & (meg > MEGNO_CHAOTIC))
        dims = list(ds["megno"].dims)
        for idx in hits:
            point = {d: float(ds[d].values[i]) for d, i in zip(dims, idx)}
            out.append({"map": name, "point": point, "megno": float(meg[tuple(idx)])})
    out.sort(key=lambda r: -r["megno"])
    return out[:limit]


def confirm(candidate: dict[str, Any], t_end: float) -> dict[str, Any]:
    """A longer maximal-exponent run of a candidate (with its batch-means error)."""
    from .analysis.lyapunov import max_exponent

    bike, y0 = _point_state(candidate)
    r = max_exponent(bike, y0, t_end, tol=1e-10)
    lam, err = float(r.attrs["max_exponent"]), float(r.attrs.get("max_exponent_error", math.nan))
    fell = bool(r.attrs.get("toppled", 0))
    return {**candidate, "lambda": lam, "error": err, "fell": fell,
            "chaotic": bool(not fell and lam > 3 * err and lam > 0)}


def _point_state(candidate: dict[str, Any]) -> tuple[Any, np.ndarray]:
    b = bicycles()
    p = candidate["point"]
    if candidate["map"] == "speed_offset":
        bike = b["symmetric"].replace(**{"mass1.y": p["mass1.y"]})
        return bike, bike.upright(p["speed"], roll=LEAN)
    bike = b["symmetric" if candidate["map"].endswith("_symmetric") else "asymmetric"]
    return bike, bike.upright(MAP_SPEED, roll=p["roll"], steer=p["steer"])


#: the motions whose full Lyapunov spectra the report gives
SPECTRUM_CASES = {
    "symmetric, 5 m/s, lean 0.3": ("symmetric", 5.0, 0.3, 0.0),
    "asymmetric, 5 m/s, lean 0.3": ("asymmetric", 5.0, 0.3, 0.0),
    "asymmetric, 8 m/s, upright": ("asymmetric", 8.0, 0.0, 0.0),
}


def spectra(h: BicycleHorizons) -> dict[str, Any]:
    """Lyapunov spectra (all 11 exponents) of :data:`SPECTRUM_CASES`."""
    from .analysis.lyapunov import lyapunov_spectrum

    b = bicycles()
    out = {}
    for label, (which, v, roll, steer) in SPECTRUM_CASES.items():
        bike = b[which]
        out[label] = lyapunov_spectrum(bike, bike.upright(v, roll=roll, steer=steer), h.spectrum_t, tol=1e-10)
    return out
