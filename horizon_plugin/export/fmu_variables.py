"""The FMU's Real variables as pythonfmu 0.7.0 registers them, with units, and the unit definitions."""

from __future__ import annotations

from typing import Any
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Real

from .fmu_interface import UNITS

__all__ = ["UnitReal", "unit_definitions"]


class UnitReal(Real):
    """pythonfmu's Real with a unit and display unit, its start written to round-trip exactly."""

    def __init__(self, name: str, unit: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        node = super().to_xml()
        real = node.find("Real")
        if real is None:  # pragma: no cover - pythonfmu's Real always writes one
            return node
        real.set("unit", self.unit)
        display = UNITS[self.unit][2]
        if display is not None:
            real.set("displayUnit", display[0])
        if self.start is not None:
            real.set("start", repr(float(self.start)))
        return node


def unit_definitions() -> Element:
    """The ``UnitDefinitions`` element for :data:`UNITS`."""
    defs = Element("UnitDefinitions")
    for name, (base, factor, display) in UNITS.items():
        unit = SubElement(defs, "Unit", {"name": name})
        attrs = {k: str(v) for k, v in base.items()}
        if factor != 1.0:
            attrs["factor"] = repr(factor)
        SubElement(unit, "BaseUnit", attrs)
        if display is not None:
            SubElement(unit, "DisplayUnit", {"name": display[0], "factor": repr(display[1])})
    return defs
