"""The instrument's command-line options: the paper's parameters and the instrument's options.

One place turns ``--eps-per-s``, ``--alpha-deg``, ``--position``, ``--inertial-rotation``,
``--latitude-deg``, ``--rotor``, ``--suction-inhg``, ``--rotor-start-frac``, ``--spin-up-s``,
``--run-down-s`` and ``--compensating-tilt-deg`` into :class:`~horizon_plugin.instrument.params.HorizonParams`
field changes (SI, radians), with the one-line errors that name the option. A named
``--position`` (a ``<location name=...>`` of the aircraft's file) and a latitude taken from the
flight are resolved by the flight layer when an aircraft is flown (``horizon run``).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field, replace

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.params import HorizonParams

__all__ = ["InstrumentChoice", "add_instrument_args", "instrument_choice"]

#: The ``HorizonParams`` field each option sets, for the error messages.
_FLAG_OF = {
    "eps_per_s": "--eps-per-s",
    "alpha_rad": "--alpha-deg (as alpha_rad)",
    "position_m": "--position (as position_m)",
    "latitude_rad": "--latitude-deg (as latitude_rad)",
    "suction_inhg": "--suction-inhg",
    "initial_rotor_speed_frac": "--rotor-start-frac",
    "spin_up_time_s": "--spin-up-s",
    "run_down_time_s": "--run-down-s",
    "compensating_tilt_rad": "--compensating-tilt-deg (as compensating_tilt_rad)",
}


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
                f"--inertial-rotation: horizon {command} flies no aircraft to take a latitude from; give --latitude-deg"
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
    p.add_argument("--eps-per-s", type=float, metavar="E", help="erection constant, 1/s (default 1/12)")
    p.add_argument("--alpha-deg", type=float, metavar="A", help="full-open tilt alpha, deg (default 3)")
    if not options:
        return
    g = p.add_argument_group("instrument options (docs/instrument_options.md; all off by default)")
    g.add_argument(
        "--position",
        metavar="WHERE",
        help="where the instrument sits: cg (the paper's point instrument), X,Y,Z (m forward, right, "
        "down from the CG; write --position=-X,Y,Z when it starts with a minus) or, for run, a "
        "<location name=...> of the aircraft's file (the A5M4's HORIZON: its panel)",
    )
    g.add_argument(
        "--inertial-rotation",
        action="store_true",
        help="the frame turns relative to inertial space (Earth rate and transport rate)",
    )
    g.add_argument(
        "--latitude-deg",
        type=float,
        metavar="L",
        help="latitude for --inertial-rotation, deg (run: the flight's)",
    )
    g.add_argument("--rotor", action="store_true", help="model the rotor's speed and the suction")
    g.add_argument(
        "--suction-inhg", type=float, metavar="S", help="the suction with --rotor, inHg (default 4)"
    )
    g.add_argument(
        "--rotor-start-frac",
        type=float,
        metavar="F",
        help="the rotor's speed at the start with --rotor, fraction of full (default 1; 0: a cold start)",
    )
    g.add_argument(
        "--spin-up-s", type=float, metavar="T", help="spin-up time constant with --rotor, s (default 60)"
    )
    g.add_argument(
        "--run-down-s", type=float, metavar="T", help="run-down time constant with --rotor, s (default 300)"
    )
    g.add_argument(
        "--compensating-tilt-deg",
        type=float,
        metavar="D",
        help="the rotor pre-tilted forward in its case, deg (horizon compensate finds the best for a turn)",
    )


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
    if get("eps_per_s") is not None:
        ch["eps_per_s"] = get("eps_per_s")
    if get("alpha_deg") is not None:
        ch["alpha_rad"] = math.radians(float(get("alpha_deg")))  # type: ignore[arg-type]
    name = None
    if get("position") is not None:
        xyz, name = _position(str(get("position")))
        if xyz is not None:
            ch["position_m"] = xyz
    from_flight = False
    if get("inertial_rotation"):
        ch["inertial_rotation"] = True
        if get("latitude_deg") is None:
            from_flight = True
    if get("latitude_deg") is not None:
        if not get("inertial_rotation"):
            raise UserInputError("--latitude-deg: given without --inertial-rotation, which is what reads it")
        ch["latitude_rad"] = math.radians(float(get("latitude_deg")))  # type: ignore[arg-type]
    rotor_flags = {
        "suction_inhg": "suction_inhg",
        "rotor_start_frac": "initial_rotor_speed_frac",
        "spin_up_s": "spin_up_time_s",
        "run_down_s": "run_down_time_s",
    }
    given = [f for f in rotor_flags if get(f) is not None]
    if given and not get("rotor"):
        raise UserInputError(f"--{given[0].replace('_', '-')}: given without --rotor, which is what reads it")
    if get("rotor"):
        ch["rotor_model"] = True
        for flag, fld in rotor_flags.items():
            if get(flag) is not None:
                ch[fld] = get(flag)
    if get("compensating_tilt_deg") is not None:
        ch["compensating_tilt_rad"] = math.radians(float(get("compensating_tilt_deg")))  # type: ignore[arg-type]
    choice = InstrumentChoice(ch, name, from_flight)
    choice.params()  # every value checked now, before anything is flown or written
    return choice
