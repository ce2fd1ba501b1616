"""The human text of a run's, ramp's or replay's summary (their ``--json`` objects, in words)."""

from __future__ import annotations

import math
from typing import Any

from horizon_plugin.loop.manoeuvres import FlightKind

__all__ = ["run_summary_text"]


def run_summary_text(obj: dict[str, Any]) -> str:
    """The human text of a run's, ramp's or replay's ``--json`` summary (the command line's fields)."""
    head = f"wrote {obj['log']}" if obj.get("log") else "no log written"
    t0 = obj.get("roll_in_start_s")
    has_start = t0 is not None and math.isfinite(t0)
    start = f"roll-in at {t0:.3f} s" if has_start else "no roll-in"
    lines = [f"{head}: {obj['steps']} steps at dt = {obj['dt_s']:.6g} s, {start}"]
    flight = obj.get("flight")
    if flight:
        lines.append(f"  the flight: {FlightKind(**flight).sentence()}")
    if has_start and math.isfinite(obj["E_1s_rad"]):
        lines.append(
            f"  bank at 1 s {obj['bank_at_1s_deg']:.3f} deg, E at 1 s {obj['E_1s_rad']:.4e} rad "
            f"({math.degrees(obj['E_1s_rad']) * 60:.2f} arcmin), max tilt {obj['max_tilt_rad']:.4e} rad "
            f"({math.degrees(obj['max_tilt_rad']):.3f} deg)"
        )
    elif has_start and obj.get("duration_s", math.inf) <= t0:  # e.g. cut short by --duration-s
        lines.append(
            f"  the roll-in at {t0:.3f} s lies beyond the run, which ends at {obj['duration_s']:.3f} s: "
            f"no roll-in was flown, no bank or E at 1 s; max tilt {obj['max_tilt_rad']:.4e} rad"
        )
    elif has_start:
        lines.append(f"  the run ended before 1 s after the roll-in; max tilt {obj['max_tilt_rad']:.4e} rad")
    fig = obj.get("figures")
    if fig:
        lines.append(
            f"  over the flight: largest roll error {math.degrees(fig['max_abs_roll_error_rad']):+.3f} deg "
            f"at {fig['max_abs_roll_error_at_s']:.2f} s, pitch error "
            f"{math.degrees(fig['max_abs_pitch_error_rad']):+.3f} deg at "
            f"{fig['max_abs_pitch_error_at_s']:.2f} s, tilt {math.degrees(fig['max_tilt_rad']):.3f} deg at "
            f"{fig['max_tilt_at_s']:.2f} s"
            + (
                f"; the gyro tumbled at {fig['tumbled_at_s']:.2f} s"
                if fig.get("tumbled_at_s") is not None
                else ""
            )
        )
    settle = obj.get("settle")
    if settle and settle.get("checked") and settle.get("settled"):
        lines.append(
            f"  settled before the manoeuvre (speed {settle['speed_change_m_s'] * 3.6:+.2f} km/h, height "
            f"{settle['height_change_m']:+.2f} m, gyro tilt {math.degrees(settle['tilt_at_start_rad']):.4f} "
            "deg)"
        )
    for w in obj.get("warnings", []):
        lines.append(f"  warning: {w}")
    if "max_abs_diff_rad" in obj:
        lines.append(
            f"  max |new - logged| indication: {obj['max_abs_diff_rad']:.3e} rad"
            + (" (bit for bit)" if obj["max_abs_diff_rad"] == 0.0 else "")
        )
    return "\n".join(lines) + "\n"
