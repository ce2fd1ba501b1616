"""The general instrument (instrument.py): against the paper, analytic results and invariants."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from horizon_plugin.instrument import gyro as instrument
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams, indicated_attitude
from horizon_plugin.instrument.indication import spin_axis_from_gimbals
from horizon_plugin.loop.runner import Collector, drive, instrument_step, sample_blocks
from horizon_plugin.paper import model as paper
from horizon_plugin.paper import ramp

G = paper.G_PAPER_M_S2
V = paper.V_PAPER_M_S


def run_ramp(spec: ramp.RampSpec, params: HorizonParams | None = None) -> Collector:
    col = Collector(keep_all=True)
    drive(sample_blocks(ramp.samples(spec), instrument_step(GyroHorizon(params)), spec.dt_s), [col])
    return col


def tilts(col: Collector) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.array([s.t_s for s in col.fdm])
    x = np.array([o.tilt_x_rad for o in col.out])
    y = np.array([o.tilt_y_rad for o in col.out])
    return t, x, y


# -- against the paper's 2-D model ----------------------------------------------------
@pytest.mark.parametrize(("c", "case"), paper.CASES)
def test_general_instrument_matches_paper_model_at_one_second(c, case):
    # Source: the paper's model (paper.solve). Tolerance 1 %: the general instrument
    # at dt = 1/120 s with its exact spherical geometry; measured ~1e-5 relative.
    bank = 25.0 if c == 0.05 else 20.0
    spec = ramp.RampSpec(c, case, bank, duration_s=1.5, lead_in_s=0.0)
    t, x, y = tilts(run_ramp(spec))
    sol = paper.solve(paper.linear_ramp_model(c, case), 1.0)
    xp, yp = sol(1.0)
    k = int(round(1.0 / spec.dt_s))
    assert t[k] == pytest.approx(1.0)
    assert x[k] == pytest.approx(xp, rel=0.01), (x[k], xp)
    assert y[k] == pytest.approx(yp, rel=0.01), (y[k], yp)


def test_general_instrument_matches_paper_model_over_a_steady_turn():
    # Source: the paper's model continued into the steady turn (linear_ramp_model with a bank
    # limit). Tolerance 2 % of the peak tilt over 120 s at 25 deg: the 2-D model is a
    # small-angle one; at tilts near 0.12 rad its error is O(tilt^2) ~ 1 %.
    spec = ramp.RampSpec(0.05, "b", 25.0, duration_s=120.0, lead_in_s=0.0)
    t, x, y = tilts(run_ramp(spec))
    sol = paper.solve(paper.linear_ramp_model(0.05, "b", bank_limit_rad=math.radians(25)), 120.0)
    xp, yp = sol(t)
    peak = max(np.abs(xp).max(), np.abs(yp).max())
    assert np.abs(x - xp).max() <= 0.02 * peak
    assert np.abs(y - yp).max() <= 0.02 * peak
    assert [s.regime for s in sol.segments] == ["I", "IV", "III"]


def test_regime_switch_within_a_step_of_the_paper_model():
    # The instrument reports regime IV from the step after the 2-D model's located switch.
    spec = ramp.RampSpec(0.04, "a", 20.0, duration_s=0.5, lead_in_s=0.0)
    col = run_ramp(spec)
    ts = paper.solve(paper.linear_ramp_model(0.04, "a"), 0.5).switch_times_s[0]
    first_iv = next(s.t_s for s, o in zip(col.fdm, col.out) if o.regime == 4)
    assert 0 <= first_iv - ts <= spec.dt_s + 1e-12


def test_step_is_converged_at_120_hz():
    # Halving the step ten times changes x(1 s) by < 1e-4 relative (second-order input hold).
    a = tilts(run_ramp(ramp.RampSpec(0.05, "a", 25.0, duration_s=1.0, lead_in_s=0.0)))[1][-1]
    b = tilts(run_ramp(ramp.RampSpec(0.05, "a", 25.0, duration_s=1.0, lead_in_s=0.0, dt_s=1 / 1200)))[1][-1]
    assert a == pytest.approx(b, rel=1e-4)


# -- analytic checks ----------------------------------------------------------------
def test_linear_regime_steady_turn_settles_at_the_analytic_fixed_point():
    # Analytic: in regime I with a steady turn (theta, Omega) the fixed point of
    # dx/dt = eps (theta - x) - Omega y, dy/dt = -eps y + Omega x is
    # x = theta eps^2 / (eps^2 + Omega^2), y = theta eps Omega / (eps^2 + Omega^2).
    # alpha = 60 deg keeps the ports unsaturated; bank 5 deg keeps tilts small (exact vs
    # small-angle geometry differ by O(theta^2) ~ 0.8 %): tolerance 1 %.
    bank = math.radians(5.0)
    params = HorizonParams(alpha_rad=math.radians(60.0))
    spec = ramp.RampSpec(0.05, "b", 5.0, duration_s=200.0, lead_in_s=0.0)
    col = run_ramp(spec, params)
    eps = params.eps_per_s
    omega = G * math.tan(bank) / V
    x_fp = bank * eps**2 / (eps**2 + omega**2)
    y_fp = bank * eps * omega / (eps**2 + omega**2)
    out = col.out[-1]
    assert out.regime == 1
    assert out.tilt_x_rad == pytest.approx(x_fp, rel=0.01)
    assert out.tilt_y_rad == pytest.approx(y_fp, rel=0.01)


def test_erection_from_30_degrees_takes_about_two_minutes():
    # The paper's calibration: erection from 30 deg of tilt in 2 minutes gives eps = 1/12.
    # Analytic (pure lateral tilt, level flight: dx/dt = -eps sat(x)): saturated from 30 to 3 deg
    # at eps alpha = 0.25 deg/s takes 108 s, then x = 3 deg e^(-eps t) reaches 1 deg after
    # 12 ln 3 = 13.18 s: 121.18 s in all. Tolerance 0.05 s (two 120 Hz steps).
    gh = GyroHorizon(spin_axis=(math.sin(math.radians(30)), 0.0, math.cos(math.radians(30))))
    dt = 1 / 120
    t = 0.0
    while True:
        out = gh.step(dt, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
        t += dt
        if out.tilt_rad < math.radians(1.0):
            break
        assert t < 300
    assert t == pytest.approx(108.0 + 12.0 * math.log(3.0), abs=0.05)
    assert 110 < t < 130  # "about two minutes"


def test_saturated_regime_rotates_about_the_paper_fixed_point():
    # Analytic (PAPER_NOTES.md, "Beyond the first second"): in regime III the motion turns about
    # x = y = eps alpha / Omega with the turn's period 2 pi / Omega; for 25 deg at 300 km/h
    # eps alpha / Omega = 4.56 deg. The centre of the simulated orbit (mean of x and y over whole
    # periods once in regime III) matches it within 3 % (the exact geometry, and regime IV parts).
    spec = ramp.RampSpec(0.05, "b", 25.0, duration_s=600.0, lead_in_s=0.0)
    col = run_ramp(spec)
    t, x, y = tilts(col)
    omega = G * math.tan(math.radians(25)) / V
    fp = HorizonParams().eps_per_s * HorizonParams().alpha_rad / omega
    assert math.degrees(fp) == pytest.approx(4.56, abs=0.005)
    regimes = [o.regime for o in col.out]
    k0 = regimes.index(3)
    period = 2 * math.pi / omega
    n_per = int((t[-1] - t[k0]) // period)
    sel = (t >= t[k0]) & (t < t[k0] + n_per * period)
    assert n_per >= 3
    assert x[sel].mean() == pytest.approx(fp, rel=0.03)
    assert y[sel].mean() == pytest.approx(fp, rel=0.03)


# -- invariants (hypothesis) -----------------------------------------------------------
angles = st.floats(-math.pi, math.pi, allow_nan=False)
pitches = st.floats(-math.radians(85), math.radians(85), allow_nan=False)
finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-1, 1), finite, finite, finite, angles, pitches), min_size=1, max_size=30),
    st.floats(0.0, 0.5),
)
def test_spin_axis_stays_unit(steps, eps):
    gh = GyroHorizon(HorizonParams(eps_per_s=eps, pitch_limit_rad=math.pi / 2, roll_limit_rad=math.pi))
    for w, fx, fy, fz, roll, pitch in steps:
        out = gh.step(0.05, w, fx, fy, fz, roll, pitch)
        s = gh.spin_axis
        assert math.sqrt(s[0] ** 2 + s[1] ** 2 + s[2] ** 2) == pytest.approx(1.0, abs=1e-12)
        assert math.isfinite(out.indicated_roll_rad) and math.isfinite(out.indicated_pitch_rad)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.02, 0.08), st.sampled_from(["a", "b"]), st.floats(10.0, 40.0))
def test_left_turn_mirrors_right_turn(c, case, bank):
    right = run_ramp(ramp.RampSpec(c, case, bank, duration_s=20.0, lead_in_s=0.5, dt_s=1 / 60))
    left = run_ramp(ramp.RampSpec(c, case, bank, duration_s=20.0, lead_in_s=0.5, dt_s=1 / 60, left=True))
    for a, b in zip(right.out, left.out):
        assert b.tilt_x_rad == pytest.approx(-a.tilt_x_rad, abs=1e-14)
        assert b.tilt_y_rad == pytest.approx(a.tilt_y_rad, abs=1e-14)
        assert b.roll_error_rad == pytest.approx(-a.roll_error_rad, abs=1e-14)
        assert b.pitch_error_rad == pytest.approx(a.pitch_error_rad, abs=1e-14)
        assert b.regime == a.regime


@settings(max_examples=300, deadline=None)
@given(angles, pitches, st.floats(-1, 1), finite, finite, finite)
def test_perfect_gyro_indicates_true_attitude(roll, pitch, w, fx, fy, fz):
    # eps = 0 and erect: the spin axis stays vertical (the frame turns about it), so the
    # indication is the true Euler roll and pitch to rounding.
    gh = GyroHorizon(HorizonParams(eps_per_s=0.0, pitch_limit_rad=math.pi / 2, roll_limit_rad=math.pi))
    for _ in range(3):
        out = gh.step(0.1, w, fx, fy, fz, roll, pitch)
    assert out.pitch_error_rad == pytest.approx(0.0, abs=1e-12)
    assert out.roll_error_rad == pytest.approx(0.0, abs=1e-9 / max(math.cos(pitch), 1e-3))
    assert out.tilt_rad == 0.0


@settings(max_examples=200, deadline=None)
@given(st.floats(-math.radians(90), math.radians(90)), st.floats(-math.radians(55), math.radians(55)))
def test_level_unaccelerated_flight_keeps_indication_true(roll, pitch):
    # Level unaccelerated flight: f = -g_up in body axes, no turn. The apparent vertical is the
    # true one, so an erect gyro stays erect and indicates the true attitude.
    cphi, sphi, cth, sth = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    f = (G * sth, -G * sphi * cth, -G * cphi * cth)
    gh = GyroHorizon()
    for _ in range(50):
        out = gh.step(1 / 120, 0.0, *f, roll, pitch)
    assert out.roll_error_rad == pytest.approx(0.0, abs=1e-12)
    assert out.pitch_error_rad == pytest.approx(0.0, abs=1e-12)
    assert out.apparent_vertical_tilt_rad == pytest.approx(0.0, abs=1e-12)
    assert not out.tumbled


@settings(max_examples=300, deadline=None)
@given(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), angles, pitches)
def test_indicated_attitude_inverts_gimbal_construction(gr, gp, roll, pitch):
    # The gimbal angles read from a spin axis built from gimbal angles are those angles.
    s = spin_axis_from_gimbals(gr, gp, math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch))
    r2, p2 = indicated_attitude(*s, roll, pitch)
    assert r2 == pytest.approx(gr, abs=1e-9)
    assert p2 == pytest.approx(gp, abs=1e-9)


def test_apparent_vertical_in_a_coordinated_turn_is_tilted_by_the_bank():
    # Coordinated level turn at bank phi: f = (0, 0, -g / cos phi); the apparent vertical is
    # tilted right by exactly phi (the paper's point A on the x axis).
    phi = math.radians(25)
    ax, ay, az, n = instrument.apparent_vertical(0.0, 0.0, -G / math.cos(phi), phi, 0.0)
    assert math.atan2(ax, az) == pytest.approx(phi, abs=1e-15)
    assert ay == pytest.approx(0.0, abs=1e-15)
    assert n == pytest.approx(G / math.cos(phi))


# -- gimbal stops, validation -------------------------------------------------------
def test_gimbal_stop_tumbles_and_keeps_spin_axis_unit():
    gh = GyroHorizon()
    out = gh.step(0.01, 0.0, 0.0, 0.0, -G, 0.0, math.radians(70.0))  # pitch past the 60 deg stop
    assert out.tumbled
    assert abs(out.indicated_pitch_rad) == pytest.approx(math.radians(60.0))
    assert math.hypot(*gh.spin_axis[:2]) ** 2 + gh.spin_axis[2] ** 2 == pytest.approx(1.0)
    # back to level flight: the gyro was dragged 10 deg and re-erects; the flag clears when within alpha
    t = 0.0
    while out.tumbled and t < 200:
        out = gh.step(0.1, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
        t += 0.1
    assert not out.tumbled
    # analytic: dragged 10 deg past level by the stop, saturated erection at eps alpha = 0.25 deg/s
    # brings it to alpha = 3 deg in 28 s (tolerance: two 0.1 s steps and rounding)
    assert t == pytest.approx(28.0, abs=0.25)
    gh.reset()
    assert gh.spin_axis == (0.0, 0.0, 1.0) and not gh.tumbled


def test_roll_stop():
    gh = GyroHorizon()
    out = gh.step(0.01, 0.0, 0.0, 0.0, -G, math.radians(120.0), 0.0)
    assert out.tumbled and out.indicated_roll_rad == pytest.approx(math.radians(100.0))


def test_free_fall_no_erection():
    gh = GyroHorizon(spin_axis=(0.1, 0.0, 1.0))
    s0 = gh.spin_axis
    for _ in range(100):
        gh.step(0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert gh.spin_axis == pytest.approx(s0, abs=1e-15)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("eps_per_s", -0.1),
        ("eps_per_s", math.nan),
        ("alpha_rad", 0.0),
        ("alpha_rad", -1.0),
        ("alpha_rad", math.inf),
        ("pitch_limit_rad", 2.0),
        ("roll_limit_rad", 0.0),
        ("eps_per_s", "x"),
    ],
)
def test_params_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        HorizonParams(**{field: value})


@pytest.mark.parametrize("k", range(7))
def test_nan_input_names_the_field(k):
    args = [0.01, 0.0, 0.0, 0.0, -G, 0.0, 0.0]
    args[k] = math.nan
    with pytest.raises(ValueError, match=instrument._INPUT_FIELDS[k]):
        GyroHorizon().step(*args)


def test_params_round_trip_and_calibration():
    p = HorizonParams.from_erection(2.0)
    assert p.eps_per_s == pytest.approx(1 / 12)
    assert HorizonParams.from_dict(p.to_dict()) == p
    with pytest.raises(ValueError, match="unknown"):
        HorizonParams.from_dict({"eps": 1})


@pytest.mark.parametrize(
    "module", ["gyro", "params", "mounting", "layout", "erection", "integration", "indication", "step"]
)
def test_instrument_module_imports_no_io(module):
    # The equations live in modules that import nothing but math (not even numba or numpy): the
    # plain-Python step, the reference around it and its pure helpers.
    src = (Path(instrument.__file__).parent / f"{module}.py").read_text()
    mods = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Import):
            mods |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            mods.add(node.module.split(".")[0])
    # (horizon_plugin: its core.limits, the one table of the options' ranges, importing nothing of those)
    plain = {"layout", "erection", "integration", "indication", "step", "mounting", "params"}
    assert mods <= {"__future__", "math", "dataclasses", "typing", "collections", "horizon_plugin", *plain}, (
        mods
    )
