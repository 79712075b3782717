"""Figures of trajectories (matplotlib, imported lazily; Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_simulation", "save_figure"]


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 130) -> None:
    """Save atomically (temporary file, then rename): no half-written figure is left."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()
        _plt().close(fig)


def plot_simulation(ds: Any, path: str | Path | None = None, title: str | None = None) -> Any:
    """Four panels: phi(t); the rates psi_dot, phi_dot, theta_dot; the x-y path of G; the
    relative energy error.  Returns the figure (saved to ``path`` if given)."""
    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    t = ds.t.values
    ax[0, 0].plot(t, ds.phi.values, lw=0.8)
    ax[0, 0].set(xlabel="t (s)", ylabel=r"$\phi$ (rad)", title=r"tilt $\phi(t)$")
    for name, lab in (("psi_dot", r"$\dot\psi$"), ("phi_dot", r"$\dot\phi$"), ("theta_dot", r"$\dot\theta$")):
        ax[0, 1].plot(t, ds[name].values, lw=0.7, label=lab)
    ax[0, 1].set(xlabel="t (s)", ylabel="rate (rad/s)", title="angular rates")
    lim = np.nanpercentile(np.abs(np.concatenate([ds[n].values for n in ("psi_dot", "phi_dot", "theta_dot")])), 99.5)
    if np.isfinite(lim) and lim > 0:
        ax[0, 1].set_ylim(-1.2 * lim, 1.2 * lim)
    ax[0, 1].legend(loc="upper right", fontsize=8)
    ax[1, 0].plot(ds.x_G.values, ds.y_G.values, lw=0.6)
    ax[1, 0].plot(ds.x_G.values[:1], ds.y_G.values[:1], "go", ms=4, label="start")
    ax[1, 0].set(xlabel=r"$x_G$", ylabel=r"$y_G$", title="path of G on the table")
    ax[1, 0].set_aspect("equal", adjustable="datalim")
    ax[1, 0].legend(fontsize=8)
    E = ds.energy.values
    rel = (E - E[0]) / abs(E[0])
    ax[1, 1].plot(t, rel, lw=0.7)
    ax[1, 1].set(xlabel="t (s)", ylabel=r"$(E - E_0)/|E_0|$",
                 title=f"energy error (max {ds.attrs.get('energy_drift', np.nan):.1e})")
    a = ds.attrs
    head = title or (f"m={a.get('m')}, R={a.get('R')}, H={a.get('H')}, A={a.get('A')}, C={a.get('C')}, "
                     f"m_o={a.get('m_o')}; tol={a.get('rtol')}"
                     + (f"; toppled at t={a['t_topple']:.3f}" if a.get("toppled") else ""))
    fig.suptitle(head, fontsize=10)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig
