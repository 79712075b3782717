"""A run of a model that draws itself (:meth:`sodacan.model.Model.drawing`), at chosen times.

The states and quadratures are interpolated linearly between the run's samples and handed
to the model's own :meth:`~sodacan.model.Model.drawing`: the positions of every drawn
primitive come from the model (for the bicycle, its frames and kinematics); nothing here
knows the body.  The animation (:mod:`._drawing_scene`) and the viewer page
(:mod:`._drawing_view`) render the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..model.drawing import Drawing
from ._shapes import _model, check_trajectory

__all__ = ["DrawnRun", "drawn_run", "event_note"]


@dataclass(frozen=True)
class DrawnRun:
    """The drawing of a run at times ``t`` (length N): ``drawing`` has N frames."""

    t: np.ndarray
    drawing: Drawing
    description: str

    def __len__(self) -> int:
        return len(self.t)


def drawn_run(ds: Any, times: Sequence[float] | np.ndarray | None = None) -> DrawnRun:
    """The model's drawing of a trajectory Dataset at ``times`` (default: its own samples;
    ``ValueError`` outside the run's time range)."""
    check_trajectory(ds)
    model = _model(ds)
    t_all = np.asarray(ds["t"].values, dtype=float)
    names = list(model.state_names) + list(model.aux_names)
    cols = {n: np.asarray(ds[n].values, dtype=float) for n in names}
    if times is None:
        t = t_all
    else:
        t = np.asarray(times, dtype=float).ravel()
        if t.size and (t.min() < t_all[0] - 1e-9 or t.max() > t_all[-1] + 1e-9):
            raise ValueError(f"times must lie in [{t_all[0]:g}, {t_all[-1]:g}]")
        cols = {n: np.interp(t, t_all, c) for n, c in cols.items()}
    states = np.stack([cols[n] for n in model.state_names], axis=-1)
    aux = np.stack([cols[n] for n in model.aux_names], axis=-1) if model.aux_names else np.empty((len(t), 0))
    drawing = model.drawing(states, aux)
    if not isinstance(drawing, Drawing) or len(drawing) != len(t):
        raise ValueError(f"the {model.name} model's drawing is not a Drawing of {len(t)} frames")
    return DrawnRun(t=t, drawing=drawing, description=model.describe())


def event_note(ds: Any, drawing: Drawing) -> str | None:
    """``"fell at t = 1.234"`` (the drawing's ``event_label``) for a run that ended at its
    model's terminal event, else None."""
    a = ds.attrs
    if not bool(np.asarray(a.get("toppled", 0)).item()):
        return None
    t = a.get("t_topple")
    try:
        t = float(np.asarray(t).item())
    except (TypeError, ValueError):
        return drawing.event_label
    return f"{drawing.event_label} at t = {t:.4g}" if math.isfinite(t) else drawing.event_label
