"""The step against oracles independent of its code: scipy in 3-D, the paper's tables, a fixed point.

None of these reads the step's equations (``instrument/step.py`` and below): the 3-D oracle is
written here from the paper's description (the spin axis carried round by the frame turning at
the heading rate, and erected toward the apparent vertical about each housing axis at ``eps``
times the angle, saturating at ``eps * alpha``) and integrated by scipy's ``solve_ivp`` (DOP853,
``rtol = atol = 1e-12``); the published values are the paper's Tables 2-4 as printed
(``horizon_plugin/data/paper_tables.csv``); the fixed point is the root of the oracle's rate.
"""

from __future__ import annotations

import csv
import math
from importlib import resources

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams, regime_name
from horizon_plugin.paper import ramp
from horizon_plugin.paper.tables import explain

G_M_S2 = 9.80665
DT_S = 1.0 / 120.0


def oracle_rate(
    s: np.ndarray, w_rad_s: float, vx_rad: float, vy_rad: float, eps: float, alpha: float
) -> np.ndarray:
    """The spin axis's rate from the paper's description, as rotation vectors added up.

    The frame turns by the heading rate about the vertical; the lateral vanes precess the axis
    about the forward housing axis toward the apparent vertical's lateral angle, the fore-aft
    vanes about the right axis toward its fore-aft angle, each at ``eps`` times the angle, at
    most ``eps * alpha``.
    """
    lateral = np.clip(vx_rad - math.atan2(s[0], s[2]), -alpha, alpha) * eps
    fore_aft = np.clip(vy_rad - math.atan2(s[1], s[2]), -alpha, alpha) * eps
    right, forward, up = np.eye(3)
    omega = w_rad_s * up + lateral * forward - fore_aft * right
    return np.cross(omega, s)


def step_inputs(w_rad_s: float, vx_rad: float, vy_rad: float) -> tuple[float, ...]:
    """A step's inputs for a heading rate and apparent-vertical angles, wings and nose level."""
    # roll = pitch = 0: body (forward, right, down) is the heading frame's (y, x, -z)
    return (w_rad_s, G_M_S2 * math.tan(vy_rad), G_M_S2 * math.tan(vx_rad), -G_M_S2, 0.0, 0.0)


def run_both(
    profile, knots_s: tuple[float, ...], t_end_s: float, params: HorizonParams
) -> tuple[np.ndarray, ...]:
    """The step and the oracle under inputs ``profile(t) -> (w, vx, vy)`` linear between ``knots_s``.

    The knots are sample times, so the step's linear input hold is exact and any difference is the
    step's integration error; the oracle is integrated knot to knot (no input kink inside).
    """
    n = int(round(t_end_s / DT_S))
    gyro = GyroHorizon(params)
    steps = [
        gyro.step(0.0 if k == 0 else DT_S, *step_inputs(*profile(k * DT_S))).spin_axis for k in range(n + 1)
    ]
    t_s = np.arange(n + 1) * DT_S
    ref = [np.array([[0.0, 0.0, 1.0]])]
    t0, s0 = 0.0, np.array([0.0, 0.0, 1.0])
    for b in (*knots_s, t_end_s):
        t_eval = t_s[(t_s > t0 + DT_S / 2) & (t_s <= b + DT_S / 2)]
        sol = solve_ivp(
            lambda t, y: oracle_rate(y, *profile(t), params.eps_per_s, params.alpha_rad),
            (t0, t_eval[-1]),
            s0,
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
            t_eval=t_eval,
        )
        ref.append(sol.y.T)
        t0, s0 = t_eval[-1], sol.y[:, -1]
    return np.array(steps), np.concatenate(ref)


def _turn_entry(t: float) -> tuple[float, float, float]:
    # the heading rate and the apparent vertical ramp to a 25 deg turn in 5 s, with a small
    # fore-aft component that changes sign at 10 s: both vane ports saturate and recover
    phi = math.radians(25.0)
    u = min(t / 5.0, 1.0)
    return (u * G_M_S2 * math.tan(phi) / 76.0, u * phi, 0.02 * (1.0 - t / 10.0) if t < 20.0 else -0.02)


@pytest.mark.parametrize(
    "params",
    [HorizonParams(), HorizonParams(eps_per_s=0.5, alpha_rad=math.radians(10.0))],
    ids=["paper", "fast-wide"],
)
def test_step_follows_the_3d_oracle(params):
    # Tolerance 1e-9 rad over 30 s: RK4 at h = 1/120 s has a local error ~ (w h)^5 / 120 with
    # w <= 0.5 rad/s, ~1e-14 per step, ~1e-11 over 3,600 steps, plus the error of locating each
    # saturation switch by linear interpolation; measured 5e-12 (the oracle's own ~1e-12). With
    # the saturation left out of the oracle the difference is 0.2 rad, with the frame's rotation
    # reversed 0.09 rad.
    steps, ref = run_both(_turn_entry, (5.0, 20.0), 30.0, params)
    err = np.abs(steps - ref).max(axis=1)
    k = int(err.argmax())
    assert err[k] <= 1e-9, f"t = {k * DT_S:.3f} s: step {steps[k]} oracle {ref[k]}"
    tilt = np.arctan2(np.hypot(ref[:, 0], ref[:, 1]), ref[:, 2])
    assert tilt.max() > params.alpha_rad  # a vane port saturated: the switch was exercised


def _paper_rows() -> list[dict[str, str]]:
    with resources.files("horizon_plugin.data").joinpath("paper_tables.csv").open() as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize(("c", "case"), sorted({(float(r["c_rad_s2"]), r["case"]) for r in _paper_rows()}))
def test_step_reproduces_the_papers_tables(c, case):
    # Source: the paper's Tables 2-4 as printed. Tolerance 2 % of the value plus 2e-6 rad: the
    # tables print 2-4 significant figures, and the paper's model is the small-angle one, which
    # differs from the exact geometry by O(tilt^2) ~ 1e-6 relative at these tilts. Rows with a
    # known misprint or inconsistency of the paper itself (paper.tables.explain: Table 2's
    # two-digit row, Tables 3-4 departing from the paper's own series by up to 28 %) are held to
    # 35 % only; the value printed 1e9 too small (misprint 7) is not compared.
    bank = 25.0 if c == 0.05 else 20.0
    spec = ramp.RampSpec(c, case, bank, duration_s=1.5, lead_in_s=0.0)
    gyro = GyroHorizon(HorizonParams())
    outs = [
        gyro.step(
            0.0 if k == 0 else spec.dt_s,
            s.turn_rate_rad_s,
            *s.specific_force_body_m_s2,
            s.roll_rad,
            s.pitch_rad,
        )
        for k, s in enumerate(ramp.samples(spec))
    ]
    rows = [r for r in _paper_rows() if float(r["c_rad_s2"]) == c and r["case"] == case]
    assert rows
    compared = 0
    for r in rows:
        t_s = float(r["t_s"])
        o = outs[int(round(t_s / spec.dt_s))]
        for which, got, want in (
            ("x", o.tilt_x_rad, float(r["x_rad"])),
            ("y", o.tilt_y_rad, float(r["y_rad"])),
        ):
            rel = (got - want) / want if want else 0.0
            why = explain(int(r["table"]), t_s, regime_name(o.regime), which, rel)
            if why is None:
                compared += 1
                assert abs(got - want) <= 0.02 * abs(want) + 2e-6, (r, which, got, want)
            elif not why.startswith("misprint"):  # the paper's own inconsistencies: measured <= 28 %
                assert abs(got - want) <= 0.35 * abs(want) + 2e-6, (r, which, got, want, why)
    assert compared >= (20 if c == 0.04 else 0)


def test_steady_turn_settles_at_the_oracles_fixed_point():
    # Analytic: in a steady turn in regime I (alpha wide, so no port saturates) the spin axis
    # comes to rest where erection balances the frame's rotation: the root of the oracle's rate
    # on the unit sphere, found here without small-angle approximations (brentq on the lateral
    # angle, tolerance 1e-14). The step, after 400 s (eps * t = 33: transients e^-33), must sit
    # there to 1e-9 rad (RK4's error at h = 1/120 s, eps = 1/12 /s, w = 0.17 rad/s).
    params = HorizonParams(alpha_rad=math.radians(60.0))
    phi = math.radians(20.0)
    w = G_M_S2 * math.tan(phi) / 76.0
    eps = params.eps_per_s

    def axis(x: float) -> np.ndarray:
        # for a lateral angle x the fore-aft angle y follows from the rate's z-free component
        # (d sx/dt = 0 with s on the sphere): solve the two in turn
        y = brentq(lambda y: oracle_rate(_unit(x, y), w, phi, 0.0, eps, 10.0)[0], -1.0, 1.0, xtol=1e-15)
        return _unit(x, y)

    x_fp = brentq(lambda x: oracle_rate(axis(x), w, phi, 0.0, eps, 10.0)[1], 0.0, phi, xtol=1e-15)
    s_fp = axis(x_fp)
    assert np.abs(oracle_rate(s_fp, w, phi, 0.0, eps, 10.0)).max() < 1e-12
    gyro = GyroHorizon(params)
    for k in range(int(400 / DT_S) + 1):
        out = gyro.step(0.0 if k == 0 else DT_S, *step_inputs(w, phi, 0.0))
    assert out.regime == 1
    assert np.abs(np.array(out.spin_axis) - s_fp).max() <= 1e-9, (out.spin_axis, s_fp)
    # and the small-angle fixed point of the paper's equations agrees to O(phi^2)
    assert out.tilt_x_rad == pytest.approx(phi * eps**2 / (eps**2 + w**2), rel=0.05)


def _unit(x_rad: float, y_rad: float) -> np.ndarray:
    """The unit vector whose angles are atan2(sx, sz) = x and atan2(sy, sz) = y."""
    v = np.array([math.tan(x_rad), math.tan(y_rad), 1.0])
    return v / np.linalg.norm(v)
