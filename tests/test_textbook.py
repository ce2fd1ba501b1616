"""The texts' turn-error pattern against the model, on the JSBSim 360 deg turn.

Sources: the statements quoted in :data:`horizon_plugin.analysis.textbook.CLAIMS` (flying manuals' account
of the air-driven horizon: a climb and an under-read bank after 90 deg, the bank right and the
largest climb after 180 deg, an over-read bank after 270 deg, the errors nearly cancelling after
360 deg, tilts of the order of 2 deg at 5-8 deg a minute of erection); the issue's figures for the
paper's instrument on this turn (bank -6.4 deg after 180 deg, -3.7 deg after 270 deg, -2.8 deg of
bank and +3.6 deg of pitch at the roll-out), to the 0.05 deg they are quoted to.
"""

from __future__ import annotations

import pytest
from helpers import SCRIPTS

from horizon_plugin import run_script
from horizon_plugin.analysis import metrics
from horizon_plugin.analysis.textbook import TEXTBOOK_SETS, textbook_markdown, textbook_pattern


@pytest.fixture(scope="module")
def rows():
    r = run_script(SCRIPTS / "turn_360_25deg.xml", keep_all=True)
    c = r.collector
    base = metrics.series_from_steps("turn_360_25deg", "jsbsim", c.fdm, c.out, 5.0, r.run["dt_s"], r.run)
    return {(x.instrument, x.mark): x for x in textbook_pattern(base, c.fdm)}


def test_lateral_erection_alone_gives_the_texts_pattern(rows):
    for name, p in TEXTBOOK_SETS.items():
        if p.fore_aft_erection:
            continue
        for mark in ("90", "180", "270", "360"):
            assert rows[name, mark].agrees, (name, mark, rows[name, mark].reason)


def test_the_papers_instrument_differs_after_180_deg_as_the_issue_measured(rows):
    paper = next(n for n, p in TEXTBOOK_SETS.items() if p.fore_aft_erection and p.eps_per_s == 1 / 12)
    assert rows[paper, "90"].agrees
    for mark in ("180", "270", "360"):
        assert not rows[paper, mark].agrees
        assert "fore-aft vanes" in rows[paper, mark].reason
    assert rows[paper, "180"].roll_error_deg == pytest.approx(-6.4, abs=0.05)
    assert rows[paper, "270"].roll_error_deg == pytest.approx(-3.7, abs=0.05)
    assert rows[paper, "360"].roll_error_deg == pytest.approx(-2.8, abs=0.05)
    assert rows[paper, "360"].pitch_error_deg == pytest.approx(3.6, abs=0.06)
    # the paper's 15 deg/min gives about four times the texts' "order of 2 deg"; their 5 deg/min agrees
    assert not rows[paper, "size"].agrees and rows[paper, "size"].max_tilt_deg > 8.0
    five = next(n for n in TEXTBOOK_SETS if n.startswith("5 deg/min, fore-aft"))
    assert rows[five, "size"].agrees


def test_the_table_lists_every_row(rows):
    text = textbook_markdown(list(rows.values()))
    assert text.count("| agrees |") + text.count("| differs |") == len(rows) == 6 * 5
