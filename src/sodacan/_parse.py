"""Safe parsing of numbers such as ``pi/8`` or ``-2*pi/3`` (no ``eval``)."""

from __future__ import annotations

import ast
import math
import operator

__all__ = ["parse_number", "parse_state", "parse_mass"]

_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow}
_UN = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi, "e": math.e, "tau": math.tau}


def parse_number(text: str, names: dict[str, float] | None = None) -> float:
    """Value of an arithmetic expression of numbers, ``pi``, ``e``, ``tau`` and ``+ - * / **``.

    ``names`` adds further symbols (case-sensitive, e.g. ``{"R": 0.051, "H": 0.069}``).
    Raises ``ValueError`` with a message naming the offending text.
    """
    extra = names or {}
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"cannot parse {text!r} as a number") from None

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id in extra:
            return float(extra[node.id])
        if isinstance(node, ast.Name) and node.id.lower() in _NAMES:
            return _NAMES[node.id.lower()]
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Pow) and abs(right) > 64:
                raise ValueError(f"exponent too large in {text!r}")
            return _BIN[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UN:
            return _UN[type(node.op)](ev(node.operand))
        allowed = ", ".join(["numbers", "pi", *extra, "+ - * / **"])
        raise ValueError(f"cannot parse {text!r} as a number (allowed: {allowed})")

    try:
        value = ev(tree)
    except ZeroDivisionError:
        raise ValueError(f"division by zero in {text!r}") from None
    except OverflowError:
        raise ValueError(f"{text!r} overflows") from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value


def parse_state(text: str, names: tuple[str, ...] = ("psi", "psi_dot", "phi", "phi_dot", "theta", "theta_dot")
                ) -> tuple[float, ...]:
    """Comma-separated numbers, one per state component ``names`` (default the can's)."""
    parts = [p for p in text.split(",")]
    if len(parts) != len(names):
        raise ValueError(f"--state0 needs {len(names)} comma-separated numbers "
                         f"({', '.join(names)}), got {len(parts)}")
    return tuple(parse_number(p) for p in parts)


def parse_mass(text: str, symbols: dict[str, float], example: str = "0.3@R,0,0") -> tuple[float, float, float, float]:
    """``MASS@X,Y,Z`` (e.g. ``0.3@R,0,0`` or ``0.05@0,0,-H``) as ``(mass, x, y, z)``; the
    numbers may use ``pi`` and the given ``symbols`` (e.g. the can's ``R`` and ``H``);
    ``example`` is shown when the text is not of that form."""
    mass, at, where = text.partition("@")
    coords = where.split(",")
    if not at or len(coords) != 3:
        raise ValueError(f"--mass {text!r}: expected MASS@X,Y,Z, e.g. {example}")
    try:
        values = (parse_number(mass, symbols), *(parse_number(c, symbols) for c in coords))
    except ValueError as err:
        raise ValueError(f"--mass {text!r}: {err}") from None
    return values  # type: ignore[return-value]

