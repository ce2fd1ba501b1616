"""The figures: a left turn drawn mirrored, the flight and its ramps alike; the line
at 1 s; c with its unit; the two ramps told apart; legends out of the data; degrees throughout; the
indicated and true attitude; every flight's first two seconds with the paper's linear ramp. The
facts are read from the figures the drawing functions return (their Line2D data and the legends'
places from the renderer) and from the PNG files written."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from helpers import SCRIPTS
from matplotlib.text import Text
from PIL import Image

import horizon_plugin
from horizon_plugin import log as hlog
from horizon_plugin.analysis import compare
from horizon_plugin.analysis.compare import Comparison, SensitivityRow, SummaryRow
from horizon_plugin.analysis.metrics import ANALYSIS_TOPICS, series
from horizon_plugin.figures import plots
from horizon_plugin.figures.style import C_UNIT, ONE_SECOND_GID, pyplot

#: The comparison's panels whose sign a mirror image changes.
LATERAL_PANELS = (
    "turn rate, deg/s",
    "bank, deg",
    "sideslip, deg",
    "gyro tilt x (lateral), deg",
    "roll error (ind. - true), deg",
)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    pyplot().close("all")


@pytest.fixture(scope="module")
def left(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, compare.Pair]:
    """The left-turn scenario flown for 20 s (15 s of turn), logged, read back and compared."""
    path = tmp_path_factory.mktemp("left") / "turn_entry_25deg_1s_left.mcap"
    horizon_plugin.run_script(SCRIPTS / "turn_entry_25deg_1s_left.xml", path, duration_s=20.0)
    s = series(hlog.read_log(path, topics=ANALYSIS_TOPICS))
    return path, compare.compare_series([s], sources=[str(path)]).pairs[0]


def _axes(fig) -> dict[str, object]:
    return {ax.get_title(): ax for ax in fig.axes}


def _runs(ax) -> list:
    """The flight's and the ramps' lines of a panel (not the 1 s line, not the paper's points)."""
    return [ln for ln in ax.lines if ln.get_label().startswith(("JSBSim", "linear ramp"))]


def test_a_left_turn_is_drawn_mirrored_the_flight_and_its_ramps_alike(left):
    _, pair = left
    s = pair.real
    assert s.roll_rad[-1] < math.radians(-20) and pair.left  # the flight really turned left
    assert "left" not in s.run  # a JSBSim run has no such flag: the data decide
    for window in ((-0.2, 2.0), None):
        fig = plots.draw_comparison(pair, window)
        assert "mirrored" in fig.get_suptitle()
        axes = _axes(fig)
        for title in LATERAL_PANELS:
            lines = _runs(axes[title])
            assert len(lines) == 3, title  # the flight and both ramps
            if title != "sideslip, deg":  # the ramps fly no sideslip
                ends = [float(np.asarray(ln.get_ydata())[-1]) for ln in lines]
                signs = {math.copysign(1.0, e) for e in ends}
                assert len(signs) == 1, (title, ends)  # all on the same side
        bank = _runs(axes["bank, deg"])
        for ln in bank:
            assert np.asarray(ln.get_ydata())[-1] > 20.0, ln.get_label()  # positive after mirroring
        x, y = np.asarray(bank[0].get_xdata()), np.asarray(bank[0].get_ydata())
        assert np.all(y[x > 1.0] > 20.0)  # the flight banks within 1 s
        # the plotted JSBSim bank is the logged bank, sign-changed
        x = np.asarray(bank[0].get_xdata())
        logged = np.interp(x, s.tau_s, s.roll_rad)
        np.testing.assert_allclose(bank[0].get_ydata(), -np.degrees(logged), atol=1e-9)
    # decided once: mirroring the mirrored pair changes nothing
    right = pair.as_right_turn()
    assert not right.left and right.as_right_turn() is right
    assert np.array_equal(right.real.roll_rad, -s.roll_rad)
    assert np.array_equal(right.real.tilt_y_rad, s.tilt_y_rad)  # the fore-aft tilt keeps its sign


def test_every_time_plot_marks_one_second_after_the_roll_in(left):
    _, pair = left
    figs = [
        plots.draw_comparison(pair, (-0.2, 2.0)),
        plots.draw_comparison(pair, None),
        plots.draw_attitude(pair),
        plots.draw_first_seconds([pair]),
    ]
    for fig in figs:
        for ax in fig.axes:
            marks = [ln for ln in ax.lines if ln.get_gid() == ONE_SECOND_GID]
            assert len(marks) == 1, (fig.get_suptitle(), ax.get_title())
            assert list(marks[0].get_xdata()) == [1.0, 1.0]
    # the tilt plane marks the flight's point at 1 s
    fig = plots.draw_steady_turn(pair)
    (mark,) = [ln for ln in fig.axes[0].lines if ln.get_gid() == ONE_SECOND_GID]
    s = pair.as_right_turn().real
    k = int(np.argmin(np.abs(s.tau_s - 1.0)))
    assert mark.get_xdata()[0] == pytest.approx(math.degrees(s.tilt_x_rad[k]), abs=1e-3)


def test_c_has_its_unit_and_the_two_ramps_can_be_told_apart(left):
    _, pair = left
    for window, n_c in (((-0.2, 2.0), 3), (None, 2)):  # both ramps, and the paper's table in the window
        fig = plots.draw_comparison(pair, window)
        texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
        with_c = [t for t in texts if "c = " in t]
        assert len(with_c) == n_c and all(C_UNIT in t for t in with_c), with_c
    summary = plots.draw_summary(_summary_rows())
    assert any(f"c = 0.04 {C_UNIT}" in t.get_text() for t in summary.legends[0].get_texts())
    ramps = [ln for ln in _runs(_axes(fig)["tilt E, deg"]) if ln.get_label().startswith("linear ramp")]
    assert len(ramps) == 2
    styles = {(ln.get_linestyle(), ln.get_marker(), ln.get_color()) for ln in ramps}
    assert len(styles) == 2 and {ln.get_marker() for ln in ramps} != {"None"}
    assert any("least squares" in ln.get_label() for ln in ramps)
    assert any("bank at 1 s" in ln.get_label() for ln in ramps)


def test_drawing_the_whole_flight_in_the_first_seconds_figure_equals_a_new_one(left):
    # scenario_figures draws the whole flight into the first 2 s figure's axes (a fraction of the
    # cost of a new figure): the same lines as a figure of its own, none left over
    _, pair = left
    reused = plots.draw_comparison(pair, None, plots.draw_comparison(pair, (-0.2, 2.0)))
    new = plots.draw_comparison(pair, None)
    for a, b in zip(reused.axes, new.axes):
        assert a.get_title() == b.get_title()
        assert len(a.lines) == len(b.lines)
        for la, lb in zip(a.lines, b.lines):
            assert la.get_label() == lb.get_label()
            np.testing.assert_array_equal(la.get_ydata(), lb.get_ydata())
        assert a.get_xlim() == pytest.approx(b.get_xlim())
        assert a.get_ylim() == pytest.approx(b.get_ylim())
    assert len(reused.legends) == 1


def _summary_rows(n: int = 7) -> list[SummaryRow]:
    # the last bars the tallest: where the legend used to sit
    return [
        SummaryRow(
            f"turn_entry_25deg_1s_{i}",
            25.0,
            24.0,
            0.9,
            0.6,
            3.2e-3 + 1e-4 * i,
            3.9e-3 + 7e-5 * i,
            -0.16,
            0.03,
            math.radians(8.0 + 0.5 * i),
            math.radians(9.0),
            "holds",
        )
        for i in range(n)
    ]


def _sensitivity_rows() -> list[SensitivityRow]:
    sets = ("30 deg in 1 min, alpha 3", "30 deg in 2 min, alpha 3 (paper)", "30 deg in 4 min, alpha 3")
    return [
        SensitivityRow(
            f"s{i}", ps, 1 / 12, 3.0, 1e-3 * (j + 1) * (1 + 0.05 * i), math.nan, 0.1 * (j + 1), 1, 1
        )
        for i in range(7)
        for j, ps in enumerate(sets)
    ]


def _figures(pair) -> dict[str, object]:
    from horizon_plugin.paper.tables import reproduce
    from horizon_plugin.report.markdown import summary_rows

    rows = summary_rows(Comparison([pair], [], []))
    return {
        "first2s": plots.draw_comparison(pair, (-0.2, 2.0)),
        "whole": plots.draw_comparison(pair, None),
        "attitude": plots.draw_attitude(pair),
        "xy": plots.draw_steady_turn(pair),
        "first2s_all": plots.draw_first_seconds([pair]),
        "summary": plots.draw_summary(_summary_rows()),
        "summary_of_the_flight": plots.draw_summary(rows),
        "sensitivity": plots.draw_sensitivity(_sensitivity_rows()),
        "paper": plots.draw_paper(reproduce()),
    }


def test_legends_stay_out_of_the_data_and_the_titles_in_the_figure(left):
    _, pair = left
    for name, fig in _figures(pair).items():
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]
        assert legends, name
        titles = [ax.title for ax in fig.axes if ax.get_title()]
        titles += [t for t in fig.findobj(Text) if t.get_text() and t.get_text() == fig.get_suptitle()]
        for leg in legends:
            box = leg.get_window_extent(r)
            for ax in fig.axes:
                assert not box.overlaps(ax.get_window_extent(r)), (name, ax.get_title())
            for t in titles:
                assert not box.overlaps(t.get_window_extent(r)), (name, t.get_text())
            assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 + 1, (name, "legend cut off")
        for t in titles:  # and no title runs off the figure
            box = t.get_window_extent(r)
            assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 + 1, (name, t.get_text())


def test_one_angle_unit_degrees_said_on_the_axes(left):
    _, pair = left
    for name, fig in _figures(pair).items():
        if name == "paper":  # the paper's reproduction keeps the paper's mrad and urad
            continue
        labels = [f"{ax.get_title()} | {ax.get_ylabel()}" for ax in fig.axes]
        assert not any("mrad" in lab for lab in labels), (name, labels)
        assert all("deg" in lab for lab in labels), (name, labels)


def test_the_attitude_figure_shows_the_indicated_and_the_true_bank_and_pitch(left):
    path, pair = left
    hor = hlog.read_log(path, topics=ANALYSIS_TOPICS).topic("/horizon")
    fdm = hlog.read_log(path, topics=ANALYSIS_TOPICS).topic("/fdm")
    fig = plots.draw_attitude(pair)
    a_bank, a_pitch = fig.axes
    assert a_bank.get_title().startswith("bank") and a_pitch.get_title().startswith("pitch")
    for ax, logged_true, logged_shown, sign in (
        (a_bank, fdm["roll_rad"], hor["indicated_roll_rad"], -1.0),  # a left turn: mirrored
        (a_pitch, fdm["pitch_rad"], hor["indicated_pitch_rad"], 1.0),
    ):
        (true,) = [ln for ln in ax.lines if ln.get_label().startswith("true")]
        (shown,) = [ln for ln in ax.lines if ln.get_label().startswith("indicated")]
        assert len(true.get_ydata()) == len(logged_true)  # 2,400 steps: drawn whole
        np.testing.assert_allclose(true.get_ydata(), sign * np.degrees(logged_true), atol=1e-12)
        np.testing.assert_allclose(shown.get_ydata(), sign * np.degrees(logged_shown), atol=1e-9)
    # the horizon under-reads the bank in the turn, and shows a climb
    (true,) = [ln for ln in a_bank.lines if ln.get_label().startswith("true")]
    (shown,) = [ln for ln in a_bank.lines if ln.get_label().startswith("indicated")]
    assert np.asarray(shown.get_ydata())[-1] < np.asarray(true.get_ydata())[-1] - 1.0


def test_the_first_seconds_of_every_flight_beside_the_paper_linear_ramp(left):
    from horizon_plugin.paper.tables import reproduce_case

    _, pair = left
    other = dataclasses.replace(pair, real=dataclasses.replace(pair.real, name="another_flight"))
    fig = plots.draw_first_seconds([pair, other])
    (ax,) = fig.axes
    assert ax.get_xlim() == (0.0, 2.0)
    flights = [ln for ln in ax.lines if ln.get_label().startswith(("25deg", "another"))]
    assert len(flights) == 2
    x, y = np.asarray(flights[0].get_xdata()), np.asarray(flights[0].get_ydata())
    assert x.min() >= 0.0 and x.max() <= 2.0
    s = pair.real
    np.testing.assert_allclose(y, np.degrees(np.interp(x, s.tau_s, s.tilt_rad)), atol=1e-12)
    # the paper's ramp c = 0.05, case b: its E at 1 s is the reproduction's (the ramp is held at
    # 25 deg only from 1.1 s on)
    (paper,) = [ln for ln in ax.lines if ln.get_label().startswith("the paper's ramp, c = 0.05")]
    px, py = np.asarray(paper.get_xdata()), np.asarray(paper.get_ydata())
    e1 = float(np.interp(1.0, px, py))
    assert e1 == pytest.approx(math.degrees(reproduce_case(0.05, "b").E_1s_rad), rel=1e-6)
    assert any(ln.get_label() == "the paper's Table 4 (published)" for ln in ax.lines)


def test_the_figures_are_written_and_decode(left, tmp_path):
    path, pair = left
    files = [Path(f) for f in plots.scenario_figures(pair, tmp_path)]
    assert {f.name for f in files} == {
        f"turn_entry_25deg_1s_left_{k}.png" for k in ("first2s", "whole", "attitude", "xy")
    }
    # compare's list of its outputs (refused when they exist) names every figure it writes
    assert set(files) <= set(compare.output_files(tmp_path, [path]))
    files.append(plots.first_seconds_figure([pair], tmp_path / "first2s_all.png"))
    files.append(plots.summary_figure(_summary_rows(), tmp_path / "summary.png"))
    files.append(plots.sensitivity_figure(_sensitivity_rows(), tmp_path / "sensitivity.png"))
    sizes = {
        "first2s": (1200, 840),
        "whole": (1200, 840),
        "attitude": (880, 600),
        "xy": (900, 540),
        "first2s_all": (1125, 585),
        "summary": (1400, 560),
        "sensitivity": (1400, 560),
    }
    for f in files:
        with Image.open(f) as im:
            im.load()  # decodes the whole image
            kind = next(k for k in sizes if f.stem.endswith(k))
            assert im.size == sizes[kind], f.name
            lo, hi = im.convert("L").getextrema()
            assert hi - lo > 100, f.name  # not blank
