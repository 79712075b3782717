"""The viewer page's data for a model that draws itself (the bicycle).

The page (:mod:`._page`) draws these primitives generically when ``meta.kind`` is
``"drawing"``.  Fields besides ``meta`` and ``t``:

``focus``
    the point a following camera looks at, three numbers per frame;
``drawing.circles``
    ``{name, color, width, spokes, accent, label, c, u, v}``: the circle ``c + cos(a) u +
    sin(a) v`` (three numbers per frame each), spokes at ``a = 2 pi k / spokes``;
``drawing.lines``, ``drawing.markers``
    ``{name, color, width | size, dashed | tags, label, k, p}``: ``k`` points per frame,
    ``3 k`` numbers per frame in ``p``;
``drawing.tracks``
    ``{name, color, width, label, p}``: a point on the ground, two numbers per frame;
``series``
    ``{name, label, unit, values}``: the quantity plotted under the picture.

``meta`` has ``kind, title, info`` (the line under the title: the event note and the drifts),
``note`` (e.g. "fell at t = 1.23"), ``size`` (the body's length), ``follow`` (the camera
follows the body by default when it travels more than twice its size), ``table`` (the
ground under the whole run: centre, half width, grid step), ``local`` (grid step and half
width around a followed body), ``top`` (highest drawn point) and ``frames``, ``resampled``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._drawn import drawn_run, event_note

__all__ = ["drawing_viewer_data"]


def _nice_step(span: float) -> float:
    raw = span / 10
    k = 10 ** math.floor(math.log10(raw))
    return min((s * k for s in (1, 2, 2.5, 5, 10)), key=lambda s: abs(s - raw))


def _attr(ds: Any, key: str) -> Any:
    v = ds.attrs.get(key)
    if v is None:
        return None
    v = np.asarray(v)
    if v.ndim:
        return None
    x = v.item()
    return x if not isinstance(x, float) or math.isfinite(x) else None


def drawing_viewer_data(ds: Any, *, max_frames: int, title: str | None = None) -> dict[str, Any]:
    """The JSON-ready data of the viewer page of a run whose model draws itself."""
    t_all = np.asarray(ds["t"].values, dtype=float)
    times = None if len(t_all) <= max_frames else np.linspace(t_all[0], t_all[-1], max_frames)
    run = drawn_run(ds, times)
    d = run.drawing
    size = d.size
    dl = int(min(12, max(0, math.ceil(-math.log10(size)) + 5)))        # ~1e-5 of the body's size
    dt = float(np.min(np.diff(run.t)))
    dtt = int(min(12, max(0, math.ceil(-math.log10(dt)) + 3)))

    def flat(a: np.ndarray, digits: int = dl) -> list[float]:
        return np.round(np.asarray(a, dtype=float), digits).ravel().tolist()

    lo, hi = d.bounds()
    cx, cy = float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2
    half = max(float(hi[0] - lo[0]), float(hi[1] - lo[1])) / 2 + 0.25 * size
    travel = float(np.ptp(d.focus[:, :2], axis=0).max())
    local = 4.0 * size
    note = event_note(ds, d)
    info = [note] if note else []
    for key, label in (("energy_drift", "energy drift"), ("constraint_violation", "constraint violation")):
        v = _attr(ds, key)
        if isinstance(v, (int, float)):
            info.append(f"{label} {v:.2g}")
    meta = {
        "kind": "drawing", "title": title if title is not None else f"sodacan: {run.description}",
        "info": "  \u00b7  ".join(info), "note": note, "size": size, "follow": travel > 2 * size,
        "table": {"cx": round(cx, dl), "cy": round(cy, dl), "half": round(half, dl), "step": _nice_step(2 * half)},
        "local": {"half": local, "step": _nice_step(2 * local)},
        "top": round(float(hi[2]), dl), "frames": len(run), "resampled": times is not None,
        "description": run.description, "version": _attr(ds, "sodacan_version"),
    }
    series = None
    if d.series is not None:
        s = d.series
        series = {"name": s.name, "label": s.label or s.name, "unit": s.unit, "values": flat(s.values, 6)}
    drawing = {
        "circles": [{"name": c.name, "color": c.color, "width": c.width, "spokes": c.spokes, "accent": c.accent,
                     "label": c.label, "c": flat(c.centre), "u": flat(c.u), "v": flat(c.v)} for c in d.circles],
        "lines": [{"name": p.name, "color": p.color, "width": p.width, "dashed": p.dashed, "label": p.label,
                   "k": p.points.shape[1], "p": flat(p.points)} for p in d.lines],
        "markers": [{"name": m.name, "color": m.color, "size": m.size, "tags": list(m.tags), "label": m.label,
                     "k": m.points.shape[1], "p": flat(m.points)} for m in d.markers],
        "tracks": [{"name": r.name, "color": r.color, "width": r.width, "label": r.label,
                    "p": flat(r.points[:, :2])} for r in d.tracks],
    }
    return {"meta": meta, "t": flat(run.t, dtt), "focus": flat(d.focus), "drawing": drawing, "series": series}
