"""The gyro horizon attached to your own JSBSim FDM: a stock script flown, a log written.

JSBSim's Cessna 172 script ``c1723.xml`` takes off, climbs and turns onto a new heading under
its autopilot; the horizon is stepped once a frame, publishes ``instrumentation/gyro-horizon/*``
into the property tree and logs every step. Run: ``python attach_to_jsbsim.py [LOG]``.
"""

import math
import sys

import jsbsim

from horizon_plugin import attach

log_path = sys.argv[1] if len(sys.argv) > 1 else "c1723_horizon.mcap"
fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
fdm.set_debug_level(0)
fdm.load_script("scripts/c1723.xml")
fdm.run_ic()

worst_rad, worst_t_s = 0.0, 0.0
with attach(fdm, log=log_path) as horizon:
    horizon.step()  # the initial condition: the gyro starts erect
    while fdm.run():
        out = horizon.step()
        if abs(out.roll_error_rad) > worst_rad:
            worst_rad, worst_t_s = abs(out.roll_error_rad), horizon.sample.t_s
    shown_deg = fdm["instrumentation/gyro-horizon/indicated-roll-deg"]

print(f"flown: {fdm.get_sim_time():.1f} s, log {log_path}")
print(
    f"indicated roll at the end: {shown_deg:.3f} deg (true {math.degrees(fdm['attitude/phi-rad']):.3f} deg)"
)
print(f"largest roll error: {math.degrees(worst_rad):.4f} deg at t = {worst_t_s:.3f} s")
