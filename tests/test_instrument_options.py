"""The instrument's options, each against an analytic figure; every option off by default.

Sources of the figures: rigid-body kinematics (the acceleration of a point fixed in a rotating
body, ``a = a_cg + w_dot x r + w x (w x r)``); the Earth's rotation rate 7.292115e-5 rad/s
(WGS 84) and the WGS 84 meridian radius ``a (1 - e^2)`` at the equator; a vector turning about a
fixed axis ``n`` by the angle ``theta`` keeps ``cos(angle to z) = cos(theta) + (1 - cos theta) n_z^2``
from ``z`` (Rodrigues). Tolerances are stated per test.
"""

from __future__ import annotations

import math

import pytest

from horizon_plugin.analysis.replay import replay
from horizon_plugin.analysis.runs import log_ramp as run_ramp
from horizon_plugin.instrument.compiled import CompiledGyroHorizon, make_instrument
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
from horizon_plugin.instrument.kernel import COMPILED
from horizon_plugin.instrument.mounting import (
    A5M4_PANEL_M,
    EARTH_RATE_RAD_S,
    WGS84_A_M,
    WGS84_E2,
    frame_rate,
    specific_force_at,
)
from horizon_plugin.loop.runner import step_instrument
from horizon_plugin.paper.ramp import RampSpec, samples

G = 9.80665

PAPER_KEYS = {"eps_per_s", "alpha_rad", "pitch_limit_rad", "roll_limit_rad", "min_specific_force_m_s2"}


def test_options_off_by_default_and_recorded_only_when_on():
    # a run with every option off records what it recorded before the options existed
    assert set(HorizonParams().to_dict()) == PAPER_KEYS
    p = HorizonParams(position_m=A5M4_PANEL_M, inertial_rotation=True, latitude_rad=math.radians(35.7))
    d = p.to_dict()
    assert d["position_m"] == list(A5M4_PANEL_M) and d["inertial_rotation"] is True
    assert HorizonParams.from_dict(d) == p
    for bad in ({"position_m": (1.0, 2.0)}, {"position_m": (0.0, math.nan, 0.0)}, {"inertial_rotation": 1}):
        with pytest.raises(ValueError, match="HorizonParams"):
            HorizonParams(**bad)  # type: ignore[arg-type]


def test_steady_roll_rate_centripetal_term():
    # a point h above the roll axis, steady roll rate p: w x (w x r) = p^2 h downward (toward the axis)
    p, h = 0.5, 0.83
    f = specific_force_at((0.0, 0.0, -G), (p, 0.0, 0.0), (0.0, 0.0, 0.0), (0.92, 0.0, -h))
    assert f == pytest.approx((0.0, 0.0, -G + p * p * h), abs=1e-15)
    # steady yaw rate r, a point x ahead: centripetal -r^2 x along the body x axis
    r, x = 0.2, 0.92
    f = specific_force_at((0.0, 0.0, -G), (0.0, 0.0, r), (0.0, 0.0, 0.0), (x, 0.0, 0.0))
    assert f == pytest.approx((-r * r * x, 0.0, -G), abs=1e-15)


def test_pure_angular_acceleration_term():
    # w = 0, w_dot = (p_dot, 0, 0), r = (0, 0, -h): w_dot x r = (0, h p_dot, 0), a sideways force
    pd, h = 1.5, 0.83
    f = specific_force_at((0.0, 0.0, -G), (0.0, 0.0, 0.0), (pd, 0.0, 0.0), (0.0, 0.0, -h))
    assert f == pytest.approx((0.0, h * pd, -G), abs=1e-15)


@pytest.mark.parametrize("cls", [GyroHorizon, CompiledGyroHorizon])
def test_instrument_feels_the_lever_arm(cls):
    # level, the rates differenced over the step: p goes 0 -> p_dot dt, so w_dot = p_dot and the
    # vanes' apparent vertical leans by atan2(h p_dot, g - (p_dot dt)^2 h) (tolerance 1e-14 rad)
    pd, h, dt = 1.5, 0.83, 0.01
    gh = cls(HorizonParams(position_m=(0.0, 0.0, -h)))
    gh.step(0.0, 0.0, 0.0, 0.0, -G, 0.0, 0.0, body_rates_rad_s=(0.0, 0.0, 0.0))
    out = gh.step(dt, 0.0, 0.0, 0.0, -G, 0.0, 0.0, body_rates_rad_s=(pd * dt, 0.0, 0.0))
    want = math.atan2(h * pd, G - (pd * dt) ** 2 * h)
    assert out.apparent_vertical_tilt_rad == pytest.approx(want, abs=1e-14), (
        out.apparent_vertical_tilt_rad,
        want,
    )
    # given explicitly, the angular acceleration is used as it is
    gh = cls(HorizonParams(position_m=(0.0, 0.0, -h)))
    out = gh.step(0.0, 0.0, 0.0, 0.0, -G, 0.0, 0.0, body_accel_rad_s2=(pd, 0.0, 0.0))
    assert out.apparent_vertical_tilt_rad == pytest.approx(math.atan2(h * pd, G), abs=1e-14)


def test_compiled_equals_reference_with_location():
    # the location option on the kernel: equal to the reference to 1e-12 rad over a 25 deg roll-in
    params = HorizonParams(position_m=A5M4_PANEL_M)
    spec = RampSpec(c_rad_s2=0.05, case="a", bank_deg=25.0, duration_s=20.0)
    ref, fast = GyroHorizon(params), make_instrument(params)
    worst = 0.0
    for k, s in enumerate(samples(spec)):
        a = step_instrument(ref, k, spec.dt_s, s)
        b = step_instrument(fast, k, spec.dt_s, s)
        worst = max(worst, *(abs(x - y) for x, y in zip(a[:8], b[:8])))
        assert a.regime == b.regime
    assert worst <= 1e-12, worst


def test_location_changes_the_roll_in_and_replay_reproduces_it(tmp_path):
    spec = RampSpec(c_rad_s2=0.05, case="a", bank_deg=25.0, duration_s=8.0)
    base = run_ramp(spec)
    p = HorizonParams(position_m=A5M4_PANEL_M)
    moved = run_ramp(spec, p, log_path=tmp_path / "panel.mcap")
    assert moved.E_1s_rad != base.E_1s_rad
    r = replay(tmp_path / "panel.mcap")
    assert r.params == p and r.max_abs_diff_rad == 0.0


@pytest.mark.parametrize("cls", [GyroHorizon, CompiledGyroHorizon])
def test_earth_rate_at_a_latitude(cls):
    # at rest, heading north, no erection: the frame turns with the Earth, W (cos L north, sin L up);
    # the spin axis stays in inertial space, so its tilt from the local vertical obeys Rodrigues with
    # n_z = sin L, and starts growing at W cos L (7.292e-5 cos L rad/s, horizontal)
    lat = math.radians(35.7)
    gh = cls(HorizonParams(eps_per_s=0.0, inertial_rotation=True, latitude_rad=lat))
    dt, n = 0.5, 4000
    out = gh.step(0.0, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
    for k in range(1, n + 1):
        out = gh.step(dt, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
        if k == 20:  # 10 s: tilt = W cos L t to first order (tolerance 1e-9 rad)
            assert out.tilt_rad == pytest.approx(EARTH_RATE_RAD_S * math.cos(lat) * 10.0, abs=1e-9)
            assert out.tilt_x_rad < 0  # the vertical turns east with the Earth: the gyro leans west
    theta = EARTH_RATE_RAD_S * dt * n
    want = math.acos(math.cos(theta) + (1.0 - math.cos(theta)) * math.sin(lat) ** 2)
    assert out.tilt_rad == pytest.approx(want, abs=1e-10), (out.tilt_rad, want)


def test_transport_rate_flying_north_on_the_equator():
    # northward at V on the equator: the level frame pitches about the east axis at -V / (R_M + h),
    # R_M = a (1 - e^2); the Earth rate lies along north (forward); nothing vertical
    v, h = 83.3, 2000.0
    right, fwd, up = frame_rate(0.0, 0.0, v, h)
    assert right == pytest.approx(-v / (WGS84_A_M * (1 - WGS84_E2) + h), rel=1e-12)
    assert fwd == pytest.approx(EARTH_RATE_RAD_S, rel=1e-12)
    assert up == pytest.approx(0.0, abs=1e-20)


def test_compiled_equals_reference_with_inertial_rotation_and_location():
    # both options at once over a 25 deg roll-in and a minute of turn: equal to 1e-12 rad
    params = HorizonParams(position_m=A5M4_PANEL_M, inertial_rotation=True, latitude_rad=math.radians(35.68))
    spec = RampSpec(c_rad_s2=0.05, case="b", bank_deg=25.0, duration_s=60.0)
    ref, fast = GyroHorizon(params), make_instrument(params)
    if COMPILED:
        assert isinstance(fast, CompiledGyroHorizon)
    worst = 0.0
    for k, s in enumerate(samples(spec)):
        a = step_instrument(ref, k, spec.dt_s, s)
        b = step_instrument(fast, k, spec.dt_s, s)
        worst = max(worst, *(abs(x - y) for x, y in zip(a[:8], b[:8])))
        assert a.regime == b.regime
    assert worst <= 1e-12, worst
    # and the option moves the result (it is not a no-op)
    off = GyroHorizon(HorizonParams(position_m=A5M4_PANEL_M))
    for k, s in enumerate(samples(spec)):
        c = step_instrument(off, k, spec.dt_s, s)
    assert abs(c.tilt_rad - a.tilt_rad) > 1e-5


def test_batch_replay_refuses_the_options():
    from horizon_plugin.instrument.batch import replay_batch

    with pytest.raises(ValueError, match=r"paper.s instrument and its compensating tilt only"):
        replay_batch(None, [HorizonParams(inertial_rotation=True)])  # type: ignore[arg-type]


# -- 3. rotor and air supply --------------------------------------------------------------------


@pytest.mark.parametrize("cls", [GyroHorizon, CompiledGyroHorizon])
def test_rotor_spin_up_after_engine_start(cls):
    # a cold start at normal suction: the speed is 1 - exp(-t / tau_up) (first order, exact per
    # step), to 1e-12; the gyro holds no vertical (tumbled) until the speed passes the threshold,
    # at t = tau_up ln 2 for a threshold of 1/2
    p = HorizonParams(rotor_model=True, initial_rotor_speed_frac=0.0)
    gh = cls(p)
    dt = 0.5
    gh.step(0.0, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
    t_on = p.spin_up_time_s * math.log(2.0)
    for k in range(1, 241):
        out = gh.step(dt, 0.0, 0.0, 0.0, -G, 0.0, 0.0)
        assert out.tumbled == (k * dt < t_on - 1e-9), k * dt
    assert gh.rotor_speed_frac == pytest.approx(1.0 - math.exp(-120.0 / p.spin_up_time_s), abs=1e-12)


@pytest.mark.parametrize("cls", [GyroHorizon, CompiledGyroHorizon])
def test_rotor_run_down_after_a_pump_failure(cls):
    # full speed, then no suction: the speed decays as exp(-t / tau_down), there is no erection
    # (no jets), and the gyro holds no vertical after tau_down ln 2; caging clears the flag at any speed
    p = HorizonParams(rotor_model=True)
    gh = cls(p)
    dt = 1.0
    gh.step(0.0, 0.0, 0.0, 0.0, -G, 0.0, 0.0, suction_inhg=0.0)
    t_off = p.run_down_time_s * math.log(2.0)
    for k in range(1, 301):
        out = gh.step(dt, 0.0, 0.0, 0.0, -G, 0.0, 0.0, suction_inhg=0.0)
        assert out.tumbled == (k * dt > t_off), k * dt
    assert gh.rotor_speed_frac == pytest.approx(math.exp(-300.0 / p.run_down_time_s), abs=1e-12)
    n = gh.rotor_speed_frac
    gh.reset()
    assert not gh.tumbled and gh.rotor_speed_frac == n


def test_rotor_erection_is_jet_torque_over_angular_momentum():
    from horizon_plugin.instrument.mounting import rotor_erection

    eps = 1.0 / 12.0
    assert rotor_erection(eps, 1.0, 1.0, 0.5) == eps  # normal suction, full speed: the paper's eps
    assert rotor_erection(eps, 1.0, 0.8, 0.5) == pytest.approx(eps / 0.8, rel=1e-15)  # slow rotor: faster
    assert rotor_erection(eps, 0.0, 0.9, 0.5) == 0.0  # no suction, no jets
    assert rotor_erection(eps, 1.0, 0.4, 0.5) == 0.0  # too slow: no vertical held


def test_rotor_at_normal_suction_reproduces_the_paper_and_the_kernel_equals_the_reference():
    # at normal suction and full speed the rotor option is the paper's instrument exactly; a cold
    # start over a roll-in differs, and the compiled step equals the reference to 1e-12 rad
    spec = RampSpec(c_rad_s2=0.05, case="a", bank_deg=25.0, duration_s=30.0)
    paper = GyroHorizon(HorizonParams())
    normal = GyroHorizon(HorizonParams(rotor_model=True))
    cold = HorizonParams(rotor_model=True, initial_rotor_speed_frac=0.6, spin_up_time_s=20.0)
    ref, fast = GyroHorizon(cold), make_instrument(cold)
    worst = 0.0
    for k, s in enumerate(samples(spec)):
        a = step_instrument(paper, k, spec.dt_s, s)
        assert step_instrument(normal, k, spec.dt_s, s) == a
        b = step_instrument(ref, k, spec.dt_s, s)
        c = step_instrument(fast, k, spec.dt_s, s)
        worst = max(worst, *(abs(x - y) for x, y in zip(b[:8], c[:8])))
        assert b.regime == c.regime and b.tumbled == c.tumbled
    assert worst <= 1e-12, worst
    assert abs(b.tilt_rad - a.tilt_rad) > 1e-5


# -- 4. compensating tilt -----------------------------------------------------------------------


@pytest.mark.parametrize("cls", [GyroHorizon, CompiledGyroHorizon])
def test_compensating_tilt_turns_the_case_about_the_tilted_axis(cls):
    # no erection (the vanes never feel a vertical: f_min above g) and a steady heading rate w:
    # the case axis, erect at the start, turns about R_x(delta) z = (0, -sin delta, cos delta) by
    # w t, so cos(tilt) = cos(w t) + (1 - cos w t) cos^2(delta) (Rodrigues); RK4 at w dt = 5e-4
    # rad a step is exact to rounding over the run (1e-12 rad)
    delta = math.radians(4.5)
    w = 0.06
    gh = cls(HorizonParams(compensating_tilt_rad=delta, min_specific_force_m_s2=50.0))
    dt = 1.0 / 120.0
    gh.step(0.0, w, 0.0, 0.0, -G, 0.0, 0.0)
    for k in range(1, 3601):
        out = gh.step(dt, w, 0.0, 0.0, -G, 0.0, 0.0)
        if k % 600 == 0:
            th = w * k * dt
            expected = math.acos(math.cos(th) + (1.0 - math.cos(th)) * math.cos(delta) ** 2)
            assert out.tilt_rad == pytest.approx(expected, abs=1e-12), k
        if k == 60:
            # and its sense: the case axis drifts to the left first (-w delta across the heading,
            # against the lateral erection of a right turn), which Rodrigues' cos alone cannot tell
            assert out.tilt_x_rad < 0.0 and out.tilt_x_rad == pytest.approx(-w * k * dt * delta, rel=0.02)


def test_compensating_tilt_changes_nothing_in_straight_flight_and_is_recorded():
    # with no rotation the pre-tilt has nothing to act on: a level, then pitched, straight flight
    # indicates exactly what the paper's instrument does (the same floating-point operations)
    p = HorizonParams(compensating_tilt_rad=math.radians(4.0))
    assert HorizonParams.from_dict(p.to_dict()) == p and "compensating_tilt_rad" in p.to_dict()
    a, b = GyroHorizon(p), GyroHorizon(HorizonParams())
    for k in range(600):
        pitch = 0.0 if k < 300 else 0.1
        args = (0.0 if k == 0 else 0.01, 0.0, -G * math.sin(pitch), 0.0, -G * math.cos(pitch), 0.0, pitch)
        assert a.step(*args) == b.step(*args)


def test_compiled_equals_reference_with_a_compensating_tilt_both_turns():
    # a 25 deg roll-in and two minutes of turn each way, with the analytic tilt: equal to 1e-12 rad
    from horizon_plugin.analysis.compensation import small_angle_tilt

    p = HorizonParams(compensating_tilt_rad=small_angle_tilt(HorizonParams(), 0.0548))
    for left in (False, True):
        spec = RampSpec(c_rad_s2=0.05, case="b", bank_deg=25.0, duration_s=122.0, left=left)
        ref, fast = GyroHorizon(p), make_instrument(p)
        worst = 0.0
        for k, s in enumerate(samples(spec)):
            a = step_instrument(ref, k, spec.dt_s, s)
            b = step_instrument(fast, k, spec.dt_s, s)
            worst = max(worst, *(abs(x - y) for x, y in zip(a[:8], b[:8])))
            assert a.regime == b.regime
        assert worst <= 1e-12, worst


def test_optimal_tilt_is_the_small_angle_balance_and_cancels_the_turn_error():
    # the model's optimum for the paper's 25 deg turn at 300 km/h against the small-angle balance
    # delta = eps alpha / Omega (docs/instrument_options.md): the two differ by the small-angle
    # approximation only (the apparent vertical 25 deg away, the erection about atan2 angles):
    # within 3 %. With it the largest tilt of the roll-in and 2 minutes of turn falls from the
    # paper instrument's 8.6 deg (PAPER_NOTES: the steady-turn error grows to several degrees)
    # to under a twentieth, and E at 1 s falls too (the roll-in's own error is compensated in part)
    from horizon_plugin.analysis.compensation import optimal_tilt

    r = optimal_tilt()
    omega = 9.8 * math.tan(math.radians(25.0)) / (300.0 / 3.6)
    assert r.turn_rate_rad_s == pytest.approx(omega, rel=1e-12)
    assert r.small_angle_tilt_rad == pytest.approx((1 / 12) * math.radians(3.0) / omega, rel=1e-12)
    assert r.optimal_tilt_rad == pytest.approx(r.small_angle_tilt_rad, rel=0.03)
    assert r.resolution_rad < 1e-4
    assert r.max_tilt_rad < r.max_tilt_uncompensated_rad / 20
    assert r.E_1s_rad < r.E_1s_uncompensated_rad
    # a left turn is compensated by the same forward tilt: its largest tilt is the right turn's
    spec = RampSpec(c_rad_s2=0.05, case="b", bank_deg=25.0, duration_s=122.0, left=True)
    gh = make_instrument(HorizonParams(compensating_tilt_rad=r.optimal_tilt_rad))
    top = max(step_instrument(gh, k, spec.dt_s, s).tilt_rad for k, s in enumerate(samples(spec)))
    assert top == pytest.approx(r.max_tilt_rad, rel=1e-9)
