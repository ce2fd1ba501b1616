"""The instrument's command-line options, from the parameters' table: flags, help, units at the edge.

Each :class:`~horizon_plugin.instrument.table.Param` with a flag becomes one option (in its
``order``); :func:`instrument_choice` turns the options given into
:class:`~horizon_plugin.instrument.params.HorizonParams` field changes (SI, radians: ``--alpha-deg``
converted to ``alpha_rad``), with the one-line errors that name the option. A named
``--position`` (a ``<location name=...>`` of the aircraft's file) and a latitude taken from the
flight are resolved by the flight layer when an aircraft is flown (``horizon run``).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field, replace
from typing import Any

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.params import HorizonParams
from horizon_plugin.instrument.table import CLI_TO_SI, PARAMS, Param

__all__ = ["EDGE_RANGES", "InstrumentChoice", "add_instrument_args", "instrument_choice"]

#: The parameters with a flag, in the order of ``--help``.
_FLAGGED = sorted((p for p in PARAMS if p.cli is not None), key=lambda p: p.cli.order if p.cli else 0)
#: The paper's parameters on every command that runs the instrument; the options after them.
_PAPER = [p for p in _FLAGGED if p.option is None]
_OPTIONS = [p for p in _FLAGGED if p.option is not None]
#: The ``HorizonParams`` field each option sets, as the error messages name the option.
_FLAG_OF = {p.name: p.cli_label for p in _FLAGGED}
#: The flags' ranges checked before a command starts (``core.limits.check_args``), by argparse dest.
EDGE_RANGES = {p.cli.dest: p.cli.edge for p in _FLAGGED if p.cli is not None and p.cli.edge is not None}


@dataclass(frozen=True)
class InstrumentChoice:
    """What the command line asked of the instrument.

    Parameters
    ----------
    changes
        ``HorizonParams`` fields to replace (SI units, radians).
    location_name
        A named location of the aircraft's file to place the instrument at (``None``: none).
    latitude_from_flight
        The inertial option is on and no latitude was given: take the flight's.
    """

    changes: dict[str, object] = field(default_factory=dict)
    location_name: str | None = None
    latitude_from_flight: bool = False

    def params(self, base: HorizonParams | None = None) -> HorizonParams:
        """``base`` (the paper's instrument if omitted) with the changes, errors naming the option.

        Parameters
        ----------
        base
            The parameters to start from (e.g. a log's, for a replay).

        Returns
        -------
        HorizonParams
            The instrument's parameters.
        """
        try:
            return replace(base if base is not None else HorizonParams(), **self.changes)  # type: ignore[arg-type]
        except ValueError as exc:
            msg = str(exc)
            for name, flag in _FLAG_OF.items():
                msg = msg.replace(f"HorizonParams.{name}:", f"{flag}:")
            raise UserInputError(msg) from None

    def require_resolved(self, command: str) -> None:
        """Refuse what only a flown aircraft can resolve, for commands that fly none.

        Parameters
        ----------
        command
            The command's name, for the message.
        """
        if self.location_name is not None:
            raise UserInputError(
                f"--position {self.location_name}: a named location needs an aircraft (horizon run); "
                f"horizon {command} takes cg or X,Y,Z (m forward, right, down from the CG)"
            )
        if self.latitude_from_flight:
            raise UserInputError(
                f"--inertial-rotation: horizon {command} flies no aircraft to take a latitude from; "
                "give --latitude-deg"
            )


def add_instrument_args(p: argparse.ArgumentParser, options: bool = True) -> None:
    """The instrument's parameters (and, with ``options``, its options) on a parser.

    Parameters
    ----------
    p
        The command's parser.
    options
        Add the options (location, inertial rotation, rotor and air supply, compensating tilt).
    """
    for par in _PAPER:
        _add(p, par)
    if not options:
        return
    g = p.add_argument_group("instrument options (docs/instrument_options.md; all off by default)")
    for par in _OPTIONS:
        _add(g, par)


def _add(p: Any, par: Param) -> None:
    """One parameter's flag on parser or group ``p``, as its table row says."""
    flag = par.cli
    assert flag is not None
    text = flag.help.format(default=par.shown_default(flag.unit))
    if flag.metavar is None:
        p.add_argument(flag.flag, action="store_true", help=text)
    elif flag.parsed:
        p.add_argument(flag.flag, metavar=flag.metavar, help=text)
    else:
        p.add_argument(flag.flag, type=float, metavar=flag.metavar, help=text)


def _position(text: str) -> tuple[tuple[float, float, float] | None, str | None]:
    """``--position``'s value: numbers, the CG, or a location name."""
    t = text.strip()
    if t.lower() == "cg":
        return (0.0, 0.0, 0.0), None
    if "," in t:
        parts = t.split(",")
        try:
            xyz = tuple(float(v) for v in parts)
        except ValueError:
            xyz = ()
        if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
            raise UserInputError(
                f"--position {text!r}: expected cg, three numbers X,Y,Z (m forward, right, down from the "
                "CG) or a location name"
            )
        return (xyz[0], xyz[1], xyz[2]), None
    if not t or not t.replace("_", "").replace("-", "").isalnum():
        raise UserInputError(
            f"--position {text!r}: expected cg, X,Y,Z or a location name (letters, digits, _ and -)"
        )
    return None, t


def instrument_choice(args: argparse.Namespace) -> InstrumentChoice:
    """The instrument asked for on the command line (the flags a command does not have count as unset).

    Parameters
    ----------
    args
        The parsed command line.

    Returns
    -------
    InstrumentChoice
        The field changes, and what the flight must resolve.
    """

    def get(name: str) -> object:
        return getattr(args, name, None)

    ch: dict[str, object] = {}
    name = None
    for par in _FLAGGED:
        flag = par.cli
        assert flag is not None
        value = get(flag.dest)
        if value is None or value is False:
            continue
        if flag.needs is not None and not get(flag.needs.lstrip("-").replace("-", "_")):
            raise UserInputError(f"{flag.flag}: given without {flag.needs}, which is what reads it")
        if flag.parsed:
            xyz, name = _position(str(value))
            if xyz is not None:
                ch[par.name] = xyz
        elif flag.unit in CLI_TO_SI:
            ch[par.name] = CLI_TO_SI[flag.unit](float(value))  # type: ignore[arg-type]
        else:
            ch[par.name] = value
    from_flight = bool(get("inertial_rotation")) and get("latitude_deg") is None
    choice = InstrumentChoice(ch, name, from_flight)
    choice.params()  # every value checked now, before anything is flown or written
    return choice
