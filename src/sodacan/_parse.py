"""Safe parsing of numbers such as ``pi/8`` or ``-2*pi/3`` (no ``eval``)."""

from __future__ import annotations

import ast
import math
import operator

__all__ = ["parse_number", "parse_state"]

_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow}
_UN = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi, "e": math.e, "tau": math.tau}


def parse_number(text: str) -> float:
    """Value of an arithmetic expression of numbers, ``pi``, ``e``, ``tau`` and ``+ - * / **``.

    Raises ``ValueError`` with a message naming the offending text.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"cannot parse {text!r} as a number") from None

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id.lower() in _NAMES:
            return _NAMES[node.id.lower()]
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Pow) and abs(right) > 64:
                raise ValueError(f"exponent too large in {text!r}")
            return _BIN[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UN:
            return _UN[type(node.op)](ev(node.operand))
        raise ValueError(f"cannot parse {text!r} as a number (allowed: numbers, pi, + - * / **)")

    try:
        value = ev(tree)
    except ZeroDivisionError:
        raise ValueError(f"division by zero in {text!r}") from None
    except OverflowError:
        raise ValueError(f"{text!r} overflows") from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value


def parse_state(text: str) -> tuple[float, ...]:
    """Six comma-separated numbers ``psi, psi_dot, phi, phi_dot, theta, theta_dot``."""
    parts = [p for p in text.split(",")]
    if len(parts) != 6:
        raise ValueError(f"--state0 needs 6 comma-separated numbers "
                         f"(psi, psi_dot, phi, phi_dot, theta, theta_dot), got {len(parts)}")
    return tuple(parse_number(p) for p in parts)
