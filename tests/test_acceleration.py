"""Acceleration errors: the false climb on acceleration, the false descent on
deceleration and a pull-up, flown by JSBSim and held against the paper's fore-aft erection law.

The analytic reference (PAPER_NOTES.md's model, the y equation with no turn): the gyro's fore-aft
tilt y follows the apparent vertical y_a = atan(a / g) at dy/dt = eps sat(y_a - y), at most
eps alpha = 1/12 x 3 deg = 0.25 deg/s; indicated minus true pitch is y (wings level).
"""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import REPO, SCRIPTS, cli

from horizon_plugin import flight
from horizon_plugin import log as hlog
from horizon_plugin.analysis import metrics
from horizon_plugin.analysis.acceleration import MARK_TAU_S, AccelerationAnalysis, acceleration_analysis
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams

ACCELERATION_SCENARIOS = ("accel_level_200_300kmh", "decel_level_300_200kmh", "pullup_2g")
P = HorizonParams()
EPS_ALPHA_RAD_S = P.eps_per_s * P.alpha_rad


@pytest.mark.parametrize("a_m_s2", [1.0, -1.0])
def test_constant_acceleration_false_climb_is_eps_alpha_t(a_m_s2):
    # Level flight at a constant 1 m/s^2 (no JSBSim): atan(a/g) = 5.83 deg leads the gyro by more
    # than alpha for the first 10 s (2.5 + 3 < 5.83), so the port stays fully open and the pitch
    # error after 10 s is eps alpha x 10 s = +2.5 deg (a false climb; -2.5 deg, a false descent, at
    # -1 m/s^2). Tolerance 1e-4 deg: the instrument rotates a unit vector exactly where the law is
    # linear in small angles; with no roll and no turn the two differ by the tilt's tangent only.
    g = 9.80665
    gh = GyroHorizon(P)
    dt = 1 / 120
    gh.step(0.0, 0.0, a_m_s2, 0.0, -g, 0.0, 0.0)
    for _ in range(1200):
        out = gh.step(dt, 0.0, a_m_s2, 0.0, -g, 0.0, 0.0)
    assert math.degrees(out.apparent_vertical_tilt_rad) == pytest.approx(
        math.degrees(math.atan(1 / g)), abs=1e-9
    )
    want = math.copysign(math.degrees(EPS_ALPHA_RAD_S * 10.0), a_m_s2)
    assert want == pytest.approx(math.copysign(2.5, a_m_s2), abs=1e-12)
    assert math.degrees(out.pitch_error_rad) == pytest.approx(want, abs=1e-4)
    # ... and given time it settles on the apparent vertical: saturated until y = atan(a/g) - alpha
    # (11.3 s), then exp(-eps t); after 120 s more the remainder is 3 deg x exp(-10) ~ 1e-4 deg
    for _ in range(120 * 120):
        out = gh.step(dt, 0.0, a_m_s2, 0.0, -g, 0.0, 0.0)
    assert math.degrees(out.pitch_error_rad) == pytest.approx(math.degrees(math.atan(a_m_s2 / g)), abs=1e-3)


def test_scenario_kind_is_read_from_the_script(tmp_path):
    for name in ACCELERATION_SCENARIOS:
        sc = flight.parse_script(SCRIPTS / f"{name}.xml")
        assert sc.kind == "acceleration" and not sc.has_roll_in and sc.roll_in_start_s == 5.0
    turn = flight.parse_script(SCRIPTS / "turn_entry_25deg_1s_case_b.xml")
    assert turn.kind == "turn" and turn.has_roll_in
    src = (SCRIPTS / "pullup_2g.xml").read_text()
    bad = tmp_path / "bad_kind.xml"
    bad.write_text(
        src.replace('<property value="1"> ap/scenario-kind', '<property value="7"> ap/scenario-kind')
    )
    with pytest.raises(UserInputError, match="not a scenario kind"):
        flight.parse_script(bad)
    nostart = tmp_path / "no_start.xml"
    nostart.write_text(src.replace('<property value="5.0"> ap/manoeuvre-start-s </property>', ""))
    with pytest.raises(UserInputError, match="ap/manoeuvre-start-s"):
        flight.parse_script(nostart)


@pytest.fixture(scope="module")
def accel_study(tmp_path_factory: pytest.TempPathFactory):
    """The study on the three acceleration scenarios (in this process: about 2 s of flying)."""
    from horizon_plugin.study.run import run_study

    out = tmp_path_factory.mktemp("accel") / "study"
    res = run_study(out, scripts=[SCRIPTS / f"{n}.xml" for n in ACCELERATION_SCENARIOS], quiet=True, jobs=1)
    assert res.failures == []
    return res


def _by_name(res) -> dict[str, AccelerationAnalysis]:
    return {a.name: a for a in res.acceleration}


def test_study_analyses_them_apart_from_the_ramp_comparison(accel_study):
    res = accel_study
    assert res.summary == [] and res.comparison is None and res.sensitivity == []
    assert sorted(_by_name(res)) == sorted(ACCELERATION_SCENARIOS)
    report = (res.out / "report.md").read_text()
    assert "](acceleration.md)" in report
    text = (res.out / "acceleration.md").read_text()
    assert text.startswith("# Acceleration errors: the false climb and the false descent")
    for name in ACCELERATION_SCENARIOS:
        assert (res.out / f"{name}_pitch.png").read_bytes()[:4] == b"\x89PNG"
        assert f"![{name}]({name}_pitch.png)" in text
        assert not list(res.out.glob(f"{name}_first2s.png"))  # no ramp comparison figures
    rows = list(csv.DictReader(open(res.out / "acceleration.csv")))
    assert {r["scenario"] for r in rows} == set(ACCELERATION_SCENARIOS)
    data = json.loads((res.out / "study.json").read_text())
    assert {a["name"] for a in data["acceleration"]} == set(ACCELERATION_SCENARIOS)
    a = _by_name(res)["accel_level_200_300kmh"]
    m10 = a.marks[0]
    assert m10.label == f"{MARK_TAU_S:g} s"
    assert f"a false climb of {math.degrees(m10.pitch_error_rad):+.2f} deg" in report  # the answer
    # the answer's words, checked on the rows: each level flight's error has its acceleration's sign,
    # and in the pull-up the speed lost explains most of the tilt while the path was level
    level = [x for x in res.acceleration if x.manoeuvre != "pull-up"]
    assert all(x.peak_pitch_error_rad * x.accel_speed_m_s2 > 0 for x in level)
    assert "shows a climb while the aircraft accelerates level and a descent while it slows" in report
    pull = _by_name(res)["pullup_2g"]
    lost = math.degrees(math.atan2(abs(pull.level_along_path_m_s2), pull.level_load_factor * pull.g_m_s2))
    assert lost > 0.5 * abs(math.degrees(pull.level_fore_aft_rad))
    assert (
        f"at {pull.level_load_factor:.2f} g, it leaned {abs(math.degrees(pull.level_fore_aft_rad)):.2f} deg, "
        f"{lost:.2f} of them from the speed lost" in report
    )
    assert f"a false descent of {math.degrees(pull.peak_pitch_error_rad):+.2f} deg at its largest" in report


def test_the_log_says_what_was_flown_and_analyses_alike(accel_study):
    # the log's run description names the kind; the analysis from the log equals the study's
    log = hlog.read_log(
        accel_study.out / "logs" / "decel_level_300_200kmh.mcap", topics=metrics.ANALYSIS_TOPICS
    )
    assert log.run["scenario_kind"] == "acceleration" and log.roll_in_start_s == 5.0
    again = acceleration_analysis(metrics.series(log), log.topic("/fdm")["altitude_m"])
    mine = _by_name(accel_study)["decel_level_300_200kmh"]
    assert again.marks == mine.marks and again.peak_pitch_error_rad == mine.peak_pitch_error_rad
    # and compare, which matches roll-ins with the paper's ramp, refuses it in one line
    p = cli("compare", str(accel_study.out / "logs" / "pullup_2g.mcap"), "--out", "cmp")
    assert p.returncode == 2 and "no roll-in to match" in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("name", "manoeuvre", "sign", "speed_to_kmh"),
    [
        ("accel_level_200_300kmh", "acceleration", 1, 300.0),
        ("decel_level_300_200kmh", "deceleration", -1, 200.0),
    ],
)
def test_level_speed_change_gives_a_false_climb_or_descent(accel_study, name, manoeuvre, sign, speed_to_kmh):
    a = _by_name(accel_study)[name]
    assert a.manoeuvre == manoeuvre
    # flown level: height within 5 m, wings within 1.5 deg, and the speed change reached
    assert a.altitude_range_m < 5.0 and math.degrees(a.max_abs_roll_rad) < 1.5
    assert abs(a.tas_phase_end_m_s * 3.6 - speed_to_kmh) < 8.0
    # the acceleration, two ways: the speed change over the phase and the forward horizontal
    # specific force (equal in level flight; 0.01 m/s^2: numerical differentiation and the
    # 2 m of height change)
    assert abs(a.accel_speed_m_s2) > 1.0 and np.sign(a.accel_speed_m_s2) == sign
    assert a.accel_specific_force_m_s2 == pytest.approx(a.accel_speed_m_s2, abs=0.01)
    # the apparent vertical from the specific force is atan(a_h / (g + a_v)) of the flight path's
    # kinematics at every step (0.05 deg: central differences of JSBSim's 120 Hz states; measured
    # 0.003 deg), and leans with the acceleration beyond alpha (the port saturates)
    assert math.degrees(a.kinematic_difference_rad) < 0.05
    assert sign * a.apparent_vertical_peak_rad > P.alpha_rad
    assert np.sign(a.tilt_predicted_rad) == sign
    # the horizon: indicated minus true pitch is the paper's fore-aft law on the flight's own
    # apparent vertical (0.01 deg: the 3-D instrument against the small-angle law with the wings
    # within 1.5 deg; measured 0.003 deg) - a false climb on acceleration, a false descent on
    # deceleration
    assert math.degrees(a.law_difference_rad) < 0.01
    assert sign * a.peak_pitch_error_rad > math.radians(3.0)
    m10 = a.marks[0]
    assert m10.tau_s == MARK_TAU_S and sign * m10.pitch_error_rad > 0
    # ... and the issue's +2.5 deg after 10 s: the port open from tau_sat on, the growth lies
    # between eps alpha (10 s - tau_sat) and eps alpha x 10 s (the gyro cannot erect faster)
    assert 0.0 < a.tau_saturated_s < 2.0
    lo, hi = EPS_ALPHA_RAD_S * (MARK_TAU_S - a.tau_saturated_s), EPS_ALPHA_RAD_S * MARK_TAU_S
    assert lo <= sign * m10.pitch_error_rad <= hi, (math.degrees(lo), math.degrees(m10.pitch_error_rad))
    assert math.degrees(hi) == pytest.approx(2.5)
    # while saturated it grows at exactly eps alpha (1 %: the 3-D geometry and the sampling)
    t0, t1 = a.tau_saturated_s + 1.0, MARK_TAU_S
    k0, k1 = np.searchsorted(a.tau_s, [t0, t1])
    slope = (a.pitch_error_rad[k1] - a.pitch_error_rad[k0]) / (a.tau_s[k1] - a.tau_s[k0])
    assert sign * slope == pytest.approx(EPS_ALPHA_RAD_S, rel=0.01)


def test_pull_up_load_factor_does_not_tilt_the_apparent_vertical(accel_study):
    a = _by_name(accel_study)["pullup_2g"]
    assert a.manoeuvre == "pull-up" and a.max_load_factor == pytest.approx(2.0, abs=0.1)
    # while the path is still level the load factor rises past 1.4 g and the apparent vertical
    # stays within 2.5 deg of the true one: what tilts it is the speed lost (a_t / (n g) ~ 1.3 deg)
    assert a.level_load_factor > 1.4 and math.degrees(a.level_fore_aft_rad) < 2.5
    # at the largest load factor the vertical acceleration (n - 1) g divides the fore-aft tilt by
    # about n: atan(a_h / (g + a_v)) against atan(a_h / g) (n = 2: within 15 % of a half)
    a_h = a.max_load_along_path_m_s2 + a.max_load_turning_m_s2
    assert a.max_load_vertical_m_s2 == pytest.approx((a.max_load_factor - 1) * a.g_m_s2, rel=0.05)
    ratio = math.atan2(a_h, a.g_m_s2 + a.max_load_vertical_m_s2) / math.atan2(a_h, a.g_m_s2)
    assert ratio == pytest.approx(0.5, rel=0.15)
    # the apparent vertical leans aft (the path's turning and the speed lost): a false descent,
    # the law on the flight followed to 0.01 deg, the kinematics to 0.05 deg
    assert a.apparent_vertical_peak_rad < -P.alpha_rad and a.peak_pitch_error_rad < 0
    assert math.degrees(a.law_difference_rad) < 0.01 and math.degrees(a.kinematic_difference_rad) < 0.05
    # the horizon shows the pull-up's pitch change itself (12 deg), less the slow erection
    end = a.marks[1]
    assert math.degrees(end.true_pitch_rad) > 11.0
    assert abs(end.pitch_error_rad) <= EPS_ALPHA_RAD_S * end.tau_s


def test_plain_jsbsim_flies_the_acceleration_with_the_native_horizon(accel_study, tmp_path):
    # the jsbsim package's own runner flies the script (its engage event applies the 200 km/h trim
    # that tools/write_trim.py wrote); the native horizon shows the false climb of the plugin's run
    # 10 s into the acceleration within 0.15 deg (the plain run settles from the shipped trim for
    # 40 s instead of the plugin's 90 s, so it starts the acceleration ~1 km/h and ~0.1 s apart)
    (tmp_path / "out.xml").write_text(
        '<?xml version="1.0"?>\n<output name="plain.csv" type="CSV" rate="120">\n'
        "  <property> instrumentation/gyro-horizon/pitch-error-deg </property>\n</output>\n"
    )
    cli = Path(sys.executable).parent / "jsbsim"
    p = subprocess.run(
        [
            str(cli) if cli.exists() else shutil.which("jsbsim") or "jsbsim",
            "--root",
            str(REPO),
            "--script",
            "scripts/accel_level_200_300kmh.xml",
            "--logdirectivefile",
            str(tmp_path / "out.xml"),
            "--outputpath",
            str(tmp_path),
            "--end",
            "16",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    rows = np.array(list(csv.reader((tmp_path / "plain.csv").open()))[1:], dtype=float)
    plain = float(np.interp(5.0 + MARK_TAU_S, rows[:, 0], rows[:, 1]))
    plugin = math.degrees(_by_name(accel_study)["accel_level_200_300kmh"].marks[0].pitch_error_rad)
    assert plain == pytest.approx(plugin, abs=0.15)
