"""Test helpers shared by several test files (diffrax-style test/helpers.py)."""

from __future__ import annotations

import math

import numpy as np

import sodacan

FIG23_STATE = (0.0, 0.3, math.pi / 8, -0.8, math.pi, 0.0)  # paper, Figs 2 and 3 captions


def random_can(rng: np.random.Generator, m_o: float | None = None) -> sodacan.Can:
    """A physically valid random cylinder (C <= 2A), optionally with a given m_o."""
    R = rng.uniform(0.02, 0.2)
    H = rng.uniform(0.0, 0.2)
    m = rng.uniform(0.3, 3.0)
    A = m * rng.uniform(0.2, 1.0) * (R**2 / 4 + H**2 / 3)
    C = rng.uniform(0.2, 1.0) * 2 * A
    return sodacan.Can(m=m, R=R, H=H, A=A, C=C, g=rng.uniform(1, 20),
                       m_o=rng.uniform(0, 1.0) * m if m_o is None else m_o)


def random_state(rng: np.random.Generator) -> np.ndarray:
    """A random state away from the phi = 0 singularity."""
    return np.array([rng.uniform(-np.pi, np.pi), rng.normal(0, 2), rng.uniform(0.05, 1.4), rng.normal(0, 2),
                     rng.uniform(-np.pi, np.pi), rng.normal(0, 2)])
