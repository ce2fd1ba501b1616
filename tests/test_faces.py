"""The horizon drawn: the attitude-indicator face puts its horizon bar and bank
pointer where the attitude says; ``horizon frames`` and ``horizon animate`` draw real logs (a
JSBSim 360 deg turn cut after its roll-out, a short ramp) into PNGs and GIFs that decode to the
expected size and frame count; bad input is refused in one line and leaves no file behind."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import STUDY_TURN
from helpers import cli

from horizon_plugin.analysis import metrics
from horizon_plugin.cli.main import main
from horizon_plugin.core import interrupts
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.figures import faces, pictures
from horizon_plugin.log import read_log

SIZE_PX = 400


@pytest.fixture(scope="module")
def turn_log(short_study: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The 25 deg 360 deg turn flown by JSBSim (the session study's log, copied as ``turn.mcap``):
    roll-in at 5 s, 90 and 180 deg of turn at ~34 s and ~62 s, back under 5 deg of bank at ~119 s."""
    out = tmp_path_factory.mktemp("faces") / "turn.mcap"
    shutil.copyfile(short_study / "logs" / f"{STUDY_TURN}.mcap", out)
    return out


@pytest.fixture(scope="module")
def ramp_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 6 s linear ramp (roll-in at 2 s): it never turns 90 deg and never rolls out."""
    out = tmp_path_factory.mktemp("faces") / "ramp.mcap"
    p = cli("ramp", "--c", "0.1", "--case", "b", "--bank-deg", "25", "--duration-s", "6", "--out", str(out))
    assert p.returncode == 0, p.stderr
    return out


def _render(roll_deg: float, pitch_deg: float) -> tuple[np.ndarray, object]:
    """One face filling a square figure of SIZE_PX, as RGB pixels, and its Axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(SIZE_PX / 100, SIZE_PX / 100), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    faces.draw_face(ax, math.radians(roll_deg), math.radians(pitch_deg))
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int), ax


def _pixel(ax, x: float, y: float) -> tuple[int, int]:
    """(row, column) of the face point (x, y), rows from the top."""
    col, up = ax.transData.transform((x, y))
    return int(round(SIZE_PX - up)), int(round(col))


def _is(rgb: np.ndarray, ref: tuple[int, int, int]) -> np.ndarray:
    return np.all(np.abs(rgb - np.array(ref)) < 25, axis=-1)


@pytest.mark.parametrize("roll_deg, pitch_deg", [(0, 0), (25, 0), (-25, 5), (10, -8), (35, 4)])
def test_the_horizon_bar_lands_where_the_attitude_puts_it(roll_deg, pitch_deg):
    # the card turns counter-clockwise by the bank and slides down by PITCH_SCALE_PER_RAD per
    # radian nose up: the bar's height at face x is x tan(roll) - k pitch / cos(roll)
    img, ax = _render(roll_deg, pitch_deg)
    roll, pitch = math.radians(roll_deg), math.radians(pitch_deg)
    k = faces.PITCH_SCALE_PER_RAD
    px_per_unit = SIZE_PX / 2.4
    for x in (-0.7, 0.7):  # clear of the miniature aircraft and the ladder
        expected_y = x * math.tan(roll) - k * pitch / math.cos(roll)
        row_expected, col = _pixel(ax, x, expected_y)
        column = img[:, col]
        sky, ground = (
            np.flatnonzero(_is(column, faces.SKY_RGB)),
            np.flatnonzero(_is(column, faces.GROUND_RGB)),
        )
        assert sky.size and ground.size and sky.max() < ground.min(), (roll_deg, pitch_deg, x)
        found = (sky.max() + ground.min()) / 2  # the middle of the white bar between them
        assert abs(found - row_expected) <= 2.0, (roll_deg, pitch_deg, x, found, row_expected)
        # the bar is white and about 2 x 0.015 face radii thick
        assert 0.02 * px_per_unit <= ground.min() - sky.max() - 1 <= 0.05 * px_per_unit + 3
    # the bank pointer rides the card's rim at 90 deg + roll (left of the top index in a right bank)
    a = math.pi / 2 + roll
    r, c = _pixel(ax, 0.9 * math.cos(a), 0.9 * math.sin(a))
    assert _is(img[r, c], (255, 255, 255)), img[r, c]


def test_a_25_deg_bank_and_level_flight_differ_at_a_known_pixel():
    level, ax = _render(0, 0)
    banked, _ = _render(25, 0)
    r, c = _pixel(ax, 0.6, 0.15)  # sky when level; under the bar (0.6 tan 25 deg = 0.28) when banked
    assert _is(level[r, c], faces.SKY_RGB) and _is(banked[r, c], faces.GROUND_RGB)
    r, c = _pixel(ax, -0.6, -0.15)  # and the other way on the left
    assert _is(level[r, c], faces.GROUND_RGB) and _is(banked[r, c], faces.SKY_RGB)
    # the case and the miniature aircraft do not move
    for x, y in ((0.0, 0.0), (0.4, 0.0), (1.15, 0.0)):
        r, c = _pixel(ax, x, y)
        assert np.array_equal(level[r, c], banked[r, c]), (x, y)


def test_the_instants_are_the_logs_own(turn_log, tmp_path):
    res = pictures.frames(str(turn_log), "1s,90deg,180deg,rollout,30", str(tmp_path / "f"))
    s = metrics.series(read_log(turn_log, topics=metrics.ANALYSIS_TOPICS))
    one, d90, d180, out, t30 = res.readings
    assert abs(one.tau_s - 1.0) <= s.dt_s / 2 and abs(t30.t_s - 30.0) <= s.dt_s / 2
    for r, deg in ((d90, 90.0), (d180, 180.0)):  # the first step at that much turn
        k = int(np.searchsorted(s.t_s, r.t_s))
        assert (
            math.degrees(abs(s.heading_change_rad[k])) >= deg > math.degrees(abs(s.heading_change_rad[k - 1]))
        )
    assert out.t_s == s.t_s[metrics.rollout_index(s)] and math.degrees(abs(out.true_roll_rad)) <= 5.0
    assert 20 < math.degrees(d90.true_roll_rad) < 30 and d90.indicated_roll_rad != d90.true_roll_rad
    assert [p.name for p in res.files] == [
        f"turn_{n}.png" for n in ("1s", "90deg", "180deg", "rollout", "t30s")
    ]


def test_frames_writes_pngs_that_decode(turn_log, tmp_path):
    import matplotlib.image as mpimg

    out = tmp_path / "frames"
    p = cli("frames", str(turn_log), "--at", "1s,90deg,180deg,rollout", "--out", str(out))
    assert p.returncode == 0, p.stderr
    names = ["turn_1s.png", "turn_90deg.png", "turn_180deg.png", "turn_rollout.png"]
    assert sorted(f.name for f in out.iterdir()) == sorted(names)  # and no hidden temporary file
    assert len(p.stdout.splitlines()) == 4 and "turn_90deg.png: t = " in p.stdout
    imgs = [mpimg.imread(out / n) for n in names]
    assert all(im.shape[:2] == (360, 640) for im in imgs)
    assert not np.array_equal(imgs[0], imgs[3])  # banked at 1 s, level again at the roll-out
    # a second run is refused, and replaces the frames with --force
    again = cli("frames", str(turn_log), "--at", "1s", "--out", str(out))
    assert again.returncode == 2 and len(again.stderr.strip().splitlines()) == 1 and "--force" in again.stderr
    assert cli("frames", str(turn_log), "--at", "1s", "--out", str(out), "--force").returncode == 0


def test_animate_writes_a_gif_of_the_expected_frames(turn_log, tmp_path):
    from PIL import Image, ImageSequence

    gif = tmp_path / "roll_in.gif"
    # 4 to 6 s of log (the roll-in at 5 s) at half speed, 5 fps: a frame every 0.1 s of log
    p = cli(
        "animate",
        str(turn_log),
        "--out",
        str(gif),
        "--start-s",
        "4",
        "--end-s",
        "6",
        "--fps",
        "5",
        "--speed",
        "0.5",
    )
    assert p.returncode == 0, p.stderr
    assert "21 frames at 5 fps" in p.stdout and "animate" in p.stderr  # the tqdm bar
    assert sorted(f.name for f in tmp_path.iterdir()) == ["roll_in.gif"]
    with Image.open(gif) as im:
        frames = [f.convert("RGB") for f in ImageSequence.Iterator(im)]
        assert im.size == (640, 360) and im.info["duration"] == 200
    assert len(frames) == 21
    assert not np.array_equal(np.asarray(frames[0]), np.asarray(frames[-1]))  # level, then banked


def test_the_animation_plan_plays_at_the_speed_asked(turn_log):
    track = pictures.face_track(turn_log)
    plan = pictures.animation_plan(track, fps=10, speed=4.0, start_s=10.0, end_s=20.0)
    assert len(plan.indices) == 26 and plan.playback_s == pytest.approx(10.0 / 4.0 + 1 / 10)
    assert np.allclose(np.diff(plan.t_s), 0.4) and np.allclose(
        track.series.t_s[plan.indices], plan.t_s, atol=0.005
    )
    with pytest.raises(UserInputError, match="more than the limit of 100"):
        pictures.animation_plan(track, fps=10, max_frames=100)


@pytest.mark.parametrize(
    "case",
    [
        "missing log",
        "bad --at",
        "180deg never reached",
        "no roll-out",
        "1s after the end",
        "unknown suffix",
        "mp4 without ffmpeg",
        "start after the log",
        "existing gif",
    ],
)
def test_bad_input_is_one_line_and_leaves_nothing(case, ramp_log, tmp_path, capsys):
    if case == "mp4 without ffmpeg" and shutil.which("ffmpeg"):
        pytest.skip("ffmpeg is on PATH: an .mp4 would be written")
    short = tmp_path / "short.mcap"
    shutil.copy(ramp_log, short)
    (tmp_path / "old.gif").write_bytes(b"GIF89a keep me")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    argv, expected = {
        "missing log": (["frames", "nope.mcap", "--out", "d"], "nope.mcap"),
        "bad --at": (["frames", "short.mcap", "--at", "1s,soon", "--out", "d"], "'soon'"),
        "180deg never reached": (["frames", "short.mcap", "--at", "1s,180deg", "--out", "d"], "180deg"),
        "no roll-out": (["frames", "short.mcap", "--at", "rollout", "--out", "d"], "no roll-out"),
        "1s after the end": (["frames", "short.mcap", "--at", "9s", "--out", "d"], "t = 11 s"),
        "unknown suffix": (["animate", "short.mcap", "--out", "a.avi"], "'.avi'"),
        "mp4 without ffmpeg": (["animate", "short.mcap", "--out", "a.mp4"], "ffmpeg"),
        "start after the log": (["animate", "short.mcap", "--out", "a.gif", "--start-s", "7"], "--start-s 7"),
        "existing gif": (["animate", "short.mcap", "--out", "old.gif"], "--force"),
    }[case]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"horizon {argv[0]}: ") and expected in err, err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_an_interrupted_animation_leaves_no_file(turn_log, tmp_path, monkeypatch):
    frames_done = []

    def interrupt_at_the_third_frame() -> None:
        frames_done.append(1)
        if len(frames_done) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(interrupts, "check", interrupt_at_the_third_frame)
    with pytest.raises(KeyboardInterrupt):
        pictures.animate(str(turn_log), str(tmp_path / "cut.gif"), start_s=4, end_s=6, progress=False)
    assert list(tmp_path.iterdir()) == []
