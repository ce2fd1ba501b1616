"""The instrument as a JSBSim <system>: agreement with the Python instrument, a stock
aircraft carrying it, the exported file."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers import SCRIPTS

import horizon_plugin
from horizon_plugin import flight
from horizon_plugin import log as hlog
from horizon_plugin.analysis.closed_loop import flies_on_instrument
from horizon_plugin.export.native import DISPLAY_EXECRATE, system_xml

#: The agreement bound, rad: 2e-5. Measured with the present export over every
#: scenario: at most 1.7e-6 rad in indicated roll (turn_entry_25deg_1s_pilot, at the roll-in start;
#: 1.2e-6 to 1.7e-6 on the others, all at the roll-in start) and 2.0e-7 rad in indicated pitch. The
#: export integrates the spin axis with Adams-Bashforth 2 (JSBSim <pid> integrators) and reads the
#: indication at the axis its rate is evaluated at; the former export (trapezoidal integrators with a
#: one-frame predictor, the same recurrence) read it at the trapezoidal axis and measured 3.0e-7 rad
#: (turn_360_25deg, at its roll-out). The difference, dt^2/2 d2s/dt2, peaks where the apparent
#: vertical swings fastest. Both implementations step the same frame's state, forces and heading
#: rate; the remainder is the integration schemes' (second order, stepping over the kink of the
#: saturation when a vane port opens or closes, against RK4 split at the regime switch). Before the
#: forces were paired with their own frame it was 2.5e-5 to 9.1e-5 rad: the Python side paired the
#: previous frame's attitude with the new forces, and the native side lagged its heading rate
#: (FGAuxiliary's) and its erection feedback by a frame. 2e-5 rad is 12 times the measured remainder
#: and 500 times finer than the half degree a pilot reads. The indicated roll and pitch and the tilt
#: are compared on every frame; the outputs the export computes every DISPLAY_EXECRATE-th frame
#: (errors, axis tilts, the
#: apparent-vertical tilt, regime) on the frames it computes them (measured: within 1.6e-6 rad, the
#: apparent-vertical tilt within 3e-16, the regime equal on every one).
AGREEMENT_RAD = 2e-5


#: Open-loop scenarios only: a flight on the instrument feeds the indication back into the flight,
#: and the native system's output reaches the autopilot a frame later (test_closed_loop compares
#: those flights' summaries instead).
OPEN_LOOP = [p.name for p in flight.scenario_scripts(SCRIPTS) if not flies_on_instrument(p.read_text())]


@pytest.mark.parametrize("script", OPEN_LOOP)
def test_native_agrees_with_python_instrument(script):
    path = SCRIPTS / script
    a = horizon_plugin.run_script(path, keep_all=True)
    b = horizon_plugin.run_script(path, keep_all=True, native=True)
    ca, cb = a.collector, b.collector
    assert ca is not None and cb is not None
    n = min(len(ca.out), len(cb.out))
    assert n > 1000
    ta = np.array([s.t_s for s in ca.fdm[:n]])
    tb = np.array([s.t_s for s in cb.fdm[:n]])
    np.testing.assert_array_equal(ta, tb)
    for field in ("indicated_roll_rad", "indicated_pitch_rad", "tilt_rad"):
        xa = np.array([getattr(o, field) for o in ca.out[:n]])
        xb = np.array([getattr(o, field) for o in cb.out[:n]])
        worst = float(np.max(np.abs(xa - xb)))
        assert worst <= AGREEMENT_RAD, f"{script} {field}: {worst:.3g} rad"
    # the display channel's outputs, on the frames it runs (every DISPLAY_EXECRATE-th; its phase is
    # the one where they agree): same bound, and the same regime on every one of those frames
    display = ("roll_error_rad", "pitch_error_rad", "tilt_x_rad", "tilt_y_rad", "apparent_vertical_tilt_rad")
    phases = []
    for phase in range(DISPLAY_EXECRATE):
        oa, ob = ca.out[phase:n:DISPLAY_EXECRATE], cb.out[phase:n:DISPLAY_EXECRATE]
        worst = {
            f: float(
                np.max(np.abs(np.array([getattr(o, f) for o in oa]) - np.array([getattr(o, f) for o in ob])))
            )
            for f in display
        }
        regimes = sum(x.regime != y.regime for x, y in zip(oa, ob))
        phases.append((max(worst.values()), phase, worst, regimes))
    top, phase, worst, regimes = min(phases)
    assert top <= AGREEMENT_RAD, f"{script} display outputs (phase {phase}): {worst}"
    assert regimes == 0, f"{script}: {regimes} display frames with another regime (phase {phase})"


def test_stock_aircraft_carries_the_exported_system_and_shows_turn_error(tmp_path):
    # t6texan2 from the jsbsim package, its folder copied with <system file="gyro_horizon"/> added
    # and nothing else changed, flies the pilot-style turn entry; the native horizon reads wrong
    out = tmp_path / "t6_native.mcap"
    res = horizon_plugin.run_script(
        SCRIPTS / "turn_entry_25deg_1s_pilot.xml",
        out,
        aircraft="t6texan2",
        native=True,
        duration_s=40.0,
    )
    assert res.status == "complete"
    log = hlog.read_log(out)
    assert log.run["instrument_implementation"].startswith("native")
    hor = log.topic("/horizon")
    t = log.topic("/fdm")["t_s"]
    late = t > 25.0
    assert np.degrees(np.abs(hor["roll_error_rad"][late])).max() > 1.0  # a degree of turn error
    assert (
        np.degrees(hor["tilt_rad"][t < 4.9]).max() < 0.05
    )  # erect before the roll-in (caged during the trim)


def test_export_system_cli(tmp_path):
    out = tmp_path / "gyro_horizon.xml"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "horizon_plugin",
            "export-system",
            "--out",
            str(out),
            "--eps-per-s",
            "0.1",
            "--alpha-deg",
            "4",
            "--prefix",
            "instrumentation/ah",
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    root = ET.parse(out).getroot()
    assert root.tag == "system"
    names = {el.get("name") for el in root.iter() if el.get("name")}
    for prop in ("indicated-roll-deg", "indicated-pitch-deg", "tilt-rad", "regime", "tumbled", "serviceable"):
        assert f"instrumentation/ah/{prop}" in names
    text = out.read_text()
    assert "0.1" in text and repr(np.radians(4.0).item()) in text
    bad = subprocess.run(
        [sys.executable, "-m", "horizon_plugin", "export-system", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "is a directory" in bad.stderr


def test_system_xml_is_well_formed_for_default_parameters():
    ET.fromstring(system_xml().split("\n", 1)[1])


def test_native_at_the_panel_agrees_with_python_instrument():
    # the location option in both implementations (the native system does the same):
    # the A5M4's panel, the 25 deg roll-in and 20 s of turn. Measured: 8.3e-6 rad in indicated roll
    # and tilt, 6.3e-7 in pitch, against a location effect of 1.0e-3 rad. Both difference the body
    # rates over a frame for w_dot; the remainder is the integration schemes' (as above), so the
    # same AGREEMENT_RAD bound applies
    from horizon_plugin.instrument.gyro import HorizonParams
    from horizon_plugin.instrument.mounting import A5M4_PANEL_M

    p = HorizonParams(position_m=A5M4_PANEL_M)
    path = SCRIPTS / "turn_entry_25deg_1s_case_b.xml"
    a = horizon_plugin.run_script(path, params=p, keep_all=True, duration_s=20.0)
    b = horizon_plugin.run_script(path, params=p, keep_all=True, duration_s=20.0, native=True)
    c = horizon_plugin.run_script(path, keep_all=True, duration_s=20.0)
    ca, cb, cc = a.collector, b.collector, c.collector
    assert ca is not None and cb is not None and cc is not None
    n = min(len(ca.out), len(cb.out), len(cc.out))
    assert n > 2000
    for field in ("indicated_roll_rad", "indicated_pitch_rad", "tilt_rad"):
        xa = np.array([getattr(o, field) for o in ca.out[:n]])
        xb = np.array([getattr(o, field) for o in cb.out[:n]])
        assert float(np.max(np.abs(xa - xb))) <= AGREEMENT_RAD, field
    ta = np.array([o.tilt_rad for o in ca.out[:n]])
    tc = np.array([o.tilt_rad for o in cc.out[:n]])
    assert float(np.max(np.abs(ta - tc))) > 20 * AGREEMENT_RAD  # the option is not a no-op
