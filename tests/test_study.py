"""Matching, comparing and the study."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import STUDY_ENTRY as ENTRY
from helpers import cli

from horizon_plugin import log as hlog
from horizon_plugin.analysis import compare, matching, metrics
from horizon_plugin.analysis.runs import log_ramp
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
from horizon_plugin.loop.runner import Collector, drive, instrument_step, sample_blocks
from horizon_plugin.paper import ramp
from horizon_plugin.report import markdown as report
from horizon_plugin.report.markdown import summary_text


@pytest.fixture(scope="module")
def ramp_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("ramp")
    path = d / "ramp.mcap"
    log_ramp(ramp.RampSpec(0.045, "b", 25.0, duration_s=30.0, lead_in_s=3.0), HorizonParams(), path)
    return path


def test_matched_c_recovers_the_ramps_own_c(ramp_log):
    # A ramp's own turn rate is exactly c t over the roll-in: the least-squares c recovers it
    # (to 1e-4, the sampling of the roll-in's end), and so does the bank-at-1-s c (eq. 6 inverted).
    s = metrics.series(hlog.read_log(ramp_log))
    m = matching.match(s)
    assert m.c_lsq_rad_s2 == pytest.approx(0.045, rel=1e-4)
    assert m.c_bank_1s_rad_s2 == pytest.approx(0.045, rel=1e-9)
    assert m.spec.case == "b" and m.spec.bank_deg == pytest.approx(25.0, abs=1e-9)
    assert m.spec.v_m_s == pytest.approx(300 / 3.6)


def test_comparing_a_ramp_with_itself_shows_zero_differences(ramp_log, tmp_path):
    cmp = compare.compare([ramp_log, ramp_log])
    assert len(cmp.pairs) == 1
    for v in cmp.pairs[0].diffs["given"].values():
        if math.isfinite(v["abs"]):
            assert v["abs"] == 0.0


def test_steady_turn_analysis_of_a_long_ramp(tmp_path):
    # A 10-minute ramp turn at 25 deg: the regime-III orbit is centred on the paper's fixed point
    # x = y = eps alpha / Omega (4.56 deg, PAPER_NOTES.md), to 3 % (exact vs small-angle geometry).
    path = tmp_path / "long.mcap"
    log_ramp(ramp.RampSpec(0.05, "b", 25.0, duration_s=600.0, dt_s=1 / 60), HorizonParams(), path)
    s = metrics.series(hlog.read_log(path, topics=metrics.ANALYSIS_TOPICS))
    st = compare.steady_turn(s)
    assert st is not None
    assert math.degrees(st.fixed_point_saturated_rad) == pytest.approx(4.56, abs=0.02)
    assert st.orbit_centre_x_rad == pytest.approx(st.fixed_point_saturated_rad, rel=0.03)
    assert st.orbit_centre_y_rad == pytest.approx(st.fixed_point_saturated_rad, rel=0.03)
    assert st.period_s == pytest.approx(2 * math.pi / st.turn_rate_rad_s)


def test_long_steady_turn_settles_on_the_limit_cycle():
    # The acceptance: a 1500 s steady 25 deg turn at 300 km/h; its last revolution spans
    # 4.9-8.0 deg of tilt within 0.15 deg. Analytic (metrics.LimitCycle's docstring): V = 1/2
    # |(x, y) - fixed point|^2 decreases in regime IV, so the orbit shrinks onto the circle of radius
    # eps alpha / Omega - alpha (1.56 deg) about x0 = y0 = eps alpha / Omega (4.56 deg); the tilt on
    # it spans sqrt(2) x0 -+ that radius = 4.89-8.02 deg. Tolerances: 0.15 deg on the span (the
    # issue's); 0.02 deg on the last radius and centre (the 3-D model against the small-angle
    # equations: measured 0.005 and 0.009 deg after 13 revolutions).
    spec = ramp.RampSpec(0.05, "b", 25.0, duration_s=1500.0, dt_s=0.05, v_m_s=300 / 3.6, g_m_s2=9.8)
    p = HorizonParams()
    col = Collector(keep_all=True)
    drive(sample_blocks(ramp.samples(spec), instrument_step(GyroHorizon(p)), spec.dt_s), [col])
    s = metrics.series_from_steps("long", "ramp", col.fdm, col.out, spec.lead_in_s, spec.dt_s, {})
    start = spec.lead_in_s + spec.roll_in_time_s
    omega = 9.8 * math.tan(math.radians(25.0)) / (300 / 3.6)
    lc = metrics.limit_cycle(s, start, float(s.t_s[-1]), omega, p.eps_per_s, p.alpha_rad)
    assert lc.regime_iii_exists and lc.revolutions == 13
    lo, hi = math.degrees(lc.last_tilt_min_rad), math.degrees(lc.last_tilt_max_rad)
    assert (lo, hi) == (pytest.approx(4.9, abs=0.15), pytest.approx(8.0, abs=0.15)), (lo, hi)
    assert lo == pytest.approx(math.degrees(lc.tilt_min_analytic_rad), abs=0.15)
    assert hi == pytest.approx(math.degrees(lc.tilt_max_analytic_rad), abs=0.15)
    assert math.degrees(lc.radius_analytic_rad) == pytest.approx(1.56, abs=0.005)
    assert np.all(np.diff(lc.radius_rad) < 0), "the orbit shrinks every revolution"
    assert math.degrees(lc.radius_rad[-1] - lc.radius_analytic_rad) == pytest.approx(0.0, abs=0.02)
    for c in (lc.centre_x_rad[-1], lc.centre_y_rad[-1]):
        assert math.degrees(c - lc.fixed_point_rad) == pytest.approx(0.0, abs=0.02)
    text = report._limit_cycle_lines(lc)
    assert any("the orbit has settled on the limit cycle" in line for line in text), text


def test_the_studys_summary_names_each_scenario_and_whether_its_ramp_holds(short_study_run):
    # the summary `horizon study` prints (summary_text of the study's rows)
    text = summary_text(short_study_run[1].summary)
    assert ENTRY in text and "holds" in text


def test_study_produces_every_file_it_promises(short_study):
    out = short_study
    for f in (
        "report.md",
        "report.html",
        "sensitivity.md",
        "options.md",
        "limit_cycle.md",
        "textbook.md",
        f"scenarios/{ENTRY}.md",
        "scenarios/turn_360_25deg.md",
        "faces/turn_360_25deg_90deg.png",
        "faces/turn_360_25deg.gif",
        "summary.csv",
        "sensitivity.csv",
        "study.json",
        "summary.png",
        "sensitivity.png",
        f"{ENTRY}_first2s.png",
        f"{ENTRY}_whole.png",
        f"{ENTRY}_xy.png",
        f"{ENTRY}_attitude.png",
        "turn_360_25deg_first2s.png",
        "turn_360_25deg_whole.png",
        "turn_360_25deg_xy.png",
        "turn_360_25deg_attitude.png",
        "first2s_all.png",
        f"logs/{ENTRY}.mcap",
        "logs/turn_360_25deg.mcap",
    ):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    for png in out.glob("*.png"):
        assert png.read_bytes()[:4] == b"\x89PNG"
    report = (out / "report.md").read_text()
    assert "## Summary" in report and "[Sensitivity to the instrument" in report
    assert "| turn_360_25deg | 30 deg in 1 min, alpha 3 |" in (out / "sensitivity.md").read_text()
    turn = (out / "scenarios" / "turn_360_25deg.md").read_text()
    assert "fixed point" in turn and "small after 360 deg" in turn  # the 360 turn's pattern check


def test_report_numbers_equal_those_from_the_reader_api(short_study, tmp_path):
    out = short_study
    rows = {r["scenario"]: r for r in csv.DictReader(open(out / "summary.csv"))}
    log = hlog.read_log(out / "logs" / f"{ENTRY}.mcap")
    m = metrics.run_metrics(metrics.series(log))
    assert float(rows[ENTRY]["E_1s_real_rad"]) == m.E_1s_rad
    assert float(rows[ENTRY]["max_tilt_rad"]) == m.max_tilt_rad
    # the matched ramp, flown again here from the flight's own log (the study flies it in memory):
    # its spec written as a ramp log and read back gives the summary's number exactly
    matched = matching.match(
        metrics.series(log), matching.METHOD_LSQ, duration_s=metrics.turn_end_s(metrics.series(log))
    )
    ramp_log = tmp_path / "entry_matched_ramp.mcap"
    log_ramp(matched.spec, HorizonParams(), ramp_log)
    rm = metrics.run_metrics(metrics.series(hlog.read_log(ramp_log)))
    assert float(rows[ENTRY]["E_1s_ramp_rad"]) == rm.E_1s_rad
    assert not list((out / "logs").glob("*.ramp_*"))  # compare analyses in memory
    # and E at 1 s from the raw columns, independently of metrics.py: interpolate tilt at t0 + 1 s
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    e1 = float(np.interp(log.roll_in_start_s + 1.0, fdm["t_s"], hor["tilt_rad"]))
    assert e1 == m.E_1s_rad
    report = (out / "report.md").read_text()
    assert f"{m.E_1s_rad * 1e3:.3f} mrad" in report
    data = json.loads((out / "study.json").read_text())
    assert {r["scenario"] for r in data["summary"]} == {ENTRY, "turn_360_25deg"}


def test_study_owns_its_files_through_its_manifest(short_study):
    # every file the study made is listed in its manifest (a re-run removes those and nothing else;
    # tests/test_no_data_lost.py runs that)
    m = json.loads((short_study / ".horizon-study.json").read_text())
    made = {
        p.relative_to(short_study).as_posix()
        for p in short_study.rglob("*")
        if p.is_file() and not p.name.startswith(".horizon-study")
    }
    assert m["state"] == "complete" and set(m["files"]) == made and not m["foreign"]
    assert "report.md" in made and f"logs/{ENTRY}.mcap" in made


def test_compare_cli_on_a_jsbsim_log(short_study, tmp_path):
    p = cli("compare", str(short_study / "logs" / f"{ENTRY}.mcap"), "--out", str(tmp_path / "cmp"), "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["summary"][0]["scenario"] == ENTRY
    d = obj["differences"][ENTRY]["lsq_turn_rate"]["E_1s_rad"]
    # each side read back from a log's raw columns: the flight's tilt 1 s after its roll-in starts, and
    # the tilt 1 s into the roll-in of its least-squares ramp (ending where the turn ends) logged here
    log = hlog.read_log(short_study / "logs" / f"{ENTRY}.mcap")
    e_real = float(
        np.interp(log.roll_in_start_s + 1.0, log.topic("/fdm")["t_s"], log.topic("/horizon")["tilt_rad"])
    )
    s = metrics.series(log)
    end_s = metrics.turn_end_s(s)
    matched = matching.match(s, matching.METHOD_LSQ, duration_s=end_s if end_s < s.t_s[-1] else None)
    log_ramp(matched.spec, HorizonParams(), tmp_path / "ramp.mcap")
    rlog = hlog.read_log(tmp_path / "ramp.mcap")
    e_ramp = float(
        np.interp(rlog.roll_in_start_s + 1.0, rlog.topic("/fdm")["t_s"], rlog.topic("/horizon")["tilt_rad"])
    )
    assert d["realistic"] == e_real and d["ramp"] == pytest.approx(e_ramp, rel=1e-12, abs=0)
    assert d["abs"] == pytest.approx(e_real - e_ramp, rel=1e-9) and d["abs"] != 0.0
    assert (tmp_path / "cmp" / "report.md").is_file() and (
        tmp_path / "cmp" / f"{ENTRY}_first2s.png"
    ).is_file()


def test_sensitivity_replays_differ_by_parameter(short_study):
    rows = list(csv.DictReader(open(short_study / "sensitivity.csv")))
    e = {r["param_set"]: float(r["E_1s_rad"]) for r in rows if r["scenario"] == ENTRY}
    # faster erection (30 deg in 1 min: eps = 1/6) tilts the gyro more in the first second; alpha 5 deg
    # saturates later and tilts it more too (eps alpha larger)
    assert (
        e["30 deg in 1 min, alpha 3"] > e["30 deg in 2 min, alpha 3 (paper)"] > e["30 deg in 4 min, alpha 3"]
    )
    assert (
        e["30 deg in 2 min, alpha 5"] > e["30 deg in 2 min, alpha 3 (paper)"] > e["30 deg in 2 min, alpha 2"]
    )


def test_study_report_has_the_limit_cycle_section(short_study):
    # The study reports the long steady turn's limit cycle, every statement computed
    assert "](limit_cycle.md)" in (short_study / "report.md").read_text()
    text = (short_study / "limit_cycle.md").read_text()
    assert text.startswith("# The limit cycle of the steady turn")
    assert "the orbit has settled on the limit cycle" in text
    assert "does not decay" not in text


def test_sensitivity_on_the_batch_replay_equals_replaying_each_set(short_study):
    # the study's sensitivity runs the parameter sets together on the compiled batch replay; the
    # reference is each set replayed through the pure-Python instrument and run_metrics: equal to
    # the last bit (same arithmetic; the batch is tested to 1e-12 rad, here it is exact)
    from dataclasses import replace

    from horizon_plugin import log as hlog
    from horizon_plugin.analysis.replay import replay_rows
    from horizon_plugin.instrument.rows import outputs_from_rows
    from horizon_plugin.study import run as study

    log = hlog.read_log(short_study / "logs" / "turn_360_25deg.mcap")
    base = metrics.series(log)
    rows = {r.param_set: r for r in study.sensitivity_of(base, list(hlog.iter_fdm_samples(log)))}
    for name, params in study.PARAM_SETS.items():
        outs = outputs_from_rows(replay_rows(log, params))
        col = {
            f: np.array([getattr(o, f) for o in outs])
            for f in ("tilt_rad", "roll_error_rad", "pitch_error_rad")
        }
        m = metrics.run_metrics(
            replace(
                base,
                tilt_rad=col["tilt_rad"],
                roll_error_rad=col["roll_error_rad"],
                pitch_error_rad=col["pitch_error_rad"],
                regime=np.array([o.regime for o in outs]),
            )
        )
        r = rows[name]
        assert (r.E_1s_rad, r.max_tilt_rad, r.peak_roll_error_deg, r.peak_pitch_error_deg) == (
            m.E_1s_rad,
            m.max_tilt_rad,
            m.peak_roll_error_deg,
            m.peak_pitch_error_deg,
        ), name
        assert r.tilt_180_rad == m.tilt_after_turn_rad["180"], name


def test_study_reports_the_instrument_options(short_study):
    # Each 25 deg flight replayed with each option beside the paper's instrument; the
    # numbers in the table are the rows', and the replay with the panel position is the study's own
    from horizon_plugin.analysis.effects import PAPER_INSTRUMENT, option_effects, option_sets

    rows = list(csv.DictReader(open(short_study / "options.csv")))
    assert {r["scenario"] for r in rows} == {ENTRY, "turn_360_25deg"}
    assert {r["option"] for r in rows} == set(option_sets())
    by = {(r["scenario"], r["option"]): r for r in rows}
    comp = next(name for name in option_sets() if name.startswith("compensating tilt"))
    # the model's optimum for the 25 deg ramp turn cancels most of the JSBSim 360 deg turn's tilt
    # after 180 deg and lowers the entry's E at 1 s (docs/instrument_options.md, section 4)
    tilt = {o: float(by["turn_360_25deg", o]["tilt_180_rad"]) for o in (comp, PAPER_INSTRUMENT)}
    assert tilt[comp] < 0.5 * tilt[PAPER_INSTRUMENT]
    assert float(by[ENTRY, comp]["E_1s_rad"]) < float(by[ENTRY, PAPER_INSTRUMENT]["E_1s_rad"])
    panel = "location: the A5M4's panel (estimate)"
    assert float(by[ENTRY, panel]["E_1s_rad"]) > float(by[ENTRY, PAPER_INSTRUMENT]["E_1s_rad"])
    again = {r.option: r for r in option_effects([short_study / "logs" / f"{ENTRY}.mcap"])}
    assert again[panel].E_1s_rad == float(by[ENTRY, panel]["E_1s_rad"])
    text = (short_study / "options.md").read_text()
    assert text.startswith("# The instrument as it sits and spins")
    assert f"| {ENTRY} | {panel} | {again[panel].E_1s_rad * 1e3:.3f} |" in text
    roll_out = float(by["turn_360_25deg", PAPER_INSTRUMENT]["rollout_roll_error_deg"])
    assert math.isfinite(roll_out)


def test_scenario_sets_partition_the_project_scenarios():
    # the main job's default set is the founding paper's question: the open-loop turns; the rest
    # (accelerations, flights on the instrument, the pump failure) is "beyond"; "all" is both
    from horizon_plugin.analysis.closed_loop import flies_on_instrument
    from horizon_plugin.flight import parse_script, scenario_scripts
    from horizon_plugin.study.tasks import select_scenarios

    every = scenario_scripts()
    paper = select_scenarios(every, "paper")
    beyond = select_scenarios(every, "beyond")
    assert sorted(paper + beyond) == sorted(every) and not set(paper) & set(beyond)
    assert select_scenarios(every, "all") == every
    assert {p.stem for p in paper} == {
        p.stem for p in every if parse_script(p).has_roll_in and not flies_on_instrument(p.read_text())
    }
    assert {"turn_360_25deg", "turn_entry_25deg_1s_case_b"} <= {p.stem for p in paper}
    assert {"pullup_2g", "turn_360_25deg_on_instrument", "vacuum_failure_in_turn_on_instrument"} <= {
        p.stem for p in beyond
    }
    p = cli("study", "--set", "nope", "--out", "x")
    assert p.returncode == 2 and "--set" in p.stderr
