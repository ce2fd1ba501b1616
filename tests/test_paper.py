"""The founding paper reproduced (Sasaki, Iwana & Miyasaka; PAPER_NOTES.md).

Every expected value names its source: a row of the paper's Tables 2-4, its
published E at 1 s, or an equation. Tolerances are justified where they are set.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from horizon_plugin.paper import model as paper
from horizon_plugin.paper import tables as paper_tables


@pytest.fixture(scope="module")
def rep() -> paper_tables.PaperReproduction:
    return paper_tables.reproduce()


def _case(rep: paper_tables.PaperReproduction, c: float, case: str) -> paper_tables.CaseReproduction:
    return next(k for k in rep.cases if k.c_rad_s2 == c and k.case == case)


@pytest.mark.parametrize(
    ("c", "case", "published"),
    [(0.04, "a", 4.022e-3), (0.05, "a", 4.111e-3), (0.05, "b", 4.069e-3)],
)
def test_error_at_one_second_within_one_percent(rep, c, case, published):
    # Source: the paper's E after 1 s for each case (text after Tables 2, 3, 4).
    # Tolerance 1 %: PAPER_NOTES.md misprint 7 - the paper's regime-I offsets carry into E
    # by up to 1 %; a faithful integration is within 1 % of every published value.
    got = _case(rep, c, case).E_1s_rad
    assert got == pytest.approx(published, rel=0.01), f"model {got:.5e} vs paper {published:.5e}"


def test_error_at_one_second_faithful_values(rep):
    # Source: PAPER_NOTES.md, "a faithful integration ... gives E(1 s) ~ 4.03e-3 rad (c = 0.04)
    # and ~ 4.09e-3 rad (c = 0.05, both cases)": printed to 3 digits, so +-0.5e-5.
    assert _case(rep, 0.04, "a").E_1s_rad == pytest.approx(4.03e-3, abs=0.5e-5)
    assert _case(rep, 0.04, "b").E_1s_rad == pytest.approx(4.03e-3, abs=0.5e-5)
    assert _case(rep, 0.05, "a").E_1s_rad == pytest.approx(4.09e-3, abs=0.5e-5)
    assert _case(rep, 0.05, "b").E_1s_rad == pytest.approx(4.09e-3, abs=0.5e-5)


def test_table2_rows_from_0_1_s_within_half_percent(rep):
    # Source: Table 2 (c = 0.04, case a). Tolerance 0.5 %: x is printed to 3-4 digits and
    # PAPER_NOTES.md (note 6) finds the rows from 0.1 s on within 0.3 % of a faithful
    # integration; y is printed to 3-4 digits too. The 0.05 s row (two digits) is excluded.
    c = _case(rep, 0.04, "a")
    bad = [
        (r.t_s, r.x_rad, r.paper_x_rad, r.y_rad, r.paper_y_rad)
        for r in c.rows
        if r.t_s >= 0.1 and (abs(r.rel_diff_x) > 0.005 or abs(r.rel_diff_y) > 0.005)
    ]
    assert not bad, f"rows outside 0.5 % (t, x model, x paper, y model, y paper): {bad}"


def test_table2_first_row_is_the_two_digit_one(rep):
    # Source: Table 2, 0.05 s row, x = 0.000036 (two digits): PAPER_NOTES.md note 6 says 2 % high,
    # y 5 % high (the model's 3.54e-5 would round to 0.000035). Bounds: 1-3 % and 3-7 %.
    r = next(r for r in _case(rep, 0.04, "a").rows if r.t_s == 0.05)
    assert 0.01 < r.rel_diff_x < 0.03 and 0.03 < r.rel_diff_y < 0.07
    assert r.note and "inconsistency 6" in r.note


@pytest.mark.parametrize(("c", "case", "table"), [(0.05, "a", 3), (0.05, "b", 4)])
def test_tables_3_and_4_against_the_paper_at_justified_tolerances(rep, c, case, table):
    # Source: Tables 3 and 4. PAPER_NOTES.md note 7: their regime-I rows are 5-15 % off the
    # paper's own series and the offsets carry into later rows. So: every x within 16 %
    # (the largest regime-I offset, Table 4 at 0.04 s), regime-IV x within 4 % (the carried
    # offset, ~2.4e-5 rad, over x >= 5.8e-4), the 1 s row within 1.1 % (E), and every row
    # outside the strict tolerance carries an explanation.
    k = _case(rep, c, case)
    assert k.table == table
    for r in k.rows:
        if r.t_s == 0:
            continue
        assert abs(r.rel_diff_x) <= 0.16, (r.t_s, r.x_rad, r.paper_x_rad)
        if r.regime == "IV" and r.t_s >= 0.2:
            assert abs(r.rel_diff_x) <= 0.04, (r.t_s, r.x_rad, r.paper_x_rad)
        if r.t_s == 1.0:
            assert abs(r.rel_diff_x) <= 0.011, (r.t_s, r.x_rad, r.paper_x_rad)
        if not r.within_tolerance:
            assert r.note, f"unexplained difference at t = {r.t_s}: {r}"


def test_misprint_y_table4(rep):
    # Source: Table 4, 0.04 s, y printed 5.66e-19 (misprint 7 of PAPER_NOTES.md): the model gives
    # 5.66e-10 to the printed three digits.
    r = next(r for r in _case(rep, 0.05, "b").rows if r.t_s == 0.04)
    assert r.y_rad == pytest.approx(5.66e-10, abs=0.005e-10)
    assert "5.66e-19" in (r.note or "")


def test_regime_switch_times(rep):
    # Source: PAPER_NOTES.md note 6: with alpha = 3 deg, theta - x reaches alpha near 0.155 s
    # (c = 0.04); Table 3 switches at 0.124 s, Table 4 at 0.125 s (c = 0.05). Tolerance:
    # the notes' 3 printed digits for 0.155; 2 ms for the tables' own switch times.
    assert _case(rep, 0.04, "a").regime_switch_s == pytest.approx(0.155, abs=0.0005)
    assert _case(rep, 0.05, "a").regime_switch_s == pytest.approx(0.124, abs=0.002)
    assert _case(rep, 0.05, "b").regime_switch_s == pytest.approx(0.125, abs=0.002)
    for k in rep.cases:
        assert [s.regime for s in k.solution.segments] == ["I", "IV"]


def test_tight_solution_is_converged():
    # The model's own tight solution: halving the tolerance by 1000x moves x(1 s) by < 1e-12 rad.
    m = paper.linear_ramp_model(0.05, "a")
    a = paper.solve(m, 1.0, rtol=1e-9, atol=1e-13)(1.0)
    b = paper.solve(m, 1.0, rtol=1e-12, atol=1e-16)(1.0)
    assert np.max(np.abs(a - b)) < 1e-12


def test_regime_switch_is_located_exactly():
    # At the located switch theta - x = alpha to the integrator's precision (an event, not a step).
    m = paper.linear_ramp_model(0.04, "a")
    sol = paper.solve(m, 0.5)
    ts = sol.switch_times_s[0]
    x, _ = sol(ts)
    assert m.bank_rad(ts) - x == pytest.approx(paper.ALPHA_PAPER_RAD, abs=1e-12)


@pytest.mark.parametrize(("c", "case"), paper.CASES)
def test_series_agree_with_integration_in_regime_i(c, case):
    # Source: eqs. (10)/(11), truncated at t^4 (x) and t^4 (y, with misprint 3 corrected).
    # Tolerance: the first neglected terms are O(eps^3 t^3) and O(beta^2 t^2) relative: at
    # t <= 0.12 s that is < 2e-4 for x and < 1 % for y (measured 0.5 %).
    m = paper.linear_ramp_model(c, case)
    sol = paper.solve(m, 0.2)
    t = np.linspace(0.01, 0.12, 12)
    xs, ys = paper.series_regime_i(t, c, case)
    xy = sol(t)
    assert all(sol.regime_at(ti) == "I" for ti in t)
    np.testing.assert_allclose(xs, xy[0], rtol=2e-4)
    np.testing.assert_allclose(ys, xy[1], rtol=1e-2)


def test_series_y_misprint_3_matters():
    # Misprint 3: the printed y = e^-et eps beta t^4/8 lacks the factor c; the tables fit c*...
    t = 0.1
    _, y = paper.series_regime_i(t, 0.04, "a")
    beta = paper.V_PAPER_M_S * 0.04 / paper.G_PAPER_M_S2
    printed = math.exp(-t / 12) * (1 / 12) * beta * t**4 / 8
    assert float(y) == pytest.approx(0.04 * printed, rel=1e-12)
    # Table 2 at 0.1 s: y = 1.412e-8; the corrected series is within 1 % of it, the printed one 25x off.
    assert float(y) == pytest.approx(1.412e-8, rel=0.01)


def test_c_values_eqs_4_and_6():
    # Source: the paper's "c no kettei": 25 deg in 1 s gives c = 0.0522 (a) and 0.0548 (b),
    # printed to 3 significant digits (+-0.00005). 20 deg: misprint 5, eq. (4) 0.0415, eq. (6) 0.0428.
    assert paper.c_for_bank(25, 1, "a") == pytest.approx(0.0522, abs=5e-5)
    assert paper.c_for_bank(25, 1, "b") == pytest.approx(0.0548, abs=5e-5)
    assert paper.c_for_bank(20, 1, "a") == pytest.approx(0.0415, abs=5e-5)
    assert paper.c_for_bank(20, 1, "b") == pytest.approx(0.0428, abs=5e-5)


@pytest.mark.parametrize("case", ["a", "b"])
def test_bank_formula_inverts_c(case):
    # eqs. (4)/(5) and (6) are inverses: the bank reached at t = 1 s with c_for_bank is the bank.
    for bank in (5.0, 20.0, 25.0, 45.0):
        c = paper.c_for_bank(bank, 1.0, case)
        assert math.degrees(paper.bank_rad(1.0, c, case)) == pytest.approx(bank, abs=1e-10)


def test_case_a_speed_rises():
    # eq. (2): V1 = V / sqrt(cos theta); at 25 deg, 300 km/h -> 315.1 km/h.
    assert paper.speed_m_s(math.radians(25), "a") * 3.6 == pytest.approx(
        300 / math.sqrt(math.cos(math.radians(25)))
    )
    assert paper.speed_m_s(math.radians(25), "b") == paper.V_PAPER_M_S


def test_arc_format():
    # The paper prints E as arc minutes and seconds: 4.022e-3 rad = 13'50" (misprint 4 prints 13.50").
    assert paper_tables.arc(4.022e-3) == "13'50\""
    assert paper_tables.arc(4.111e-3) == "14'08\""
    assert paper_tables.arc(4.069e-3) == "13'59\""


def test_all_published_rows_present(rep):
    # Every row of paper_tables.csv appears in the reproduction (Table 2 twice: cases a and b).
    n = len(paper_tables.paper_rows())
    assert sum(len(k.rows) for k in rep.cases if k.case == "a" or k.c_rad_s2 == 0.05) == n
