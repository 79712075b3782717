"""The options that choose the body and its initial state, shared by every command that runs one.

``--model can|bicycle`` picks the body (default: the ``--case``'s, else the can); ``--case``,
``--mass`` and ``--state0`` belong to both; the can has an option per parameter (``--m-o``)
and ``--table``; the bicycle has ``--param NAME=VALUE`` and its initial conditions
(``--speed``, ``--roll``, ...).  An option of the other body is an error naming it.

A command declares one parameter ``body: Body`` and the decorator :func:`body_options`
replaces it by these options, collected into a :class:`Body` again when it runs, which
:meth:`Body.resolve` and :meth:`Body.request` hand to :mod:`sodacan._runs`.
"""

from __future__ import annotations

import functools
import inspect
import typing
from dataclasses import dataclass, fields
from typing import Annotated, Any, Callable, Optional

import typer

from .. import _runs
from .._runs import InputError

__all__ = ["Body", "body_options", "OWN_OPTIONS"]

_CAN, _BIKE = "[can] ", "[bicycle] "
ModelOpt = Annotated[Optional[str], typer.Option("--model", metavar="can|bicycle", help="The body: can (the paper's cylinder) or bicycle (the Whipple bicycle of Meijaard et al. 2007); default: the --case's, else can. Options marked [can] or [bicycle] belong to that body only.")]
CaseOpt = Annotated[Optional[str], typer.Option("--case", metavar="NAME", help="Preset: the can's fig2, fig3 or fig6 (paper's parameters and initial state; default fig3), the bicycle's bicycle (benchmark at 5 m/s, leaning 0.05 rad; default) or pannier (a 5 kg pannier 0.2 m to the right); other options override it.")]
MOpt = Annotated[Optional[str], typer.Option("--m", metavar="FLOAT", help=_CAN + "Cylinder mass m.")]
ROpt = Annotated[Optional[str], typer.Option("--R", metavar="FLOAT", help=_CAN + "Bottom radius R.")]
HOpt = Annotated[Optional[str], typer.Option("--H", metavar="FLOAT", help=_CAN + "Height H of G above the bottom (0: thin disk).")]
AOpt = Annotated[Optional[str], typer.Option("--A", metavar="FLOAT", help=_CAN + "Transverse moment of inertia A about G.")]
COpt = Annotated[Optional[str], typer.Option("--C", metavar="FLOAT", help=_CAN + "Axial moment of inertia C.")]
GOpt = Annotated[Optional[str], typer.Option("--g", metavar="FLOAT", help=_CAN + "Gravity g.")]
MoOpt = Annotated[Optional[str], typer.Option("--m-o", metavar="FLOAT", help=_CAN + "Point mass m_o at R e_x3.")]
TableOpt = Annotated[Optional[str], typer.Option("--table", metavar="rolling|frictionless", help=_CAN + "The table: rolling (no slip, default) or frictionless.")]
SpeedOpt = Annotated[Optional[str], typer.Option("--speed", metavar="FLOAT", help=_BIKE + "Forward speed of the rear contact in m/s, |speed| <= 100 (default: the case's, 5).")]
RollOpt = Annotated[Optional[str], typer.Option("--roll", metavar="FLOAT", help=_BIKE + "Initial lean (roll) angle in rad, |roll| < pi/3 (the fall); may use pi (default: the case's, 0.05).")]
SteerOpt = Annotated[Optional[str], typer.Option("--steer", metavar="FLOAT", help=_BIKE + "Initial steer angle in rad, |steer| < 80 degrees (the jackknife); may use pi (default 0).")]
RollRateOpt = Annotated[Optional[str], typer.Option("--roll-rate", metavar="FLOAT", help=_BIKE + "Initial lean rate in rad/s, at most 100 in size (default 0).")]
SteerRateOpt = Annotated[Optional[str], typer.Option("--steer-rate", metavar="FLOAT", help=_BIKE + "Initial steer rate in rad/s, at most 100 in size (default 0).")]
ParamOpt = Annotated[Optional[list[str]], typer.Option("--param", metavar="NAME=VALUE", help=_BIKE + "A parameter by its name in Meijaard et al. (2007), Table 1 (w, c, lam, g, r_R, m_R, I_Rxx, ..., x_B, z_B, m_B, I_Bxx, ..., x_H, ..., r_F, m_F, I_Fxx, I_Fyy; SI units, lam in rad) or of a --mass (mass1, mass1.x, ...); may use pi, e.g. m_B=90 or lam=pi/10. Repeatable.")]
MassOpt = Annotated[Optional[list[str]], typer.Option("--mass", metavar="MASS@X,Y,Z", help="A further point mass (added to the case's body). Can: body coordinates X,Y,Z from G (frame e_x3, e_y3, e_z2; z along the axis, bottom at -H); may use R, H and pi, e.g. 0.05@0,0,-H. Bicycle: fixed to the rear frame, coordinates from the rear contact (x forward, y right, z down), e.g. a pannier 10@0.3,0.2,-0.5. Repeatable.")]
StateOpt = Annotated[Optional[str], typer.Option("--state0", metavar="NUMBERS", help='Initial state, comma-separated numbers that may use pi. Can: psi,psi_dot,phi,phi_dot,theta,theta_dot, e.g. "0,0.3,pi/8,-0.8,pi,0". Bicycle: x,y,yaw,roll,pitch,steer,rear_wheel,front_wheel,roll_rate,steer_rate,rear_wheel_rate with the front wheel on the ground (the pitch that solves its contact constraint).')]

#: the options of the parameter ``body`` of a command, in the order of ``--help``
_OPTIONS: tuple[tuple[str, Any], ...] = (
    ("model", ModelOpt), ("case", CaseOpt), ("m", MOpt), ("R", ROpt), ("H", HOpt), ("A", AOpt), ("C", COpt),
    ("g", GOpt), ("m_o", MoOpt), ("table", TableOpt), ("speed", SpeedOpt), ("roll", RollOpt),
    ("steer", SteerOpt), ("roll_rate", RollRateOpt), ("steer_rate", SteerRateOpt), ("param", ParamOpt),
    ("mass", MassOpt), ("state0", StateOpt))
#: the can's parameters with options of their own
CAN_PARAMS = ("m", "R", "H", "A", "C", "g", "m_o")
#: the bicycle's initial conditions with options of their own (``Bicycle.initial_names()``)
BICYCLE_INITIAL = ("speed", "roll", "steer", "roll_rate", "steer_rate")
#: the options only one body takes (the others, --model, --case, --mass and --state0, both)
OWN_OPTIONS: dict[str, tuple[str, ...]] = {"can": (*CAN_PARAMS, "table"), "bicycle": (*BICYCLE_INITIAL, "param")}
#: what an error about an option of this body, given for another, suggests
_HINTS = {"can": "the bicycle's parameters are set with --param NAME=VALUE, e.g. --param m_B=90",
          "bicycle": "add --model bicycle"}


def _flag(name: str) -> str:
    return _runs.option_name(name)


@dataclass(frozen=True)
class Body:
    """The text of a command's body options, as given (``None``: not given)."""

    model: Optional[str] = None
    case: Optional[str] = None
    m: Optional[str] = None
    R: Optional[str] = None
    H: Optional[str] = None
    A: Optional[str] = None
    C: Optional[str] = None
    g: Optional[str] = None
    m_o: Optional[str] = None
    table: Optional[str] = None
    speed: Optional[str] = None
    roll: Optional[str] = None
    steer: Optional[str] = None
    roll_rate: Optional[str] = None
    steer_rate: Optional[str] = None
    param: Optional[list[str]] = None
    mass: Optional[list[str]] = None
    state0: Optional[str] = None

    def model_name(self) -> str:
        """The chosen body, ``"can"`` or ``"bicycle"`` (:class:`InputError` if ``--model`` and
        ``--case`` disagree); an option of the other body is an :class:`InputError` naming it."""
        try:
            name = _runs.base_case(self.case, self.model).model.name
        except ValueError as err:
            raise InputError(str(err)) from None
        for other, names in OWN_OPTIONS.items():
            if other == name:
                continue
            given = [n for n in names if getattr(self, n) not in (None, [])]
            if given:
                raise InputError(f"{_flag(given[0])} is an option of the {other}, not of the {name} "
                                 f"({_HINTS.get(other, f'add --model {other}')})")
        return name

    def texts(self) -> dict[str, Any]:
        """The keyword arguments of :func:`sodacan._runs.resolve_model` (and ``run_request``)."""
        name = self.model_name()
        if name == "can":
            params: dict[str, Any] = {n: getattr(self, n) for n in CAN_PARAMS}
            initial: dict[str, Any] = {}
        else:
            params = dict(_runs.param_texts(self.param))
            initial = {n: getattr(self, n) for n in BICYCLE_INITIAL}
        return {"case": self.case, "params": params, "state0": self.state0, "masses": self.mass,
                "table": self.table, "model": self.model, "initial": initial}

    def resolve(self, t_end: str | None = None) -> tuple[Any, tuple[float, ...], float]:
        """``(model, state0, horizon)`` (:func:`sodacan._runs.resolve_model`; warnings on stderr)."""
        kw = self.texts()
        return _runs.resolve_model(kw.pop("case"), kw.pop("params"), kw.pop("state0"), t_end, **kw)

    def request(self, **run: Any) -> _runs.RunRequest:
        """A validated run (:func:`sodacan._runs.run_request`; ``run``: ``t_end, dt, tol, engine, precision``)."""
        kw = self.texts()
        return _runs.run_request(kw.pop("case"), kw.pop("params"), **kw, **run)


def body_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """Give a typer command the body options in place of its parameter ``body``.

    The command is declared with ``body: Body`` among its parameters; the returned function
    has the options of :data:`_OPTIONS` there instead (what typer reads from its signature)
    and calls the command with them collected into one :class:`Body`.
    """
    hints = typing.get_type_hints(command, include_extras=True)
    params: list[inspect.Parameter] = []
    for p in inspect.signature(command).parameters.values():
        if p.name == "body":
            params += [inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=None, annotation=a)
                       for n, a in _OPTIONS]
        else:
            params.append(p.replace(kind=inspect.Parameter.KEYWORD_ONLY, annotation=hints[p.name]))
    names = [f.name for f in fields(Body)]

    @functools.wraps(command)
    def run(**kwargs: Any) -> Any:
        body = Body(**{n: kwargs.pop(n) for n in names})
        return command(body=body, **kwargs)

    run.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
    run.__annotations__ = {p.name: p.annotation for p in params}
    return run
