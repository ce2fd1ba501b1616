"""The attitude indicator drawn: one face from a bank and a pitch, and the pair "indicated | true".

Pure drawing from plain numbers (radians inside; degrees only in the printed caption), no log
reading; matplotlib is imported lazily. The face is a sky-pointer attitude indicator as the
Sperry horizon's descendants show it, seen by the pilot:

- the card (sky above, ground below, split by the white horizon bar, the pitch ladder on it)
  turns by the bank and slides by the pitch: in a right bank (roll > 0) the bar rises to the
  right, counter-clockwise by the bank; nose up (pitch > 0) moves it down by
  :data:`PITCH_SCALE_PER_RAD` face radii per radian;
- the bank pointer (the triangle on the card's rim) turns with the card, so it reads the bank
  on the fixed scale of the case (ticks at 10, 20, 30, 45 and 60 deg each side): in a right
  bank it moves left of the top index, as on the instrument;
- the miniature aircraft is fixed to the case.

Face coordinates: the card is the unit disc about (0, 0), x to the right, y up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

__all__ = [
    "BANK_TICKS_DEG",
    "GROUND_RGB",
    "PITCH_LADDER_DEG",
    "PITCH_SCALE_PER_RAD",
    "SKY_RGB",
    "Face",
    "FacePair",
    "Reading",
    "caption",
    "draw_face",
    "pair_figure",
]

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Face radii the horizon bar moves per radian of pitch (a quarter radius per 10 deg).
PITCH_SCALE_PER_RAD = 0.25 / math.radians(10.0)
#: The bank scale's ticks on the case, deg each side of the top index.
BANK_TICKS_DEG = (10.0, 20.0, 30.0, 45.0, 60.0)
#: The pitch ladder's rungs, deg (both signs; the 10s are labelled).
PITCH_LADDER_DEG = (5.0, 10.0, 15.0, 20.0)
#: The card's colours, RGB in 0-255 (a test finds the horizon bar by them).
SKY_RGB = (59, 130, 206)
GROUND_RGB = (140, 90, 43)
_AIRCRAFT_RGB = (255, 153, 0)
_CASE_RGB = (38, 38, 38)
#: Half-thickness of the horizon bar and the rungs, face radii.
_BAR_HALF = 0.015
#: Half-size of the sky and ground polygons (they cover the card at any pitch a gyro shows).
_FAR = 20.0


def _rgb(c: tuple[int, int, int]) -> tuple[float, float, float]:
    return (c[0] / 255, c[1] / 255, c[2] / 255)


@dataclass(frozen=True)
class Reading:
    """What one instant shows: the indicated and true attitude, rad, at the log's time ``t_s``.

    ``tau_s`` is the time from the roll-in start, ``heading_change_rad`` the heading change since
    it; ``roll_error_rad`` and ``pitch_error_rad`` are the log's (indicated - true); ``label``
    names the instant (``1s``, ``90deg``, ``rollout``, ``t12.5s``) or is empty.
    """

    t_s: float
    tau_s: float
    heading_change_rad: float
    true_roll_rad: float
    true_pitch_rad: float
    indicated_roll_rad: float
    indicated_pitch_rad: float
    roll_error_rad: float
    pitch_error_rad: float
    label: str = ""


def caption(reading: Reading) -> str:
    """The pair's caption: the time, the bank indicated and true, the errors, in degrees.

    Parameters
    ----------
    reading
        The instant.

    Returns
    -------
    str
        Two lines.
    """
    r = reading
    return (
        f"t = {r.t_s:.2f} s ({r.tau_s:+.2f} s from the roll-in), "
        f"turned {math.degrees(r.heading_change_rad):.1f} deg\n"
        f"bank: indicated {math.degrees(r.indicated_roll_rad):.2f} deg, true "
        f"{math.degrees(r.true_roll_rad):.2f} deg, error {math.degrees(r.roll_error_rad):+.2f} deg; "
        f"pitch error {math.degrees(r.pitch_error_rad):+.2f} deg"
    )


def _bar(y: float, half_width: float, half_height: float = _BAR_HALF) -> np.ndarray:
    """A horizontal bar's corners about the height ``y`` (face radii)."""
    return np.array(
        [
            [-half_width, y - half_height],
            [half_width, y - half_height],
            [half_width, y + half_height],
            [-half_width, y + half_height],
        ]
    )


class Face:
    """One attitude-indicator face on a matplotlib Axes; :meth:`set_attitude` moves its card.

    Parameters
    ----------
    ax
        The Axes to draw on (made square, limits about the face, no frame).
    roll_rad
        The bank the face shows, rad (right positive).
    pitch_rad
        The pitch the face shows, rad (nose up positive).
    """

    def __init__(self, ax: Axes, roll_rad: float = 0.0, pitch_rad: float = 0.0) -> None:
        from matplotlib.collections import LineCollection
        from matplotlib.patches import Circle, Polygon

        self.ax = ax
        ax.set_xlim(-1.2, 1.2)
        ax.set_ylim(-1.2, 1.2)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.add_patch(Circle((0, 0), 1.2, facecolor=_rgb(_CASE_RGB), edgecolor="none", zorder=0))
        clip = Circle((0, 0), 1.0, transform=ax.transData)
        white = "white"
        # the card: sky, ground, horizon bar and ladder move with pitch and bank; the pointer with bank
        self._pitched: list[Any] = [
            Polygon([[-_FAR, 0], [_FAR, 0], [_FAR, _FAR], [-_FAR, _FAR]], facecolor=_rgb(SKY_RGB), zorder=1),
            Polygon(
                [[-_FAR, 0], [_FAR, 0], [_FAR, -_FAR], [-_FAR, -_FAR]], facecolor=_rgb(GROUND_RGB), zorder=1
            ),
            Polygon(_bar(0.0, _FAR), facecolor=white, zorder=2),
        ]
        for deg in PITCH_LADDER_DEG:
            half = 0.22 if deg % 10 == 0 else 0.1
            for sign in (1.0, -1.0):
                y = sign * PITCH_SCALE_PER_RAD * math.radians(deg)
                self._pitched.append(Polygon(_bar(y, half, 0.008), facecolor=white, zorder=2))
                if deg % 10 == 0:
                    label = ax.text(0.27, y, f"{deg:.0f}", color=white, fontsize="x-small", va="center")
                    label.set(zorder=2, transform_rotates_text=True, rotation_mode="anchor")
                    self._pitched.append(label)
        pointer = [[0.0, 0.97], [-0.06, 0.85], [0.06, 0.85]]
        self._rolled: list[Any] = [Polygon(pointer, facecolor=white, edgecolor="black", lw=0.5, zorder=3)]
        for artist in self._pitched + self._rolled:
            if not artist.axes:
                ax.add_patch(artist)
            artist.set_clip_path(clip)
        # the case: the bank scale and its top index, and the miniature aircraft, fixed
        ticks = []
        for deg in BANK_TICKS_DEG:
            for sign in (1.0, -1.0):
                a = math.pi / 2 + sign * math.radians(deg)
                outer = 1.14 if deg in (30.0, 60.0) else 1.09
                ticks.append([(math.cos(a), math.sin(a)), (outer * math.cos(a), outer * math.sin(a))])
        ax.add_collection(LineCollection(ticks, colors=white, linewidths=1.5, zorder=4))
        ax.add_patch(Polygon([[0.0, 1.0], [-0.06, 1.14], [0.06, 1.14]], facecolor=white, zorder=4))
        orange = _rgb(_AIRCRAFT_RGB)
        for sign in (1.0, -1.0):
            wing = _bar(0.0, 0.2, 0.025) + np.array([sign * 0.4, 0.0])
            ax.add_patch(Polygon(wing, facecolor=orange, edgecolor="black", linewidth=0.5, zorder=5))
        ax.add_patch(Circle((0, 0), 0.04, facecolor=orange, edgecolor="black", linewidth=0.5, zorder=5))
        self.set_attitude(roll_rad, pitch_rad)

    def set_attitude(self, roll_rad: float, pitch_rad: float) -> None:
        """Turn and slide the card to show this bank and pitch.

        Parameters
        ----------
        roll_rad
            Bank, rad (right positive).
        pitch_rad
            Pitch, rad (nose up positive).
        """
        from matplotlib.transforms import Affine2D

        self.roll_rad, self.pitch_rad = float(roll_rad), float(pitch_rad)
        turn = Affine2D().rotate(self.roll_rad)
        slide = Affine2D().translate(0.0, -PITCH_SCALE_PER_RAD * self.pitch_rad)
        for artist in self._pitched:
            artist.set_transform(slide + turn + self.ax.transData)
        for artist in self._rolled:
            artist.set_transform(turn + self.ax.transData)


def draw_face(ax: Axes, roll_rad: float, pitch_rad: float) -> Face:
    """Draw one attitude-indicator face showing this bank and pitch.

    Parameters
    ----------
    ax
        The Axes to draw on.
    roll_rad
        Bank, rad (right positive).
    pitch_rad
        Pitch, rad (nose up positive).

    Returns
    -------
    Face
        The face; :meth:`Face.set_attitude` moves it (an animation's frames).
    """
    return Face(ax, roll_rad, pitch_rad)


class FacePair:
    """Two faces on one figure, the indicated attitude left and the true one right, captioned.

    Parameters
    ----------
    fig
        The figure (its whole area is used).
    reading
        The instant to show first.
    title
        A line above the faces (e.g. the log and the instant), or ``None``.
    """

    def __init__(self, fig: Figure, reading: Reading, title: str | None = None) -> None:
        self.fig = fig
        fig.set_facecolor("white")
        top = 0.88 if title else 0.94
        axes = [fig.add_axes((x, 0.15, 0.46, top - 0.17)) for x in (0.02, 0.52)]
        for ax, name in zip(axes, ("indicated", "true")):
            ax.set_title(name, fontsize="small", pad=2, y=1.0)  # placed, not measured (every frame)
        if title:
            fig.suptitle(title, fontsize="small", y=0.99)
        self.indicated = Face(axes[0])
        self.true = Face(axes[1])
        self.text = fig.text(0.5, 0.02, "", ha="center", va="bottom", fontsize="x-small")
        self.show(reading)

    def show(self, reading: Reading) -> None:
        """Show another instant (both faces and the caption).

        Parameters
        ----------
        reading
            The instant.
        """
        self.indicated.set_attitude(reading.indicated_roll_rad, reading.indicated_pitch_rad)
        self.true.set_attitude(reading.true_roll_rad, reading.true_pitch_rad)
        self.text.set_text(caption(reading))


def pair_figure(
    reading: Reading, title: str | None = None, size_px: tuple[int, int] = (640, 360), dpi: int = 100
) -> tuple[Figure, FacePair]:
    """A new figure (no pyplot, no global state) holding the pair "indicated | true".

    Parameters
    ----------
    reading
        The instant to show.
    title
        A line above the faces, or ``None``.
    size_px
        Width and height, pixels (at ``dpi``).
    dpi
        Dots per inch of the figure and of what it writes.

    Returns
    -------
    (Figure, FacePair)
        The figure (an Agg canvas attached) and its faces.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, FacePair(fig, reading, title)
