"""Where the instrument sits, from the aircraft: a named ``<location>`` of its file, from the loaded CG.

An aircraft file's ``<metrics>`` names points in the structural frame (x aft, y right, z up; JSBSim
reads ``AERORP``, ``EYEPOINT`` and ``VRP`` and passes over other names). The project's A5M4 names
its panel ``HORIZON``. The instrument's position for ``HorizonParams.position_m`` is that point
from the CG, in body axes (forward, right, down), with the CG JSBSim's mass balance computes at the
scenario's initial condition (empty weight, point masses and fuel); the CG's drift as fuel burns
(under a millimetre over a study flight) is not followed.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError

__all__ = ["UNIT_TO_M", "body_position", "named_location"]

#: JSBSim's length units to metres.
UNIT_TO_M = {"IN": P.IN_TO_M, "FT": P.FT_TO_M, "M": 1.0}


def named_location(aircraft_xml: Path, name: str) -> tuple[float, float, float]:
    """A ``<metrics><location name=...>`` of an aircraft file, structural frame, m.

    Parameters
    ----------
    aircraft_xml
        The aircraft's file.
    name
        The location's name (case as written; e.g. ``HORIZON``, ``EYEPOINT``).

    Returns
    -------
    tuple of float
        x (aft), y (right), z (up), m.

    Raises
    ------
    UserInputError
        No such location, or one whose unit or numbers are not understood (naming the file).
    """
    try:
        root = ET.parse(aircraft_xml).getroot()
    except (ET.ParseError, OSError) as exc:
        raise UserInputError(f"{aircraft_xml}: cannot read the aircraft file ({exc})") from None
    found = [el for el in root.iterfind("metrics/location") if el.get("name") == name]
    if not found:
        names = sorted({el.get("name", "") for el in root.iterfind("metrics/location")} - {""})
        raise UserInputError(
            f"--position {name}: {aircraft_xml.name} has no <metrics><location name={name!r}> "
            f"(it names {', '.join(names) or 'none'}); give cg or X,Y,Z"
        )
    el = found[0]
    unit = el.get("unit", "IN").upper()
    if unit not in UNIT_TO_M:
        raise UserInputError(
            f"{aircraft_xml}: <location name={name!r} unit={unit!r}>: expected one of IN, FT, M"
        )
    out = []
    for ax in ("x", "y", "z"):
        node = el.find(ax)
        try:
            out.append(float((node.text or "") if node is not None else "") * UNIT_TO_M[unit])
        except ValueError:
            raise UserInputError(
                f"{aircraft_xml}: <location name={name!r}>: <{ax}> is not a number"
            ) from None
    return out[0], out[1], out[2]


def body_position(
    location_m: tuple[float, float, float], cg_m: tuple[float, float, float]
) -> tuple[float, float, float]:
    """A structural-frame point from the CG in body axes (forward, right, down), m.

    Parameters
    ----------
    location_m
        The point, structural frame (x aft, y right, z up), m.
    cg_m
        The CG, structural frame, m.

    Returns
    -------
    tuple of float
        Forward, right, down from the CG, m.
    """
    return (
        -(location_m[0] - cg_m[0]),
        location_m[1] - cg_m[1],
        -(location_m[2] - cg_m[2]),
    )
