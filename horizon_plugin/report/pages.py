"""The study's pages: a first page that reads in two minutes, and a page per detail.

The first page: the answer, the summary table and figure, the horizon's faces, links. The
details: the sensitivity, the options, the limit cycle, the accelerations, the flights on the
instrument, the texts' pattern, one per scenario.

Each page is a :class:`~horizon_plugin.core.doc.Page` of blocks made from the study's result objects;
``report.md`` and the detail pages are their markdown, ``report.html``
(:mod:`horizon_plugin.report.html`) renders the same blocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from horizon_plugin.analysis.acceleration import AccelerationAnalysis
from horizon_plugin.analysis.closed_loop import ClosedLoopRow, closed_loop_blocks
from horizon_plugin.analysis.compare import Comparison, LongTurn, SensitivityRow, SummaryRow
from horizon_plugin.analysis.effects import OptionRow, options_blocks
from horizon_plugin.analysis.textbook import TextbookRow, textbook_blocks
from horizon_plugin.analysis.vacuum_failure import FailureRow, failure_grid
from horizon_plugin.core.doc import (
    Block,
    Bullet,
    Bullets,
    Heading,
    Image,
    Link,
    Links,
    Page,
    Paragraph,
    Table,
)
from horizon_plugin.loop.manoeuvres import SPEED_CHANGES

from .acceleration import acceleration_blocks
from .answer import answer_bullets, summary_paragraph
from .comparison import ERRORS_EXPLAINED, pair_blocks
from .steady_turn import long_turn_blocks
from .summary import summary_grid

__all__ = [
    "FIRST_PAGE",
    "INTRO",
    "TITLE",
    "FaceShot",
    "StudyContent",
    "flights_blocks",
    "intro_text",
    "sensitivity_grid",
    "study_pages",
]

#: The first page's file.
FIRST_PAGE = "report.md"
TITLE = "horizon_plugin study: the Sperry horizon's error in realistic roll-ins and in the paper's ramp"
INTRO = (
    "The founding paper (Sasaki, Iwana & Miyasaka) assumed the turn rate grows linearly, mu' = c t, and "
    "found the horizon's error one second into the turn to be about 4.1e-3 rad (0.23 deg, 14'), too "
    "small to see; turn error appears only once the turn is steady. Here JSBSim flies the {what} "
    "({flown}){ramps}."
)
#: How the pages name an aircraft (the project's own by its type; any other by its JSBSim name).
AIRCRAFT_NAMES = {"a5m4": "the project's A5M4"}


def _span(values: list[float], fmt: str) -> str:
    lo, hi = min(values), max(values)
    return format(lo, fmt) if format(lo, fmt) == format(hi, fmt) else f"{lo:{fmt}}-{hi:{fmt}}"


def intro_text(flights: list[dict[str, Any]]) -> str:
    """The first page's opening paragraph, naming the aircraft, speeds and altitudes the study flew.

    Parameters
    ----------
    flights
        Each scenario's flight record (:func:`~horizon_plugin.study.tasks.flight_record`: aircraft,
        ``tas_kmh``,
        ``altitude_m``).

    Returns
    -------
    str
        The paragraph; every number in it is one of the flights'.
    """
    known = [f for f in flights if f.get("tas_kmh") is not None and f.get("altitude_m") is not None]
    turns = [f for f in flights if f.get("kind") == "turn entry"]
    what = "roll-ins" if turns and len(turns) == len(flights) else "scenarios"
    ramps = " and the same instrument model is fed the matched linear ramps" if turns else ""
    intro = INTRO.replace("{what}", what).replace("{ramps}", ramps)
    if not known:
        return intro.replace(" ({flown})", "")
    parts = []
    for ac in dict.fromkeys(str(f["aircraft"]) for f in known):
        of = [f for f in known if f["aircraft"] == ac]
        speed = _span([float(f["tas_kmh"]) for f in of], ".0f")
        height = _span([float(f["altitude_m"]) for f in of], ",.0f")
        parts.append(f"{AIRCRAFT_NAMES.get(ac, f'the {ac}')} at {speed} km/h, {height} m")
    return intro.replace("{flown}", "; ".join(parts))


def flights_blocks(flights: list[dict[str, Any]]) -> list[Block]:
    """The flights of no manoeuvre the study compares (a cruise, a flight on the ground...): what
    each was and its whole-flight figures; and every flight that was not settled before its
    manoeuvre, with the numbers.

    Parameters
    ----------
    flights
        Each scenario's flight record.

    Returns
    -------
    list of Block
        Nothing when every flight was a compared manoeuvre and settled.
    """
    out: list[Block] = []
    other = [f for f in flights if f.get("kind") not in (None, "turn entry", *SPEED_CHANGES)]
    if other:
        head = (
            "scenario",
            "aircraft",
            "the flight",
            "largest roll error",
            "largest pitch error",
            "largest tilt",
        )

        def at(fig: dict[str, Any] | None, key: str) -> str:
            v, t = (fig or {}).get(f"max{key}_rad"), (fig or {}).get(f"max{key}_at_s")
            return "-" if v is None or t is None else f"{math.degrees(v):+.3f} deg at {t:.1f} s"

        def text(v: Any) -> str:
            return "-" if v is None else str(v)

        rows = tuple(
            (
                text(f.get("name")),
                text(f.get("aircraft")),
                text(f.get("sentence")),
                at(f.get("figures"), "_abs_roll_error"),
                at(f.get("figures"), "_abs_pitch_error"),
                at(f.get("figures"), "_tilt"),
            )
            for f in other
        )
        out += [
            Heading("Flights with no manoeuvre to compare", anchor="flights"),
            Paragraph(
                "These flights have no roll-in and no speed change or pull-up (found from each flight's own "
                "numbers, or as its script declares): they are not compared with the paper's ramp; their "
                "whole flight's largest errors are these."
            ),
            Table(head, rows),
        ]
    unsettled = [f for f in flights if f.get("warnings")]
    if unsettled:
        out += [
            Heading("Not settled before the manoeuvre", anchor="settle"),
            Paragraph(
                "Their error is not the manoeuvre's alone: the aircraft (or the gyro) was still moving when "
                "the manoeuvre began."
            ),
            Bullets(
                tuple(
                    Bullet(f"{f['name']} ({f['aircraft']}): " + "; ".join(f["warnings"])) for f in unsettled
                )
            ),
        ]
    return out


@dataclass(frozen=True)
class FaceShot:
    """One drawn instant: the scenario, the instant (``label``, ``title``), the PNG (relative to the
    study folder) and its caption (the faces' own: time, bank indicated and true, the errors)."""

    scenario: str
    label: str
    title: str
    src: str
    caption: str


@dataclass
class StudyContent:
    """Everything the pages are made of: the study's result objects and the files drawn for them.

    ``figures`` holds each scenario's figure files (relative to the study folder), ``faces`` the
    drawn instants and ``animation`` the animated faces' file (or ``None``) with its ``animation_note``.
    """

    cmp: Comparison | None
    rows: list[SummaryRow]
    sens: list[SensitivityRow]
    figures: dict[str, list[str]]
    failures: list[tuple[str, str]]
    long: LongTurn | None = None
    options: list[OptionRow] = field(default_factory=list)
    accel: list[AccelerationAnalysis] = field(default_factory=list)
    loops: list[ClosedLoopRow] = field(default_factory=list)
    vacuum: list[FailureRow] = field(default_factory=list)
    book: list[TextbookRow] = field(default_factory=list)
    faces: list[FaceShot] = field(default_factory=list)
    animation: str | None = None
    animation_note: str = ""
    #: each scenario's flight record (:func:`~horizon_plugin.study.tasks.flight_record`: aircraft, speed,
    #: kind, settle)
    flights: list[dict[str, Any]] = field(default_factory=list)


def sensitivity_grid(sens: list[SensitivityRow]) -> Table:
    """The sensitivity rows as a table.

    Parameters
    ----------
    sens
        Each flight replayed with each parameter set.

    Returns
    -------
    Table
        E at 1 s in mrad, tilts in deg.
    """
    head = ("scenario", "parameters", "E at 1 s (mrad)", "tilt after 180 deg (deg)", "max tilt (deg)")
    cells = tuple(
        (
            r.scenario,
            r.param_set,
            f"{r.E_1s_rad * 1e3:.3f}",
            "-" if math.isnan(r.tilt_180_rad) else f"{math.degrees(r.tilt_180_rad):.2f}",
            f"{math.degrees(r.max_tilt_rad):.2f}",
        )
        for r in sens
    )
    return Table(head, cells)


_BACK = Links((Link("the report", FIRST_PAGE, "the answer, the summary and the faces"),))


def _scenario_page(c: StudyContent, name: str) -> Page:
    pair = next(p for p in c.cmp.pairs if p.real.name == name) if c.cmp is not None else None
    assert pair is not None
    faces: list[Block] = [
        Image(f.src, f"{f.scenario} {f.label}", f"{f.title}: {f.caption}")
        for f in c.faces
        if f.scenario == name
    ]
    return Page(
        f"scenarios/{name}.md",
        name,
        [Paragraph(ERRORS_EXPLAINED), *pair_blocks(pair, c.figures.get(name, [])), *faces, _BACK],
    )


def _detail_pages(c: StudyContent) -> list[tuple[Page, str]]:
    """The detail pages, each with its note for the first page's list of links."""
    out: list[tuple[Page, str]] = []
    if c.sens:
        blocks: list[Block] = [
            Paragraph(
                "Each logged flight replayed with each of the instrument's parameter sets (no flying again)."
            ),
            Image("sensitivity.png", "sensitivity"),
            sensitivity_grid(c.sens),
            _BACK,
        ]
        out.append(
            (
                Page(
                    "sensitivity.md", "Sensitivity to the instrument (replays of the logged flights)", blocks
                ),
                f"{len(c.sens)} replays",
            )
        )
    if c.options:
        title = "The instrument as it sits and spins: replays with each option"
        out.append(
            (Page("options.md", title, [*options_blocks(c.options), _BACK]), f"{len(c.options)} replays")
        )
    if c.long is not None:
        lc = c.long.limit_cycle
        title = "The limit cycle of the steady turn (a long matched ramp)"
        note = f"{lc.revolutions} revolutions of {c.long.matched_to}'s matched ramp"
        out.append((Page("limit_cycle.md", title, [*long_turn_blocks(c.long), _BACK]), note))
    if c.accel:
        title = "Acceleration errors: the false climb and the false descent (no roll-in, no ramp)"
        note = ", ".join(a.name for a in c.accel)
        out.append((Page("acceleration.md", title, [*acceleration_blocks(c.accel, c.figures), _BACK]), note))
    if c.loops or c.vacuum:
        blocks = []
        if c.loops:
            blocks += [
                Paragraph(
                    "Each scenario flown on the horizon's indication (ap/on-instrument) beside its twin "
                    "flown on the true attitude; bank and pitch means over the steady turn, heights from "
                    "the roll-in start."
                ),
                *closed_loop_blocks(c.loops),
            ]
        if c.vacuum:
            blocks += [
                Heading("A vacuum failure in cloud"),
                Paragraph(
                    "The pump fails a minute into a turn flown on the horizon (rotor option on); beside it "
                    "the same flight with the pump working. The error is the largest of the bank error, the "
                    "pitch error and the tilt. The model has no slow-rotor wander (pendulosity, bearing "
                    "friction): once the erection stops, the spin axis holds its direction, so the failed "
                    "horizon keeps the tilt the turn had built."
                ),
                failure_grid(c.vacuum),
            ]
        names = sorted({r.scenario for r in c.loops} | {r.scenario for r in c.vacuum})
        title = (
            "Flying by the erring horizon in cloud (the autopilot on the indicated attitude), "
            "and a vacuum failure"
        )
        out.append((Page("closed_loop.md", title, [*blocks, _BACK]), ", ".join(names)))
    if c.book:
        title = "The textbooks' turn-error pattern beside the model's"
        out.append(
            (
                Page("textbook.md", title, [*textbook_blocks(c.book), _BACK]),
                f"{len(c.book)} statements checked",
            )
        )
    return out


def _first_page(c: StudyContent, details: list[tuple[Page, str]], scenarios: list[Page]) -> Page:
    blocks: list[Block] = [
        Paragraph(intro_text(c.flights)),
        Heading("The answer in brief"),
        Bullets(tuple(answer_bullets(c.cmp, c.rows, c.sens, c.accel, c.loops, c.vacuum, c.book))),
    ]
    if c.rows:
        blocks += [
            Heading("Summary", anchor="summary"),
            summary_grid(c.rows),
            Paragraph(summary_paragraph(c.cmp, c.rows)),
            Image("summary.png", "summary"),
        ]
    if c.faces:
        blocks += [
            Heading("The horizon drawn: indicated beside true", anchor="faces"),
            Paragraph(
                "Each picture shows the attitude indicator twice, drawn from the study's own logs: left "
                "what the gyro indicates, right the aircraft's true attitude; under them the time, the bank "
                "indicated and true and the errors (indicated - true)."
            ),
            *(
                Image(f.src, f"{f.scenario} {f.label}", f"{f.scenario}, {f.title}: {f.caption}")
                for f in c.faces
            ),
        ]
        if c.animation:
            blocks.append(Image(c.animation, "animation", c.animation_note))
    blocks += flights_blocks(c.flights)
    if c.failures:
        blocks += [
            Heading("Scenarios that failed"),
            Bullets(tuple(Bullet(f"{n}: {why}") for n, why in c.failures)),
        ]
    if details:
        blocks += [Heading("The detail"), Links(tuple(Link(p.title, p.path, note) for p, note in details))]
    if scenarios:
        by = {r.scenario: r for r in c.rows}
        links = []
        for p in scenarios:
            r = by.get(p.title)
            note = (
                f"E at 1 s {r.E_1s_real_rad * 1e3:.3f} mrad, tilt after 180 deg "
                + ("-" if math.isnan(r.tilt_180_rad) else f"{math.degrees(r.tilt_180_rad):.2f} deg")
                if r is not None
                else ""
            )
            links.append(Link(p.title, p.path, note))
        blocks += [Heading("Scenario by scenario"), Links(tuple(links))]
    return Page(FIRST_PAGE, TITLE, blocks)


def study_pages(c: StudyContent) -> list[Page]:
    """Every page of the study, the first page first, the scenario pages last.

    Parameters
    ----------
    c
        The study's results and drawn files.

    Returns
    -------
    list of Page
        ``report.md``, the detail pages, ``scenarios/<name>.md``.
    """
    details = _detail_pages(c)
    scenarios = [_scenario_page(c, p.real.name) for p in c.cmp.pairs] if c.cmp is not None else []
    return [_first_page(c, details, scenarios), *(p for p, _ in details), *scenarios]
