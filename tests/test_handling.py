"""The aircraft handles like an aircraft of its class (aircraft/README.md's validation table)."""

from __future__ import annotations

from helpers import tool

handling = tool("handling")


def test_roll_rate_like_a_1930s_fighter():
    # Full aileron at 300 km/h: 1930s fighters rolled at roughly 60-120 deg/s; the scenarios need
    # 25 deg within 1 s, i.e. well under full authority.
    p, t30 = handling.roll_rate()
    assert 60.0 < p < 140.0
    assert t30 < 1.0


def test_stall_speed_and_clmax():
    # CLmax of the lift table is 1.36 (+ elevator and pitch-rate lift); the 1-g stall at 2,000 m with
    # W = 1,594 kg, S = 17.8 m^2 follows as Vs = sqrt(2 W / (rho S CLmax)) ~ 36 m/s = 130 km/h TAS.
    vs, clmax = handling.stall()
    assert 1.2 < clmax < 1.5
    assert 115.0 < vs < 150.0


def test_dutch_roll_is_damped():
    period, zeta = handling.dutch_roll()
    assert 1.0 < period < 4.0
    assert zeta > 0.1
