"""A GIF (or MP4) of a run, drawn with matplotlib's Agg canvas.

A run of a model with its own :meth:`~sodacan.model.Model.drawing` (the bicycle: wheels,
frame, fork, rider, contact points and their tracks) is drawn from that drawing alone by
:mod:`sodacan.viz._drawing_scene`, in the same view and layout as the can.

The can is drawn in an orthographic 3D view that we project ourselves onto a plain 2D axes:
the solid cylinder (shaded wall facets, rims, a red stripe on the side of the point mass so
that the spin is visible), the point mass ``E`` and any extra point masses (red dots, faint
where the can hides them: a mass inside the can is seen through the wall), the total centre
of mass (a violet cross), the table with a grid, the contact point ``P`` with the trace it
leaves on the table, the path of ``G`` projected on the table, a time readout, the model's
description as title and a strip with ``phi(t)`` and a moving cursor.  On the frictionless
table the centre of mass also gets its vertical down to the table (dashed) and a note: the
contact point slides under the fixed centre of mass.  All positions come from
:func:`sodacan.viz.can_outline`, i.e. from the library kinematics of the model that made the
run.

The figure's artists are created once; each frame only updates their data.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .._io import atomic_write
from ._anim_common import _Camera, _nice_step, _wrap
from ._shapes import FRICTIONLESS_NOTE, CanOutline, can_outline, check_trajectory, frame_times, is_can_run

__all__ = ["animate", "check_animation_output", "GIF_MAX_FPS", "MAX_FRAMES"]

GIF_MAX_FPS = 50  # GIF delays are whole centiseconds; browsers slow down delays below 20 ms
MP4_MAX_FPS = 120
MAX_FRAMES = 20_000
MIN_SIZE, MAX_SIZE = (160, 120), (3840, 2160)

_TABLE, _GRID = "#efe9dc", "#d6ccb8"
_TRACE_P, _PATH_G = "#e8590c", "#1971c2"
_BODY = np.array([0.74, 0.79, 0.85])
_STRIPE = np.array([0.80, 0.16, 0.16])
_EDGE = "#343a40"
_COM = "#7048e8"


def check_animation_output(path: Path) -> None:
    """Raise ``ValueError`` unless ``path`` can be written as an animation (suffix, directory, ffmpeg)."""
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{path}: expected a file ending in .gif or .mp4")
    if not path.parent.is_dir():
        raise ValueError(f"{path}: directory {path.parent} does not exist")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError(f"{path}: writing .mp4 needs ffmpeg, which is not on PATH (write a .gif instead)")


class _Scene:
    """The figure and its artists; :meth:`draw` updates them for frame ``i``."""

    def __init__(self, out: CanOutline, t_full: np.ndarray, phi_full: np.ndarray, P_full: np.ndarray,
                 G_full: np.ndarray, size: tuple[int, int], cam: _Camera, n_rim: int, speed: float,
                 title: str) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.figure import Figure
        from matplotlib.patches import Polygon

        self.out, self.cam, self.n = out, cam, n_rim
        W, H = size
        self.fig = Figure(figsize=(W / 100, H / 100), dpi=100, facecolor="white")
        self.canvas = FigureCanvasAgg(self.fig)
        strip = min(0.24, 110 / H)
        ax = self.fig.add_axes((0, strip, 1, 1 - strip))
        ax.set_axis_off()
        self.ax = ax

        # --- geometry of all frames, projected once -------------------------------------
        a = CanOutline.angles(n_rim)
        bot, top = out.rim("bottom", n_rim), out.rim("top", n_rim)
        self.bot2, self.top2 = cam.project(bot), cam.project(top)
        amid = a + np.pi / n_rim
        normals = (np.cos(amid)[None, :, None] * out.u[:, None, :]
                   + np.sin(amid)[None, :, None] * out.v[:, None, :]) / out.R
        self.wall_vis = normals @ cam.toward > 1e-9
        self.wall_shade = np.clip(normals @ cam.light, 0, 1)
        ax_t = out.axis @ cam.toward
        self.top_vis, self.bot_vis = ax_t > 0, ax_t < 0
        self.top_shade = np.clip(out.axis @ cam.light, 0, 1)
        self.bot_shade = np.clip(-(out.axis @ cam.light), 0, 1)
        self.disk = out.height == 0
        stripe = np.zeros(n_rim, bool)
        stripe[[0, n_rim - 1]] = True
        self.stripe = stripe
        self.line_every = max(1, n_rim // 12)  # body-fixed wall lines, so that the spin shows
        # point masses: E (on the wall at a = 0) if m_o > 0, then the extra masses of positive mass
        pts, self.pm_names = [], []
        if out.m_o > 0:
            pts.append(out.E[:, None, :])
            self.pm_names.append("E")
        for k, mk in enumerate(out.mass_values):
            if mk > 0:
                pts.append(out.masses[:, k:k + 1, :])
                self.pm_names.append(str(k + 1))
        pm = np.concatenate(pts, axis=1) if pts else np.empty((len(out), 0, 3))
        self.pm2 = cam.project(pm)
        self.pm_hidden = out.hidden(pm, cam.toward)
        self.com2 = cam.project(out.com)
        self.frictionless = out.table == "frictionless"
        self.foot2 = cam.project(np.stack([out.com[:, 0], out.com[:, 1], np.zeros(len(out))], axis=-1))
        self.P2 = cam.project(out.P)
        # P is on the bottom rim: visible if the wall there or the bottom faces us
        r_P = out.P - out.bottom
        self.P_vis = ((r_P @ cam.toward) > 0) | self.bot_vis | self.disk
        self.trace2 = cam.project(P_full)
        self.path2 = cam.project(np.stack([G_full[:, 0], G_full[:, 1], np.zeros(len(G_full))], axis=-1))
        self.idx = np.searchsorted(t_full, out.t, side="right")

        # --- table -------------------------------------------------------------------------
        lo, hi = out.bounds()
        lo = np.minimum(lo, np.r_[P_full.min(axis=0)[:2], 0] - out.R)
        hi = np.maximum(hi, np.r_[P_full.max(axis=0)[:2], 0] + out.R)
        cx, cy = (lo[:2] + hi[:2]) / 2
        half = max(hi[0] - lo[0], hi[1] - lo[1]) / 2 + 0.5 * out.R
        corners = np.array([[cx - half, cy - half, 0], [cx + half, cy - half, 0],
                            [cx + half, cy + half, 0], [cx - half, cy + half, 0]])
        ax.add_patch(Polygon(cam.project(corners), closed=True, facecolor=_TABLE, edgecolor=_GRID, zorder=1))
        step = _nice_step(2 * half)
        ticks = np.arange(math.ceil((cx - half) / step), math.floor((cx + half) / step) + 1) * step
        ticks_y = np.arange(math.ceil((cy - half) / step), math.floor((cy + half) / step) + 1) * step
        segs = [[(x, cy - half, 0), (x, cy + half, 0)] for x in ticks]
        segs += [[(cx - half, y, 0), (cx + half, y, 0)] for y in ticks_y]
        ax.add_collection(LineCollection([cam.project(np.array(s)) for s in segs], colors=_GRID,
                                         linewidths=0.6, zorder=1.1))

        # --- view limits: table, whole can at every time, with the figure's aspect ------------
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        pts = np.concatenate([cam.project(box), cam.project(corners)])
        (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
        pad = 0.04 * max(x1 - x0, y1 - y0)
        x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + 2.5 * pad
        iw = 0.3 * min(1.0, 1.25 * H / W)  # width of the top-view inset (figure fraction)
        free = 1 - iw - 0.01  # the 3D view keeps to the left of the inset
        aw, ah = W * free, H * (1 - strip)
        if (x1 - x0) / (y1 - y0) < aw / ah:
            extra = (y1 - y0) * aw / ah - (x1 - x0)
            x0, x1 = x0 - extra / 2, x1 + extra / 2
        else:
            extra = (x1 - x0) * ah / aw - (y1 - y0)
            y0, y1 = y0 - extra / 2, y1 + extra / 2
        x1 = x0 + (x1 - x0) / free
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)

        # --- moving artists ----------------------------------------------------------------------
        lw = max(1.0, W / 500)
        (self.path_line,) = ax.plot([], [], color=_PATH_G, lw=lw, alpha=0.85, zorder=2, label="path of G")
        (self.trace_line,) = ax.plot([], [], color=_TRACE_P, lw=lw, alpha=0.9, zorder=2.1,
                                     label="contact point trace")
        ms = max(5.0, W / 90)
        # hidden point masses are drawn faintly over the can (seen through the wall)
        (self.E_back,) = ax.plot([], [], "o", ls="none", ms=ms, color=_STRIPE, alpha=0.4, zorder=3.5)
        (self.P_back,) = ax.plot([], [], "o", ms=ms * 0.7, color=_TRACE_P, alpha=0.35, zorder=2.6)
        self.body = PolyCollection([], closed=True, zorder=3, antialiaseds=True)
        ax.add_collection(self.body)
        self.walls = LineCollection([], colors="#5f6b78", linewidths=0.6 * lw, zorder=3.05)
        ax.add_collection(self.walls)
        self.rims = LineCollection([], colors=_EDGE, linewidths=1.2 * lw, zorder=3.1, capstyle="round")
        ax.add_collection(self.rims)
        n_pm = len(self.pm_names)
        (self.E_front,) = ax.plot([], [], "o", ls="none", ms=ms, color=_STRIPE, mec="black", mew=0.8, zorder=4,
                                  label="point mass E" if self.pm_names == ["E"] else "point masses")
        (self.P_front,) = ax.plot([], [], "o", ms=ms * 0.7, color=_TRACE_P, mec="black", mew=0.6, zorder=4.1)
        # the total centre of mass: a cross drawn over the can; on the frictionless table also its
        # vertical down to the table, where it stays while the contact point slides
        (self.plumb,) = ax.plot([], [], ls=(0, (3, 2)), color=_COM, lw=lw, zorder=3.6, label="its vertical (fixed)")
        (self.foot,) = ax.plot([], [], "o", ms=ms * 0.8, mfc="none", mec=_COM, mew=1.2 * lw, zorder=3.6)
        (self.com_mark,) = ax.plot([], [], "X", ms=ms * 1.1, color=_COM, mec="white", mew=0.8, zorder=4.3,
                                   label="centre of mass")
        fs = max(8.0, min(W, 1.3 * H) / 55)
        # names next to the masses when there are several ("E", "1", "2", ... as in the title)
        self.pm_text = [ax.annotate(nm, (0, 0), xytext=(0.45 * ms, 0.35 * ms), textcoords="offset points",
                                    fontsize=fs * 0.7, color="#862e2e", fontweight="bold", zorder=4.4)
                        for nm in (self.pm_names if n_pm > 1 else [])]
        dt_frame = float(out.t[1] - out.t[0]) if len(out) > 1 else 1.0
        self.clock_fmt = f"7.{max(3, min(6, math.ceil(-math.log10(dt_frame)) + 1))}f"  # every frame's time differs
        self.clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, ha="left", va="top", fontsize=fs * 1.15,
                             family="monospace", zorder=5)
        # right-hand header: the model (wrapped to the room left of the clock), speed, table note
        clock_px = 14 * 0.6 * fs * 1.15 * 100 / 72
        room = int((0.96 * W - clock_px) / (0.58 * fs * 0.85 * 100 / 72))
        lines = [(ln, "#495057") for ln in _wrap(title, max(20, room))]
        if speed != 1:
            lines.append((f"{speed:g}x speed", "#495057"))
        if self.frictionless:
            lines.append((FRICTIONLESS_NOTE, _COM))
        self.header = [ax.annotate(ln, (0.98, 0.97), xycoords="axes fraction", xytext=(0, -k * 1.3 * fs * 0.85),
                                   textcoords="offset points", ha="right", va="top", fontsize=fs * 0.85, color=col,
                                   zorder=5) for k, (ln, col) in enumerate(lines)]
        handles = [self.path_line, self.trace_line] + ([self.E_front] if n_pm else []) + [self.com_mark]
        if self.frictionless:
            handles.append(self.plumb)
        ax.legend(handles=handles, loc="lower left", fontsize=fs * 0.75, frameon=False, handlelength=1.5)

        # --- phi(t) strip ----------------------------------------------------------------------------
        sx = self.fig.add_axes((0.09, 0.045 + 26 / H, 0.88, strip - 0.06 - 26 / H))
        deg = np.degrees(phi_full)
        sx.plot(t_full, deg, color="#495057", lw=0.9)
        lo_t, hi_t = min(t_full[0], out.t[0]), max(t_full[-1], out.t[-1])
        sx.set_xlim(lo_t, max(hi_t, lo_t + 1e-9))
        sx.set_ylim(min(0.0, deg.min()) - 1, deg.max() + 2)
        sx.set_ylabel("phi [deg]", fontsize=fs * 0.8)
        sx.set_xlabel("t", fontsize=fs * 0.8, labelpad=1)
        sx.tick_params(labelsize=fs * 0.7, pad=1)
        for s in ("top", "right"):
            sx.spines[s].set_visible(False)
        self.cursor = sx.axvline(out.t[0], color=_STRIPE, lw=1.2)
        (self.cursor_dot,) = sx.plot([], [], "o", color=_STRIPE, ms=4)

        # --- top view of the table (the path of G is mostly hidden under the can in 3D) -------------
        ih = iw * W / H  # square in pixels
        tv = self.fig.add_axes((0.99 - iw, strip + 0.02, iw, ih))
        tv.set_aspect("equal", adjustable="box")
        tv.set_xlim(cx - half, cx + half)
        tv.set_ylim(cy - half, cy + half)
        tv.set_facecolor(_TABLE)
        tv.set_xticks([])
        tv.set_yticks([])
        for sp in tv.spines.values():
            sp.set_color(_GRID)
        tv.set_title("top view", fontsize=fs * 0.7, color="#495057", pad=2)
        self.foot_xy = bot[:, :, :2]
        (self.tv_trace,) = tv.plot([], [], color=_TRACE_P, lw=0.8 * lw)
        (self.tv_path,) = tv.plot([], [], color=_PATH_G, lw=0.8 * lw)
        (self.tv_foot,) = tv.plot([], [], color=_EDGE, lw=0.8)
        (self.tv_G,) = tv.plot([], [], "o", color=_PATH_G, ms=3)
        (self.tv_P,) = tv.plot([], [], "o", color=_TRACE_P, ms=3)
        (self.tv_com,) = tv.plot([], [], "X", color=_COM, mec="white", mew=0.5, ms=6)
        self.P_xy, self.G_xy = P_full[:, :2], G_full[:, :2]

        self.animated = [self.path_line, self.trace_line, self.P_back, self.body, self.walls, self.rims,
                         self.E_back, self.plumb, self.foot, self.E_front, self.P_front, self.com_mark,
                         *self.pm_text, self.clock, self.cursor, self.cursor_dot, self.tv_trace, self.tv_path,
                         self.tv_foot, self.tv_G, self.tv_P, self.tv_com]
        for art in self.animated:
            art.set_animated(True)
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)

    def draw(self, i: int) -> np.ndarray:
        """Update every moving artist for frame ``i`` and return the RGBA pixels."""
        out, n = self.out, self.n
        b, t = self.bot2[i], self.top2[i]
        bn, tn = np.roll(b, -1, axis=0), np.roll(t, -1, axis=0)
        verts: list[np.ndarray] = []
        faces: list[np.ndarray] = []
        edges: list[Any] = []
        widths: list[float] = []
        rim_segs: list[np.ndarray] = []
        wall_segs: list[np.ndarray] = []

        def cap(pts: np.ndarray, shade: float) -> None:
            verts.append(pts)
            faces.append(np.r_[_BODY * (0.5 + 0.5 * shade), 1.0])
            edges.append(_EDGE)
            widths.append(0.0)
            rim_segs.extend(np.stack([pts, np.roll(pts, -1, axis=0)], axis=1))

        if self.disk:
            cap(b, max(self.top_shade[i], self.bot_shade[i]))
        else:
            if self.bot_vis[i]:
                cap(b, self.bot_shade[i])
            vis = self.wall_vis[i]
            for k in np.flatnonzero(vis):
                verts.append(np.array([b[k], bn[k], tn[k], t[k]]))
                base = _STRIPE if self.stripe[k] else _BODY
                c = base * (0.5 + 0.5 * self.wall_shade[i, k])
                faces.append(np.r_[c, 1.0])
                edges.append(np.r_[c, 1.0])
                widths.append(0.6)
                if k % self.line_every == 0:
                    wall_segs.append(np.array([b[k], t[k]]))
            if self.top_vis[i]:
                cap(t, self.top_shade[i])
            # rim segments bordering a visible wall facet (those of visible caps were added above)
            for k in np.flatnonzero(vis):
                if not self.bot_vis[i]:
                    rim_segs.append(np.array([b[k], bn[k]]))
                if not self.top_vis[i]:
                    rim_segs.append(np.array([t[k], tn[k]]))
            # silhouette wall lines: edges between a visible and a hidden facet
            for k in range(n):
                if vis[k] != vis[k - 1]:
                    rim_segs.append(np.array([b[k], t[k]]))
        self.body.set_verts(verts)
        self.body.set_facecolor(faces)
        self.body.set_edgecolor(edges)
        self.body.set_linewidth(widths)
        self.rims.set_segments(rim_segs)
        self.walls.set_segments(wall_segs)

        j = self.idx[i]
        self.trace_line.set_data(self.trace2[:j, 0], self.trace2[:j, 1])
        self.path_line.set_data(self.path2[:j, 0], self.path2[:j, 1])
        pm, hid = self.pm2[i], self.pm_hidden[i]
        self.E_front.set_data(pm[~hid, 0], pm[~hid, 1])
        self.E_back.set_data(pm[hid, 0], pm[hid, 1])
        for txt, q in zip(self.pm_text, pm):
            txt.xy = (q[0], q[1])
        c = self.com2[i]
        self.com_mark.set_data([c[0]], [c[1]])
        if self.frictionless:
            f = self.foot2[i]
            self.plumb.set_data([c[0], f[0]], [c[1], f[1]])
            self.foot.set_data([f[0]], [f[1]])
        p = self.P2[i]
        front, back = (self.P_front, self.P_back) if self.P_vis[i] else (self.P_back, self.P_front)
        front.set_data([p[0]], [p[1]])
        back.set_data([], [])
        deg = math.degrees(out.phi[i])
        self.clock.set_text(f"t = {out.t[i]:{self.clock_fmt}}\nphi = {deg:5.1f} deg")
        self.cursor.set_xdata([out.t[i], out.t[i]])
        self.cursor_dot.set_data([out.t[i]], [deg])
        self.tv_trace.set_data(self.P_xy[:j, 0], self.P_xy[:j, 1])
        self.tv_path.set_data(self.G_xy[:j, 0], self.G_xy[:j, 1])
        foot = self.foot_xy[i]
        self.tv_foot.set_data(np.r_[foot[:, 0], foot[0, 0]], np.r_[foot[:, 1], foot[0, 1]])
        self.tv_G.set_data([out.G[i, 0]], [out.G[i, 1]])
        self.tv_P.set_data([out.P[i, 0]], [out.P[i, 1]])
        self.tv_com.set_data([out.com[i, 0]], [out.com[i, 1]])
        # blit: static background once, then only the moving artists, in z-order
        self.canvas.restore_region(self.background)
        for art in self.animated:
            art.axes.draw_artist(art)
        return np.asarray(self.canvas.buffer_rgba())


def _check_args(ds: Any, path: Path, speed: float, fps: float, t_start: float | None, t_stop: float | None,
                size: tuple[int, int]) -> tuple[float, float]:
    t = np.asarray(ds["t"].values, dtype=float)
    for name, v in (("speed", speed), ("fps", fps)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    max_fps = MP4_MAX_FPS if path.suffix.lower() == ".mp4" else GIF_MAX_FPS
    if fps > max_fps:
        raise ValueError(f"fps must be <= {max_fps} for {path.suffix.lower()}, got {fps:g}")
    t0 = float(t[0]) if t_start is None else float(t_start)
    t1 = float(t[-1]) if t_stop is None else float(t_stop)
    for name, v in (("t_start", t0), ("t_stop", t1)):
        if not (math.isfinite(v) and t[0] - 1e-9 <= v <= t[-1] + 1e-9):
            raise ValueError(f"{name} must lie in the trajectory's time range [{t[0]:g}, {t[-1]:g}], got {v:g}")
    if not t1 > t0:
        raise ValueError(f"t_stop ({t1:g}) must be larger than t_start ({t0:g})")
    n = round((t1 - t0) / speed * fps)
    if n > MAX_FRAMES:
        raise ValueError(f"{n} frames requested (more than {MAX_FRAMES}); raise speed or lower fps")
    W, H = size
    if not (MIN_SIZE[0] <= W <= MAX_SIZE[0] and MIN_SIZE[1] <= H <= MAX_SIZE[1]):
        raise ValueError(f"size must be between {MIN_SIZE[0]}x{MIN_SIZE[1]} and {MAX_SIZE[0]}x{MAX_SIZE[1]},"
                         f" got {W}x{H}")
    if path.suffix.lower() == ".mp4" and (W % 2 or H % 2):
        raise ValueError(f"size must be even in both directions for .mp4 (H.264), got {W}x{H}")
    return max(t0, float(t[0])), min(t1, float(t[-1]))


def _title(ds: Any) -> str:
    """The model's :meth:`~sodacan.Can.describe` (from ``model_spec``, or the flat attributes of
    older files)."""
    from ._shapes import _model

    try:
        return str(_model(ds).describe())
    except (KeyError, TypeError, ValueError):
        return ""


def animate(ds: Any, path: str | Path, *, speed: float = 1.0, fps: float = 20, t_start: float | None = None,
            t_stop: float | None = None, size: tuple[int, int] = (640, 480), elev: float = 22.0,
            azim: float = -60.0, height: float | None = None, n_rim: int = 32,
            progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Write an animation of a trajectory to ``path`` (``.gif``; ``.mp4`` needs ffmpeg).

    Parameters
    ----------
    ds : trajectory Dataset (``sodacan.simulate`` or a ``.nc`` file from ``sodacan simulate -o``).
    path : output file; written to a temporary file in the same directory, then renamed.
    speed : playback speed-up factor (2: twice as fast as real time).
    fps : frames per second of the clip (GIF: at most 50).
    t_start, t_stop : time window (default: the whole trajectory).
    size : ``(width, height)`` in pixels.
    elev, azim : viewing direction in degrees.
    height : drawn height of the cylinder (default ``2 H``; see :mod:`sodacan.viz._shapes`);
        the can only.
    n_rim : facets around the wall (points around a drawn circle, for a model that draws itself).
    progress : optional ``progress(done, total)`` callback.

    Returns
    -------
    dict with ``path, frames, fps, speed, t_start, t_stop, seconds``.

    Raises
    ------
    ValueError
        bad arguments or a Dataset that is not a trajectory (nothing is written).
    sodacan._io.WriteError
        (an ``OSError``) the file cannot be written (nothing is left behind).
    """
    path = Path(path)
    check_animation_output(path)
    size = (int(size[0]), int(size[1]))
    t0, t1 = _check_args(ds, path, speed, fps, t_start, t_stop, size)
    start = time.perf_counter()
    times = frame_times(t0, t1, speed=speed, fps=fps)
    check_trajectory(ds)
    if not is_can_run(ds):
        scene: Any = _drawing_scene(ds, times, t0, t1, size, _Camera(elev, azim), n_rim, speed)
    else:
        scene = _can_scene(ds, times, t0, t1, size, _Camera(elev, azim), n_rim, speed, height)
    with atomic_write(path) as tmp:
        if path.suffix.lower() == ".gif":
            _write_gif(scene, len(times), fps, tmp, progress)
        else:
            _write_mp4(scene, len(times), fps, size, tmp, progress)
    return {"path": str(path), "frames": len(times), "fps": fps, "speed": speed, "t_start": t0,
            "t_stop": t1, "seconds": time.perf_counter() - start}


def _can_scene(ds: Any, times: np.ndarray, t0: float, t1: float, size: tuple[int, int], cam: _Camera, n_rim: int,
               speed: float, height: float | None) -> _Scene:
    out = can_outline(ds, times, height=height)
    full = can_outline(ds)
    keep = (full.t >= t0 - 1e-12) & (full.t <= t1 + 1e-12)
    if keep.sum() < 2:  # a window shorter than the sample spacing: trace through the frames themselves
        full, keep = out, np.ones(len(out), bool)
    return _Scene(out, full.t[keep], full.phi[keep], full.P[keep], full.G[keep], size, cam, n_rim, speed, _title(ds))


def _drawing_scene(ds: Any, times: np.ndarray, t0: float, t1: float, size: tuple[int, int], cam: _Camera,
                   n_rim: int, speed: float) -> Any:
    """The scene of a run whose model draws itself (:mod:`._drawing_scene`)."""
    from ._drawing_scene import DrawingScene
    from ._drawn import drawn_run, event_note

    frames = drawn_run(ds, times)
    t_all = np.asarray(ds["t"].values, dtype=float)
    keep = (t_all >= t0 - 1e-12) & (t_all <= t1 + 1e-12)
    full = drawn_run(ds, t_all[keep]) if keep.sum() >= 2 else frames
    return DrawingScene(frames, full, size, cam, n_rim, speed, _title(ds), event_note(ds, frames.drawing))


def _write_gif(scene: Any, n: int, fps: float, tmp: Path, progress: Callable[[int, int], None] | None) -> None:
    from PIL import Image

    # one palette for the whole clip (from a montage of a few frames), so that Pillow can store
    # each frame as the difference to the previous one: half the size of per-frame palettes
    sample = np.unique(np.linspace(0, n - 1, min(n, 8)).round().astype(int))
    montage = Image.fromarray(np.concatenate([scene.draw(i)[..., :3] for i in sample], axis=0))
    palette = montage.quantize(colors=255, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    frames = []
    for i in range(n):
        rgb = Image.fromarray(scene.draw(i)).convert("RGB")
        frames.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
        if progress:
            progress(i + 1, n)
    # GIF delays are whole centiseconds
    duration = max(2, round(100 / fps)) * 10
    frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=duration, loop=0,
                   optimize=True)


def _write_mp4(scene: Any, n: int, fps: float, size: tuple[int, int], tmp: Path,
               progress: Callable[[int, int], None] | None) -> None:
    W, H = size
    cmd = [shutil.which("ffmpeg") or "ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba",
           "-s", f"{W}x{H}", "-r", f"{fps:g}", "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p",
           "-crf", "20", "-movflags", "+faststart", "-f", "mp4", str(tmp)]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None
    try:
        for i in range(n):
            rgba = scene.draw(i)
            if rgba.shape[:2] != (H, W):  # pragma: no cover - Agg renders the exact size
                raise RuntimeError(f"frame size {rgba.shape[1]}x{rgba.shape[0]} != {W}x{H}")
            proc.stdin.write(rgba.tobytes())
            if progress:
                progress(i + 1, n)
        proc.stdin.close()
    except BrokenPipeError:
        pass
    finally:
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        code = proc.wait()
    if code != 0:
        raise RuntimeError(f"ffmpeg failed (exit {code}): {err.strip().splitlines()[-1] if err.strip() else ''}")
