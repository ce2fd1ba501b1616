"""The horizon drawn from a log: its faces at chosen instants (PNG) and their animation.

The faces "indicated | true" at chosen instants (PNG), and an animation of them (GIF with
matplotlib's Pillow writer, MP4 with ffmpeg).

Instants (``horizon frames --at``): ``1s`` (seconds after the roll-in start, any number: ``2.5s``,
``-1s``), ``90deg`` (degrees of heading change since the roll-in, either direction:
:func:`~horizon_plugin.analysis.metrics.index_after_heading`), ``rollout`` (the bank back under 5 deg
after the turn: :func:`~horizon_plugin.analysis.metrics.rollout_index`), or a bare number: the log's time
``t`` in s. Each shows the logged step nearest to it. The roll-in start is the log's own
(``run.json``'s ``roll_in_start_s``), as every analysis reads it.
"""

from __future__ import annotations

import contextlib
import math
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from horizon_plugin.analysis.metrics import (
    ANALYSIS_TOPICS,
    Series,
    index_after_heading,
    rollout_index,
    series,
)
from horizon_plugin.core import interrupts
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.outputs import file_out, out_dir, refuse_existing, written_whole
from horizon_plugin.log import read_log

from .faces import Reading, pair_figure

if TYPE_CHECKING:
    from matplotlib.animation import AbstractMovieWriter

__all__ = [
    "DEFAULT_AT",
    "MAX_FRAMES",
    "MOVIE_SUFFIXES",
    "AnimationPlan",
    "AnimationResult",
    "FaceTrack",
    "FramesResult",
    "Instant",
    "animate",
    "animation_plan",
    "face_track",
    "frames",
    "movie_writer",
    "parse_at",
    "resolve",
    "write_animation",
    "write_frames",
]

#: The instants ``horizon frames`` draws when ``--at`` is not given (those the flight reaches).
DEFAULT_AT = "1s,90deg,180deg,rollout"
#: Default bound on an animation's frames (a GIF's are held in memory: ~1.3 MB each, measured).
MAX_FRAMES = 2000
#: The animation formats: suffix -> what writes it.
MOVIE_SUFFIXES = {".gif": "matplotlib's Pillow writer", ".mp4": "ffmpeg, on PATH"}
_AT_EXPECTED = (
    "expected 1s (s after the roll-in start), 90deg (heading change since the roll-in), rollout, "
    "or a time in s such as 12.5"
)
_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")


@dataclass(frozen=True)
class Instant:
    """One item of ``--at``: when to draw the faces.

    ``kind`` is ``roll_in`` (``after_roll_in_s`` after the roll-in start), ``heading``
    (``heading_change_rad`` of turn), ``rollout`` or ``time`` (the log's ``t_s``); ``label``
    names it in file names.
    """

    text: str
    kind: str
    label: str
    after_roll_in_s: float = math.nan
    heading_change_rad: float = math.nan
    t_s: float = math.nan

    @property
    def title(self) -> str:
        """The instant in words (a frame's title)."""
        if self.kind == "roll_in":
            return f"{self.after_roll_in_s:g} s after the roll-in start"
        if self.kind == "heading":
            return f"{math.degrees(self.heading_change_rad):g} deg of turn"
        if self.kind == "rollout":
            return "the roll-out"
        return f"t = {self.t_s:g} s"


def parse_at(text: str) -> list[Instant]:
    """The instants of a ``--at`` list (comma-separated; repeats dropped).

    Parameters
    ----------
    text
        E.g. ``1s,90deg,180deg,rollout,12.5``.

    Returns
    -------
    list of Instant
        In the order given.
    """
    out: list[Instant] = []
    for raw in text.split(","):
        item = raw.strip()
        unit = next((u for u in ("deg", "s") if item.endswith(u)), "")
        number = item.removesuffix(unit) if unit else item
        if item == "rollout":
            inst = Instant(item, "rollout", "rollout")
        elif _NUMBER.fullmatch(number) and math.isfinite(v := float(number)):
            if unit == "s":
                inst = Instant(item, "roll_in", item, after_roll_in_s=v)
            elif unit == "deg":
                if v <= 0:
                    raise UserInputError(f"--at {item}: expected a heading change above 0 deg")
                inst = Instant(item, "heading", item, heading_change_rad=math.radians(v))
            else:
                inst = Instant(item, "time", f"t{item}s", t_s=v)
        else:
            raise UserInputError(f"--at {item!r}: {_AT_EXPECTED}")
        if all(o.label != inst.label for o in out):
            out.append(inst)
    return out


@dataclass(frozen=True)
class FaceTrack:
    """A log's attitudes, true and indicated, step by step (rad), with the analysis' columns."""

    path: Path
    series: Series
    indicated_roll_rad: np.ndarray
    indicated_pitch_rad: np.ndarray

    def reading(self, k: int, label: str = "") -> Reading:
        """What step ``k`` shows.

        Parameters
        ----------
        k
            The step's index.
        label
            The instant's name, kept in the reading.

        Returns
        -------
        Reading
            The faces' plain numbers.
        """
        s = self.series
        return Reading(
            t_s=float(s.t_s[k]),
            tau_s=float(s.tau_s[k]),
            heading_change_rad=float(s.heading_change_rad[k]),
            true_roll_rad=float(s.roll_rad[k]),
            true_pitch_rad=float(s.pitch_rad[k]),
            indicated_roll_rad=float(self.indicated_roll_rad[k]),
            indicated_pitch_rad=float(self.indicated_pitch_rad[k]),
            roll_error_rad=float(s.roll_error_rad[k]),
            pitch_error_rad=float(s.pitch_error_rad[k]),
            label=label,
        )


def face_track(path: str | Path) -> FaceTrack:
    """Read a log's /fdm and /horizon for the faces.

    Parameters
    ----------
    path
        The MCAP log.

    Returns
    -------
    FaceTrack
        Its attitudes.
    """
    log = read_log(path, topics=ANALYSIS_TOPICS)
    hor = log.topic("/horizon")
    return FaceTrack(Path(path), series(log), hor["indicated_roll_rad"], hor["indicated_pitch_rad"])


def _nearest(t_s: np.ndarray, t: float) -> int:
    k = int(np.clip(np.searchsorted(t_s, t), 1, len(t_s) - 1))
    return k - 1 if t - t_s[k - 1] <= t_s[k] - t else k


def _index(track: FaceTrack, inst: Instant) -> int | str:
    """The step an instant shows, or why the flight never reaches it."""
    s = track.series
    name, t0, t1 = track.path, float(s.t_s[0]), float(s.t_s[-1])
    half = s.dt_s / 2
    if inst.kind == "heading":
        k = index_after_heading(s, math.degrees(inst.heading_change_rad))
        turned = float(np.max(np.abs(s.heading_change_rad)))
        return k if k is not None else f"{name} turns {math.degrees(turned):.1f} deg at most"
    if inst.kind == "rollout":
        k = rollout_index(s)
        return k if k is not None else f"{name} has no roll-out (its bank never returns under 5 deg)"
    t = s.roll_in_start_s + inst.after_roll_in_s if inst.kind == "roll_in" else inst.t_s
    if not t0 - half <= t <= t1 + half:
        return f"that is t = {t:g} s, and {name} holds t = {t0:g} to {t1:.6g} s"
    return _nearest(s.t_s, t)


def resolve(
    track: FaceTrack, instants: list[Instant], skip_unreached: bool = False
) -> tuple[list[tuple[Instant, int]], list[Instant]]:
    """Each instant's step; one that the flight never reaches is refused (or skipped).

    Parameters
    ----------
    track
        The log's attitudes.
    instants
        From :func:`parse_at`.
    skip_unreached
        Skip an instant the flight never reaches instead of raising (the default ``--at``).

    Returns
    -------
    (list of (Instant, int), list of Instant)
        The instants with their steps, and those skipped.
    """
    found, skipped = [], []
    for inst in instants:
        k = _index(track, inst)
        if isinstance(k, int):
            found.append((inst, k))
        elif skip_unreached:
            skipped.append(inst)
        else:
            raise UserInputError(f"--at {inst.text}: {k}; expected an instant the flight reaches")
    return found, skipped


@dataclass(frozen=True)
class FramesResult:
    """The PNG files written and the instants they show (the ``skipped`` were never reached)."""

    files: list[Path]
    readings: list[Reading]
    skipped: list[Instant] = field(default_factory=list)


def write_frames(track: FaceTrack, found: list[tuple[Instant, int]], files: list[Path]) -> list[Reading]:
    """Draw each instant's faces into its PNG (each file written whole, or not at all).

    Parameters
    ----------
    track
        The log's attitudes.
    found
        The instants and their steps (:func:`resolve`).
    files
        One PNG path per instant.

    Returns
    -------
    list of Reading
        What each frame shows.
    """
    readings = []
    fig = pair = None
    for (inst, k), path in zip(found, files):
        r = track.reading(k, inst.label)
        title = f"{track.path.name}: {inst.title}"
        if fig is None or pair is None:
            fig, pair = pair_figure(r, title)
        else:
            pair.show(r)
            fig.suptitle(title, fontsize="small", y=0.99)
        with written_whole(path) as tmp:
            fig.savefig(tmp, dpi=fig.dpi, pil_kwargs={"compress_level": 1})
        readings.append(r)
        interrupts.check()
    return readings


def frames(
    log: str, at: str | None, out: str, force: bool = False, max_frames: int | None = None
) -> FramesResult:
    """``horizon frames``: the faces at each instant of ``at``, as ``OUT/<log stem>_<instant>.png``.

    Everything is checked (the log, every instant, the outputs) before the first file is written.

    Parameters
    ----------
    log
        The MCAP log.
    at
        The ``--at`` list; ``None`` for :data:`DEFAULT_AT`, skipping the instants never reached.
    out
        The folder (created if missing).
    force
        Replace existing frames of the same names.
    max_frames
        Refuse a list of more instants (default :data:`MAX_FRAMES`).

    Returns
    -------
    FramesResult
        The files and what they show.
    """
    limit = MAX_FRAMES if max_frames is None else max_frames
    if at is not None and (n_at := at.count(",") + 1) > limit:
        raise UserInputError(
            f"--at: {n_at} instants, more than the limit of {limit} frames; pass --max-frames N to allow it"
        )
    instants = parse_at(DEFAULT_AT if at is None else at)
    track = face_track(log)
    found, skipped = resolve(track, instants, skip_unreached=at is None)
    if not found:
        raise UserInputError(f"{log}: the flight reaches none of {DEFAULT_AT}; pass --at with a time in s")
    folder = out_dir(out)
    files = [folder / f"{track.path.stem}_{inst.label}.png" for inst, _ in found]
    refuse_existing(files, force)
    return FramesResult(files, write_frames(track, found, files), skipped)


@dataclass(frozen=True)
class AnimationPlan:
    """An animation's frames: the log's time each shows (``t_s``) and its step (``indices``)."""

    t_s: np.ndarray
    indices: np.ndarray
    fps: int
    speed: float

    @property
    def playback_s(self) -> float:
        """How long the animation plays, s."""
        return len(self.indices) / self.fps


def animation_plan(
    track: FaceTrack,
    fps: int = 10,
    speed: float = 1.0,
    start_s: float | None = None,
    end_s: float | None = None,
    max_frames: int | None = None,
) -> AnimationPlan:
    """The frames of an animation of the log from ``start_s`` to ``end_s`` at ``speed`` times real time.

    Parameters
    ----------
    track
        The log's attitudes.
    fps
        Frames per second of the animation.
    speed
        Simulated seconds per second of playback (1: real time).
    start_s, end_s
        The log's time span shown, s (default: all of it).
    max_frames
        Refuse a plan of more frames (default :data:`MAX_FRAMES`).

    Returns
    -------
    AnimationPlan
        One frame every ``speed / fps`` s of the log.
    """
    t = track.series.t_s
    t0, t1 = float(t[0]), float(t[-1])
    a = t0 if start_s is None else start_s
    b = t1 if end_s is None else end_s
    span = f"{track.path} holds t = {t0:g} to {t1:.6g} s"
    for flag, v in (("--start-s", a), ("--end-s", b)):
        if not (math.isfinite(v) and t0 <= v <= t1):
            raise UserInputError(f"{flag} {v:g}: {span}; expected a time in it")
    if not a < b:
        raise UserInputError(f"--start-s {a:g} --end-s {b:g}: expected the start before the end")
    n_frames = (b - a) * fps / speed + 1e-9  # inf for a speed so small the division overflows
    limit = MAX_FRAMES if max_frames is None else max_frames
    if not n_frames < limit:
        count = f"{int(math.floor(n_frames)) + 1}" if math.isfinite(n_frames) else "unboundedly many"
        raise UserInputError(
            f"{b - a:g} s of log at speed {speed:g} and {fps} fps is {count} frames, more than the "
            f"limit of {limit}; pass --speed, --fps, --start-s/--end-s, or --max-frames N to allow it"
        )
    n = int(math.floor(n_frames)) + 1
    times = a + np.arange(n) * (speed / fps)
    return AnimationPlan(times, np.array([_nearest(t, x) for x in times]), fps, speed)


def movie_writer(path: Path, fps: int) -> AbstractMovieWriter:
    """The matplotlib writer for an animation file, chosen by its suffix (one line if it cannot be).

    Parameters
    ----------
    path
        The animation file (``.gif`` or ``.mp4``).
    fps
        Frames per second.

    Returns
    -------
    matplotlib.animation.AbstractMovieWriter
        ``PillowWriter`` for ``.gif``, ``FFMpegWriter`` for ``.mp4``.
    """
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix not in MOVIE_SUFFIXES:
        kinds = ", ".join(f"{k} ({v})" for k, v in MOVIE_SUFFIXES.items())
        raise UserInputError(f"--out {path}: unknown suffix {suffix or '(none)'!r}; expected {kinds}")
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if not animation.FFMpegWriter.isAvailable():
        raise UserInputError(
            f"--out {path}: an .mp4 needs ffmpeg, which is not on PATH; write a .gif instead"
        )
    return animation.FFMpegWriter(fps=fps)


@dataclass(frozen=True)
class AnimationResult:
    """An animation written: its file and size, frames, the log's span, and the time it took."""

    path: Path
    frames: int
    fps: int
    speed: float
    start_s: float
    end_s: float
    playback_s: float
    size_bytes: int
    wall_s: float


def write_animation(
    track: FaceTrack,
    plan: AnimationPlan,
    path: Path,
    progress: bool = True,
    size_px: tuple[int, int] = (640, 360),
    dpi: int = 100,
) -> AnimationResult:
    """Write the animation of the faces, written whole or not at all, a progress bar on stderr.

    Parameters
    ----------
    track
        The log's attitudes.
    plan
        Its frames (:func:`animation_plan`).
    path
        The ``.gif`` or ``.mp4`` file.
    progress
        Show the tqdm progress bar.
    size_px, dpi
        The frames' width and height in pixels, at ``dpi`` (as
        :func:`~horizon_plugin.figures.faces.pair_figure`).

    Returns
    -------
    AnimationResult
        What was written.
    """
    from matplotlib import animation
    from tqdm import tqdm

    writer = movie_writer(path, plan.fps)
    title = f"{track.path.name}, speed {plan.speed:g}x"
    fig, pair = pair_figure(track.reading(int(plan.indices[0])), title, size_px, dpi)
    wall0 = time.perf_counter()
    bar = tqdm(total=len(plan.indices), desc="animate", unit="frame", file=sys.stderr, disable=not progress)
    with written_whole(path) as tmp:
        writer.setup(fig, str(tmp), dpi=fig.dpi)
        try:
            for k in plan.indices:
                pair.show(track.reading(int(k)))
                writer.grab_frame()
                bar.update()
                interrupts.check()
            bar.set_postfix_str(f"writing {path.name}")
            writer.finish()
        except BaseException:
            # ffmpeg's process is ended; the Pillow writer's frames (in memory) are dropped unwritten
            if not isinstance(writer, animation.PillowWriter):
                with contextlib.suppress(Exception):
                    writer.finish()
            raise
        finally:
            bar.close()
    return AnimationResult(
        path,
        len(plan.indices),
        plan.fps,
        plan.speed,
        float(plan.t_s[0]),
        float(plan.t_s[-1]),
        plan.playback_s,
        path.stat().st_size,
        time.perf_counter() - wall0,
    )


def animate(
    log: str,
    out: str,
    fps: int = 10,
    speed: float = 1.0,
    start_s: float | None = None,
    end_s: float | None = None,
    max_frames: int | None = None,
    force: bool = False,
    progress: bool = True,
) -> AnimationResult:
    """``horizon animate``: the output, the log and the plan checked, then the animation written.

    Parameters
    ----------
    log
        The MCAP log.
    out
        The ``.gif`` or ``.mp4`` file.
    fps, speed, start_s, end_s, max_frames
        As :func:`animation_plan`.
    force
        Replace an existing file.
    progress
        Show the progress bar.

    Returns
    -------
    AnimationResult
        What was written.
    """
    movie_writer(Path(out), fps)  # an unknown suffix, or .mp4 without ffmpeg, before anything else
    path = file_out(out, force, "e.g. turn.gif")
    track = face_track(log)
    plan = animation_plan(track, fps, speed, start_s, end_s, max_frames)
    return write_animation(track, plan, path, progress)
