"""Safe number parsing for --state0 and parameter options (never eval)."""

import math

import pytest

from sodacan._parse import parse_number, parse_state


@pytest.mark.parametrize("text,value", [("pi/8", math.pi / 8), ("-0.8", -0.8), ("2*pi/3", 2 * math.pi / 3),
                                        ("1e-3", 1e-3), (" pi ", math.pi), ("(1+2)*3", 9.0), ("2**3", 8.0)])
def test_arithmetic_with_pi_is_evaluated(text, value):
    assert parse_number(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["__import__('os')", "open('x')", "a", "1/0", "1e999", "nan", "inf", "", "9**9**9",
                                  "[1]", "True"])
def test_anything_else_is_refused(text):
    with pytest.raises(ValueError):
        parse_number(text)


def test_state_needs_six_numbers():
    assert parse_state("0,0.3,pi/8,-0.8,pi,0")[4] == pytest.approx(math.pi)
    with pytest.raises(ValueError, match="6 comma-separated"):
        parse_state("0,1")
