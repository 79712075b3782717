"""Shared fixtures.  Reference values carry their sources in the tests."""

from __future__ import annotations

import pytest

import sodacan


@pytest.fixture(scope="session")
def fig3():
    return sodacan.case("fig3")


@pytest.fixture(scope="session")
def fig3_run(fig3):
    """The paper's Fig. 3 case to t = 100 at the default tolerance."""
    return sodacan.simulate(fig3.can, fig3.state0, 100.0)
