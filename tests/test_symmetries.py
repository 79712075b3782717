"""Structural properties of the equations of motion, as hypothesis property tests.

* psi is cyclic: the table is rotationally symmetric, so accelerations and energy do not
  depend on psi (paper, Section 2; the appendix has no psi).
* Reversibility: reversing all rates leaves the accelerations unchanged (each term of
  Eqs (2)-(4) is quadratic in the rates or independent of them), so t -> -t with the
  rates reversed maps solutions to solutions; the energy is even in the rates.
* theta -> -theta with the point mass mirrored is a symmetry of the symmetric can only;
  for m_o = 0 nothing depends on theta.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import sodacan

angles = st.floats(-np.pi, np.pi)
tilts = st.floats(0.05, 1.4)
rates = st.floats(-5.0, 5.0)
m_os = st.floats(0.0, 1.0)


def _state(psi, psi_d, phi, phi_d, theta, theta_d):
    return np.array([psi, psi_d, phi, phi_d, theta, theta_d])


@settings(max_examples=60, deadline=None)
@given(angles, angles, rates, tilts, rates, angles, rates, m_os)
def test_accelerations_and_energy_do_not_depend_on_psi(psi1, psi2, psi_d, phi, phi_d, theta, theta_d, m_o):
    can = sodacan.Can(m_o=m_o)
    a = _state(psi1, psi_d, phi, phi_d, theta, theta_d)
    b = _state(psi2, psi_d, phi, phi_d, theta, theta_d)
    assert np.allclose(can.accelerations(a), can.accelerations(b), rtol=1e-12, atol=1e-12)
    assert np.isclose(can.energy(a), can.energy(b), rtol=1e-13, atol=0)


@settings(max_examples=60, deadline=None)
@given(angles, rates, tilts, rates, angles, rates, m_os)
def test_reversing_the_rates_leaves_accelerations_and_energy_unchanged(psi, psi_d, phi, phi_d, theta, theta_d, m_o):
    can = sodacan.Can(m_o=m_o)
    y = _state(psi, psi_d, phi, phi_d, theta, theta_d)
    r = _state(psi, -psi_d, phi, -phi_d, theta, -theta_d)
    a, b = can.accelerations(y), can.accelerations(r)
    assert np.allclose(a, b, rtol=1e-11, atol=1e-11 * max(1.0, np.abs(a).max()))
    assert np.isclose(can.energy(y), can.energy(r), rtol=1e-14)


@settings(max_examples=40, deadline=None)
@given(angles, angles, rates, tilts, rates, rates)
def test_symmetric_can_does_not_depend_on_theta(theta1, theta2, psi_d, phi, phi_d, theta_d):
    can = sodacan.Can()
    a = _state(0.0, psi_d, phi, phi_d, theta1, theta_d)
    b = _state(0.0, psi_d, phi, phi_d, theta2, theta_d)
    assert np.allclose(can.accelerations(a), can.accelerations(b), rtol=1e-12, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(angles, rates, tilts, rates, angles, rates, m_os)
def test_kinetic_energy_is_positive_and_quadratic_in_the_rates(psi, psi_d, phi, phi_d, theta, theta_d, m_o):
    can = sodacan.Can(m_o=m_o)
    y = _state(psi, psi_d, phi, phi_d, theta, theta_d)
    rest = y.copy()
    rest[[1, 3, 5]] = 0.0
    T1 = can.energy(y) - can.energy(rest)
    y2 = y.copy()
    y2[[1, 3, 5]] *= 2.0
    T2 = can.energy(y2) - can.energy(rest)
    assert T1 >= 0
    assert np.isclose(T2, 4 * T1, rtol=1e-9, atol=1e-15)
