"""The study's report files: the horizon's faces and animation, the markdown pages, the HTML page.

The faces and their animation are drawn from the flights (:mod:`horizon_plugin.figures.pictures`).

Used by ``horizon study`` on the flights it holds in memory, and by ``horizon report`` on the
same flights read back from the study's logs: both draw from a
:class:`~horizon_plugin.analysis.metrics.Series`,
so the two write the same files. Nothing is written through a link: a ``faces/`` or ``scenarios/``
that is one is refused (one line), as the folder's owner refuses it before anything is written.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from horizon_plugin.analysis.compare import Comparison, LongTurn, Pair, long_turn
from horizon_plugin.analysis.series import Series
from horizon_plugin.core.doc import Image
from horizon_plugin.core.errors import HorizonError
from horizon_plugin.core.outputs import written_whole
from horizon_plugin.core.ownership import inside
from horizon_plugin.figures.faces import caption
from horizon_plugin.figures.pictures import (
    DEFAULT_AT,
    FaceTrack,
    animation_plan,
    parse_at,
    resolve,
    write_animation,
    write_frames,
)

from .html import render_html
from .pages import FaceShot, StudyContent, study_pages

__all__ = [
    "ANIMATED",
    "FACE_INSTANTS",
    "GIF_DPI",
    "GIF_FPS",
    "GIF_FRAMES",
    "GIF_SIZE_PX",
    "LONG_TURN_SCENARIO",
    "REPORT_OWNED",
    "animate_flight",
    "draw_faces",
    "face_track_of",
    "faces_of",
    "long_turn_of",
    "long_turn_or_none",
    "write_report",
]

#: The main scenarios' instants drawn on the first page (``horizon frames --at`` syntax). A study
#: flying none of them draws :data:`~horizon_plugin.figures.pictures.DEFAULT_AT` of its first turn.
FACE_INSTANTS = {
    "turn_entry_25deg_1s_case_b": "1s",
    "turn_360_25deg": "90deg,180deg,rollout",
}
#: The scenario whose faces are animated (else the first one drawn), from 1 s before the roll-in
#: to 15 s after the roll-out (or the end), in :data:`GIF_FRAMES` frames at :data:`GIF_FPS`.
ANIMATED = "turn_360_25deg"
GIF_FRAMES = 32
GIF_FPS = 4
GIF_SIZE_PX = (480, 270)
GIF_DPI = 75
#: The files the report writes in the study folder (the study's ownership patterns include them).
REPORT_OWNED = (
    "report.md",
    "report.html",
    "sensitivity.md",
    "options.md",
    "limit_cycle.md",
    "acceleration.md",
    "closed_loop.md",
    "textbook.md",
    "scenarios/*.md",
    "faces/*.png",
    "faces/*.gif",
)
#: The scenario whose matched ramp the limit-cycle page holds at its steady bank for
#: ``compare.LONG_TURN_S`` (else the first steady turn without a roll-out).
LONG_TURN_SCENARIO = "turn_entry_25deg_1s_case_b"


def long_turn_of(pairs: list[Pair], known: dict[str, LongTurn | None] | None = None) -> LongTurn | None:
    """The limit-cycle page's long ramp (a ramp: half a second, where JSBSim would take seconds).

    Parameters
    ----------
    pairs
        The flights against their ramps.
    known
        Long ramps already flown (the study's workers fly :data:`LONG_TURN_SCENARIO`'s beside the
        other flights), by flight; ``None`` for a flight whose long ramp failed.

    Returns
    -------
    LongTurn or None
        :data:`LONG_TURN_SCENARIO`'s, else the first steady turn's that has no roll-out.
    """
    cands = [p for p in pairs if p.steady is not None and p.steady.rollout_t_s is None]
    cands.sort(key=lambda p: p.real.name != LONG_TURN_SCENARIO)
    for p in cands:
        if known is not None and p.real.name in known:
            lt = known[p.real.name]
            if lt is not None:
                return lt
            continue
        try:
            return long_turn(p.real)
        except HorizonError:
            continue
    return None


def long_turn_or_none(s: Series) -> LongTurn | None:
    """One flight's long ramp (:func:`~horizon_plugin.analysis.compare.long_turn`), ``None`` if it has none.

    Parameters
    ----------
    s
        The flight, a steady turn without a roll-out.

    Returns
    -------
    LongTurn or None
        The long ramp, or ``None`` where :func:`long_turn_of` would go on to the next flight.
    """
    try:
        return long_turn(s)
    except HorizonError:
        return None


def _folder(out_dir: Path, name: str) -> Path:
    """A subfolder of the study folder, created if missing (refused if it is a link)."""
    d = inside(out_dir, name)
    d.mkdir(exist_ok=True)
    return d


def _none(paths: list[Path]) -> None:
    """Record nothing (the default of the writers' ``record``)."""


def face_track_of(s: Series, log: Path) -> FaceTrack:
    """A flight's faces from its series (indicated = true + error, as the log's ``/horizon`` holds it).

    Parameters
    ----------
    s
        The flight.
    log
        Its log (named in the frames' titles).

    Returns
    -------
    FaceTrack
        What :mod:`horizon_plugin.figures.pictures` draws from.
    """
    return FaceTrack(log, s, s.roll_rad + s.roll_error_rad, s.pitch_rad + s.pitch_error_rad)


def animate_flight(s: Series, log: Path, out_dir: Path) -> tuple[str, str]:
    """The animation of one flight's faces (GIF in ``out_dir/faces``), as the report embeds it.

    The study draws it in a worker, a task of its own once :data:`ANIMATED` is flown, beside the
    other flights, instead of after them.

    Parameters
    ----------
    s
        The flight.
    log
        Its log.
    out_dir
        The study folder.

    Returns
    -------
    (str, str)
        The file (relative to ``out_dir``) and its caption.
    """
    _folder(out_dir, "faces")
    return _animate(face_track_of(s, log), out_dir)


def _animate(
    track: FaceTrack, out_dir: Path, record: Callable[[list[Path]], None] = _none
) -> tuple[str, str]:
    s = track.series
    end = float(s.t_s[-1])
    shots, _ = resolve(track, parse_at("rollout"), skip_unreached=True)
    if shots:
        end = min(end, float(s.t_s[shots[0][1]]) + 15.0)
    start = max(float(s.t_s[0]), s.roll_in_start_s - 1.0)
    speed = float(math.ceil((end - start) * GIF_FPS / (GIF_FRAMES - 1)))
    plan = animation_plan(track, GIF_FPS, speed, start, end)
    rel = f"faces/{s.name}.gif"
    res = write_animation(track, plan, out_dir / rel, progress=False, size_px=GIF_SIZE_PX, dpi=GIF_DPI)
    record([out_dir / rel])
    note = (
        f"{s.name} animated: t = {res.start_s - s.roll_in_start_s:+.0f} to "
        f"{res.end_s - s.roll_in_start_s:+.0f} s from the roll-in start at {res.speed:g} times real time, "
        f"{res.frames} frames at {res.fps} per second ({res.playback_s:.0f} s), left indicated, right true."
    )
    return rel, note


def faces_of(s: Series, log: Path, out_dir: Path, at: str) -> list[FaceShot]:
    """One flight's faces at its instants (PNG in ``out_dir/faces``), as the first page shows them.

    The study draws them in a worker, beside the other flights, instead of after them.

    Parameters
    ----------
    s
        The flight.
    log
        Its log (the frames name it).
    out_dir
        The study folder.
    at
        The instants (``horizon frames --at`` syntax; those never reached are skipped).

    Returns
    -------
    list of FaceShot
        The instants drawn.
    """
    _folder(out_dir, "faces")
    return _faces(face_track_of(s, log), out_dir, at)


def _faces(
    track: FaceTrack, out_dir: Path, at: str, record: Callable[[list[Path]], None] = _none
) -> list[FaceShot]:
    name = track.series.name
    found, _skipped = resolve(track, parse_at(at), skip_unreached=True)
    files = [out_dir / "faces" / f"{name}_{inst.label}.png" for inst, _k in found]
    readings = write_frames(track, found, files)
    record(files)
    return [
        FaceShot(name, inst.label, inst.title, f"faces/{f.name}", caption(r).replace("\n", "; "))
        for (inst, _k), f, r in zip(found, files, readings)
    ]


def draw_faces(
    out_dir: Path,
    cmp: Comparison | None,
    logs_dir: Path,
    animation: tuple[str, str] | None = None,
    drawn: dict[str, list[FaceShot]] | None = None,
    record: Callable[[list[Path]], None] = _none,
) -> tuple[list[FaceShot], str | None, str]:
    """The main scenarios' faces at their instants (PNG) and one scenario's animation (GIF).

    Parameters
    ----------
    out_dir
        The study folder (the files go to ``faces/``).
    cmp
        The flights against their ramps (the turns drawn are among them).
    logs_dir
        The folder of the flights' logs (the frames name their log).
    animation
        The animated scenario's GIF and caption if already drawn (:func:`animate_flight`).
    drawn
        The faces already drawn at their :data:`FACE_INSTANTS` (:func:`faces_of`), by flight.
    record
        Called with the files drawn here, as each is written.

    Returns
    -------
    (list of FaceShot, str or None, str)
        The instants drawn, the animation's file (relative to ``out_dir``) and its caption.
    """
    if cmp is None or not cmp.pairs:
        return [], None, ""
    by = {p.real.name: p for p in cmp.pairs}
    chosen = [(by[name], at) for name, at in FACE_INSTANTS.items() if name in by]
    if not chosen:
        chosen = [(cmp.pairs[0], DEFAULT_AT)]
    _folder(out_dir, "faces")
    shots: list[FaceShot] = []
    tracks = []
    for pair, at in chosen:
        name = pair.real.name
        track = face_track_of(pair.real, logs_dir / f"{name}.mcap")
        if drawn is not None and name in drawn and FACE_INSTANTS.get(name) == at:
            shots += drawn[name]
        else:
            shots += _faces(track, out_dir, at, record)
        tracks.append(track)
    anim = next((t for t in tracks if t.series.name == ANIMATED), tracks[0])
    if animation is not None and anim.series.name == ANIMATED:
        gif, note = animation
    else:
        gif, note = _animate(anim, out_dir, record)
    return shots, gif, note


def write_report(
    out_dir: Path,
    content: StudyContent,
    logs_dir: Path | None = None,
    animation: tuple[str, str] | None = None,
    drawn: dict[str, list[FaceShot]] | None = None,
    record: Callable[[list[Path]], None] = _none,
) -> list[Path]:
    """Draw the faces, write every markdown page and ``report.html``.

    Parameters
    ----------
    out_dir
        The study folder.
    content
        The study's results (its ``faces`` and ``animation`` are drawn here).
    logs_dir
        The flights' logs (default ``out_dir/logs``).
    animation
        The animation if a worker drew it (:func:`animate_flight`), else it is drawn here.
    drawn
        The faces a worker drew (:func:`faces_of`), by flight; the others are drawn here.
    record
        Called with each file written here (faces, pages, ``report.html``) as it is written.

    Returns
    -------
    list of Path
        The pages written, ``report.md`` first and ``report.html`` last.
    """
    logs = logs_dir or out_dir / "logs"
    shots, gif, note = draw_faces(out_dir, content.cmp, logs, animation, drawn, record)
    content = replace(content, faces=shots, animation=gif, animation_note=note)
    pages = study_pages(content)
    written = []
    for page in pages:
        path = inside(out_dir, page.path)
        if path.parent != out_dir:
            _folder(out_dir, path.parent.relative_to(out_dir).as_posix())
        with written_whole(path) as tmp:
            tmp.write_text(page.markdown())
        record([path])
        written.append(path)
    glance = next((Image(f.src, f"{f.scenario} {f.label}", f"{f.scenario}, {f.title}") for f in shots), None)
    html = render_html(
        pages,
        out_dir,
        glance,
        "Written by horizon study (rebuilt from a study folder by horizon report); every figure is embedded.",
    )
    with written_whole(out_dir / "report.html") as tmp:
        tmp.write_text(html, encoding="utf-8")
    record([out_dir / "report.html"])
    return [*written, out_dir / "report.html"]
