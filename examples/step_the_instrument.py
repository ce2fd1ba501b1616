"""The gyro horizon in your own loop: the paper's linear-ramp turn entry, E printed at 1 s.

The turn rate grows as mu' = c t at constant speed (the paper's case b, eq. (6): tan(bank) =
V c t / g) in a coordinated level turn, so the instrument's inputs are the heading rate, the
bank and the specific force (0, 0, -g / cos(bank)). Run: ``python step_the_instrument.py``.
"""

import math

from horizon_plugin import GyroHorizon, HorizonParams, regime_name

C_RAD_S2 = 0.04  # the paper's ramp rate of the turn rate
V_M_S = 300.0 / 3.6  # the paper's 300 km/h
G_M_S2 = 9.8
DT_S = 1.0 / 120.0

gyro = GyroHorizon(HorizonParams())  # the paper's eps = 1/12 /s, alpha = 3 deg; erect
for k in range(121):  # t = 0 .. 1 s
    t_s = k * DT_S
    turn_rate_rad_s = C_RAD_S2 * t_s
    bank_rad = math.atan(V_M_S * turn_rate_rad_s / G_M_S2)
    out = gyro.step(
        0.0 if k == 0 else DT_S,  # the first step only evaluates the erect gyro
        turn_rate_rad_s,
        0.0,
        0.0,
        -G_M_S2 / math.cos(bank_rad),  # specific force, body axes forward-right-down
        bank_rad,
        0.0,
    )
print(f"bank at 1 s: {math.degrees(bank_rad):.3f} deg, regime {regime_name(out.regime)}")
print(f"E at 1 s: {out.tilt_rad:.6e} rad")
