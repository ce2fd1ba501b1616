"""What a co-simulation run produced: its summary, its flight's analysis, its status."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from horizon_plugin.loop.manoeuvres import FlightFigures, FlightKind, SettleCheck
from horizon_plugin.loop.runner import Collector, RollInSummary

from .scenario import Scenario
from .trim import TrimResult

__all__ = ["CosimResult"]


@dataclass(frozen=True)
class CosimResult:
    """What a co-simulation run produced."""

    summary: RollInSummary
    scenario: Scenario
    aircraft: str
    trim: TrimResult | None
    status: str
    reason: str | None
    log: str | None
    wall_s: float
    collector: Collector | None = field(default=None, repr=False)
    #: the run description (the log's ``run.json``)
    run: dict[str, Any] = field(default_factory=dict, repr=False)
    #: what kind of flight it was (declared by the script or found from the flight), ``None`` if not analysed
    flight: FlightKind | None = None
    #: whether the aircraft was settled before the manoeuvre (``None``: no manoeuvre, or not analysed)
    settle: SettleCheck | None = None
    #: the whole flight's largest errors and tilt, and when
    figures: FlightFigures | None = None

    #: what the run itself must tell its user (before the settle check's), one line each
    notes: tuple[str, ...] = ()

    @property
    def warnings(self) -> list[str]:
        """What a user must know of the run (its notes, a settle that did not hold), one line each."""
        return [*self.notes, *(self.settle.warnings if self.settle is not None else [])]

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-ready dict: the log, the summary, the scenario, the status, the trim,
        the flight's kind, the settle check, the whole-flight figures and the warnings."""
        return {
            "log": self.log,
            **self.summary.to_dict(),
            "script": str(self.scenario.path),
            "scenario": self.scenario.name,
            "aircraft": self.aircraft,
            "status": self.status,
            "reason": self.reason,
            "wall_s": self.wall_s,
            "trim": self.trim.to_dict() if self.trim else None,
            "flight": self.flight.to_dict() if self.flight else None,
            "settle": self.settle.to_dict() if self.settle else None,
            "figures": self.figures.to_dict() if self.figures else None,
            "warnings": self.warnings,
        }
