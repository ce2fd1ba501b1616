"""The aircraft as a run flies it, and the files a run's log attaches.

A copy carrying the exported gyro-horizon system (or one without it); the attachments are the
script, its initialization file and the aircraft's.
"""

from __future__ import annotations

import re
import shutil
from typing import Any

from horizon_plugin.core.errors import UserInputError

from .jsbsim_env import JSBSIM_ROOT

__all__ = ["NATIVE_SYSTEM", "attachments", "prepare_aircraft"]

#: The file name (stem) of the exported gyro-horizon system the project's aircraft carries.
NATIVE_SYSTEM = "gyro_horizon"
_NATIVE_LINE = re.compile(r'[ \t]*<system\s+file="gyro_horizon"\s*/>[ \t]*\n?')


def attachments(cosim: Any) -> list[tuple[str, str, bytes]]:
    """The script, its initialization file and the aircraft's files, for ``cosim``'s log.

    Returns
    -------
    list of (str, str, bytes)
        Name, media type and content of each file.
    """
    out = [(f"script/{cosim.scenario.path.name}", "application/xml", cosim.scenario.path.read_bytes())]
    init = cosim.init_file
    out.append((f"script/{init.name}", "application/xml", init.read_bytes()))
    src = cosim.aircraft_source
    ac = src / f"{cosim.aircraft}.xml"
    out.append((f"aircraft/{ac.name}", "application/xml", ac.read_bytes()))
    if src.parent != JSBSIM_ROOT / "aircraft":  # a stock aircraft is named by its JSBSim version
        for sub in ("Systems", "Engines"):
            d = src / sub
            if d.is_dir():
                for f in sorted(d.glob("*.xml")):
                    out.append((f"aircraft/{sub}/{f.name}", "application/xml", f.read_bytes()))
    return out


def prepare_aircraft(cosim: Any) -> None:
    """The aircraft as ``cosim`` flies it, in the work folder when it must differ from the source.

    ``--native``: a copy carrying the exported gyro-horizon system with this run's parameters
    (added with one ``<system file="gyro_horizon"/>`` line if the aircraft lacks it). Python
    instrument: an aircraft that carries the native system (the project's A5M4 does, for plain
    JSBSim) is flown as a copy without it, so that only the Python instrument publishes.
    """

    from horizon_plugin.export.native import write_system

    src = cosim.aircraft_source
    xml_text = (src / f"{cosim.aircraft}.xml").read_text()
    has_native = _NATIVE_LINE.search(xml_text) is not None
    if not cosim.native and not has_native:
        return
    base = cosim.work / "aircraft"
    dst = base / cosim.aircraft
    if not dst.exists():
        shutil.copytree(src, dst)
        xml = dst / f"{cosim.aircraft}.xml"
        if cosim.native:
            (dst / "Systems").mkdir(exist_ok=True)
            write_system(dst / "Systems" / f"{NATIVE_SYSTEM}.xml", cosim.params)
            if not has_native:
                if "</fdm_config>" not in xml_text:
                    raise UserInputError(f"{src}: no </fdm_config> to add the gyro-horizon system to")
                xml_text = xml_text.replace(
                    "</fdm_config>", f'  <system file="{NATIVE_SYSTEM}"/>\n</fdm_config>', 1
                )
        else:
            xml_text = _NATIVE_LINE.sub("", xml_text)
        xml.write_text(xml_text)
    cosim.aircraft_base = base
