"""What a model gives the pictures to draw: named, coloured primitives, one set per frame.

:meth:`sodacan.model.Model.drawing` returns a :class:`Drawing` for an array of states; the
animation (:func:`sodacan.viz.animate`) and the viewer page (:func:`sodacan.viz.write_viewer`)
render any :class:`Drawing` the same way, so a new body brings its own picture in its own
module and nothing in :mod:`sodacan.viz` changes.  (The can keeps the shaded cylinder that
:mod:`sodacan.viz` draws for it from its frames; it has no :class:`Drawing`.)

Coordinates are the *world* frame of the pictures: right-handed, ``z`` up, the ground the
plane ``z = 0``.  A model whose ground frame has ``z`` down (the bicycle) turns it by pi
about ``x``: ``(x, y, z) -> (x, -y, -z)``.  Every array has the frames first (``N``).

=============  ================================================================================
:class:`Circle`    ``centre + cos(a) u + sin(a) v``: a wheel (``u``, ``v`` turn with it; spokes)
:class:`Polyline`  a chain of points fixed in a body: a frame tube, a fork, a handlebar
:class:`Markers`   dots: centres of mass, point masses, contact points
:class:`Track`     a point's path on the ground, drawn up to the current frame
:class:`Series`    a quantity plotted against time under the picture (the bicycle's lean)
=============  ================================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Union

import numpy as np

__all__ = ["Circle", "Polyline", "Markers", "Track", "Series", "Drawing", "Primitive"]


def _frames_of(a: np.ndarray, what: str, tail: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim != 1 + len(tail) or any(t >= 0 and s != t for s, t in zip(a.shape[1:], tail)):
        want = ", ".join(["N", *("k" if t < 0 else str(t) for t in tail)])
        raise ValueError(f"{what} must have shape ({want}), got {a.shape}")
    return a


@dataclass(frozen=True)
class Circle:
    """A circle at every frame: the points ``centre + cos(a) u + sin(a) v``.

    ``u`` and ``v`` are orthogonal and as long as the radius; fixed in a turning body (a
    wheel), they turn with it, and so do the ``spokes`` drawn from the centre at ``a = 2 pi k
    / spokes`` (spoke 0, along ``u``, in the ``accent`` colour).  ``label``: the legend's
    text (empty: not in the legend).
    """

    name: str
    centre: np.ndarray
    u: np.ndarray
    v: np.ndarray
    color: str = "#212529"
    width: float = 2.5
    spokes: int = 0
    accent: str = "#c92a2a"
    label: str = ""

    def __post_init__(self) -> None:
        for key in ("centre", "u", "v"):
            object.__setattr__(self, key, _frames_of(getattr(self, key), f"{self.name}: {key}", (3,)))
        if not self.centre.shape == self.u.shape == self.v.shape:
            raise ValueError(f"{self.name}: centre, u and v must have the same shape")

    @property
    def radius(self) -> np.ndarray:
        """``|u|`` at each frame."""
        return np.linalg.norm(self.u, axis=-1)

    @property
    def normal(self) -> np.ndarray:
        """The unit normal ``u x v / |u x v|`` of the circle's plane at each frame."""
        n = np.cross(self.u, self.v)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def points(self, n: int = 48) -> np.ndarray:
        """``n`` points of the circle at ``a_k = 2 pi k / n``, shape ``(N, n, 3)``."""
        a = 2 * np.pi * np.arange(n) / n
        return (self.centre[:, None, :] + np.cos(a)[None, :, None] * self.u[:, None, :]
                + np.sin(a)[None, :, None] * self.v[:, None, :])

    def spoke_ends(self) -> np.ndarray:
        """The rim ends of the spokes, shape ``(N, spokes, 3)``."""
        return self.points(self.spokes) if self.spokes else np.empty((len(self.centre), 0, 3))


@dataclass(frozen=True)
class Polyline:
    """A chain of ``k`` points at every frame, shape ``(N, k, 3)`` (``dashed`` for a guide line
    such as an axis, not a part of the body)."""

    name: str
    points: np.ndarray
    color: str = "#343a40"
    width: float = 2.5
    dashed: bool = False
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _frames_of(self.points, f"{self.name}: points", (-1, 3)))


@dataclass(frozen=True)
class Markers:
    """Dots at ``k`` points at every frame, shape ``(N, k, 3)``; ``tags`` (none, or one per
    point) are written next to them."""

    name: str
    points: np.ndarray
    color: str = "#c92a2a"
    size: float = 6.0
    tags: tuple[str, ...] = ()
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _frames_of(self.points, f"{self.name}: points", (-1, 3)))
        if self.tags and len(self.tags) != self.points.shape[1]:
            raise ValueError(f"{self.name}: {len(self.tags)} tags for {self.points.shape[1]} points")


@dataclass(frozen=True)
class Track:
    """The path of a point on the ground, ``(N, 3)``: drawn from the first frame up to the
    current one."""

    name: str
    points: np.ndarray
    color: str = "#e8590c"
    width: float = 1.5
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _frames_of(self.points, f"{self.name}: points", (3,)))


@dataclass(frozen=True)
class Series:
    """A quantity plotted against time under the picture: ``values`` ``(N,)`` in ``unit``."""

    name: str
    values: np.ndarray
    unit: str = ""
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", _frames_of(self.values, f"{self.name}: values", ()))


#: any of the drawn primitives
Primitive = Union[Circle, Polyline, Markers, Track]


@dataclass(frozen=True)
class Drawing:
    """Everything drawn of a model at ``N`` frames (see the module docstring).

    Attributes
    ----------
    circles, lines, markers, tracks : the primitives, drawn in this order (the renderers
        sort circles, lines and markers by depth at each frame; tracks lie on the ground).
    focus : ``(N, 3)``, the point a following camera keeps in the middle.
    size : a typical length of the body (m): the camera's distance and the ground grid
        scale with it.
    series : the quantity plotted under the picture (e.g. the lean angle), or None.
    event_label : what a run that ended at the model's terminal event did, shown as
        ``"<event_label> at t = ..."`` ("toppled" for the can, "fell" for the bicycle).
    """

    focus: np.ndarray
    size: float
    circles: tuple[Circle, ...] = ()
    lines: tuple[Polyline, ...] = ()
    markers: tuple[Markers, ...] = ()
    tracks: tuple[Track, ...] = ()
    series: Series | None = None
    event_label: str = "toppled"

    def __post_init__(self) -> None:
        focus = _frames_of(self.focus, "focus", (3,))
        object.__setattr__(self, "focus", focus)
        if not (np.isfinite(self.size) and self.size > 0):
            raise ValueError(f"size must be a positive length, got {self.size!r}")
        names = [prim.name for prim in self.primitives()]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"primitive names must differ: {', '.join(twice)} used more than once")
        for prim in self.primitives():
            n = len(prim.centre if isinstance(prim, Circle) else prim.points)
            if n != len(focus):
                raise ValueError(f"{prim.name}: {n} frames, the drawing has {len(focus)}")
        if self.series is not None and len(self.series.values) != len(focus):
            raise ValueError(f"series {self.series.name}: {len(self.series.values)} frames, the drawing has "
                             f"{len(focus)}")

    def __len__(self) -> int:
        return len(self.focus)

    def primitives(self) -> Iterator[Primitive]:
        """The circles, lines, markers and tracks, in that order."""
        yield from self.circles
        yield from self.lines
        yield from self.markers
        yield from self.tracks

    def get(self, name: str) -> Primitive:
        """The primitive called ``name`` (``KeyError`` naming the choices)."""
        for prim in self.primitives():
            if prim.name == name:
                return prim
        raise KeyError(f"no primitive {name!r}; the drawing has {', '.join(p.name for p in self.primitives())}")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of a box holding everything drawn, at every frame."""
        pts = [self.focus]
        for prim in self.primitives():
            if isinstance(prim, Circle):
                r = prim.radius[:, None]
                pts += [prim.centre - r, prim.centre + r]
            else:
                pts.append(prim.points.reshape(-1, 3))
        allp = np.concatenate(pts, axis=0)
        return allp.min(axis=0), allp.max(axis=0)

    def body_points(self) -> np.ndarray:
        """Every drawn point of the body (circles sampled at 16 points, lines, markers; not the
        tracks) relative to ``focus``, shape ``(N, k, 3)``: what a following camera must keep in view."""
        parts = [c.points(16) for c in self.circles] + [p.points for p in (*self.lines, *self.markers)]
        if not parts:
            return np.zeros((len(self), 1, 3))
        return np.concatenate(parts, axis=1) - self.focus[:, None, :]
