"""One sweep point run: its script rewritten for its parameters, flown or ramped, and measured."""

from __future__ import annotations

import math
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from horizon_plugin.core import interrupts
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import HorizonError

from .sweep_config import Point

__all__ = ["run_point"]


def _scenario_copy(params: dict[str, Any], work: Path, root: Path | None = None) -> Path:
    """The point's script: its roll-in command, ramp time, mode, speed and altitude rewritten."""
    from horizon_plugin.flight import initialization_file_for, read_script_tree

    src = Path(params["script"])
    tree = read_script_tree(src)
    sign = -1.0 if params["left"] else 1.0
    for s in tree.getroot().iter("set"):
        name = s.get("name")
        if name == P.AP_BANK_CMD.name and s.get("value") not in (None, "0"):
            s.set("value", repr(sign * float(params["bank_deg"])))
            if s.get("action") == "FG_RAMP":
                s.set("tc", repr(0.5 * float(params["roll_in_time_s"])))
        if name == P.AP_MODE_CASE_A.name:
            s.set("value", "1" if params["case"] == "a" else "0")
    use = tree.getroot().find("use")
    init_src = initialization_file_for(src, root)
    if init_src is not None and use is not None:
        # the point's own initialization file, beside its script copy under a name no aircraft
        # folder holds (the aircraft's folder is searched first)
        itree = ET.parse(init_src)
        vt = itree.getroot().find("vt")
        if vt is not None:
            vt.set("unit", "FT/SEC")
            vt.text = f" {float(params['speed_kmh']) / 3.6 / 0.3048!r} "
        alt = itree.getroot().find("altitude")
        if alt is not None and params.get("altitude_m") is not None:
            alt.set("unit", "M")
            alt.text = f" {float(params['altitude_m'])!r} "
        point_init = f"{init_src.stem}_sweep_point"
        itree.write(work / f"{point_init}.xml")
        use.set("initialize", point_init)
    out = work / src.name
    tree.write(out)
    return out


def run_point(params: dict[str, Any], log_dir: str | None = None, root: str | None = None) -> dict[str, Any]:
    """One point, start to finish: returns its metrics, or its error (never raises for a bad point).

    Parameters
    ----------
    params
        The point's parameters (a config row).
    log_dir
        Keep the point's log in this folder (``--keep-logs``); else it is temporary.
    root
        A user's JSBSim root for the point's aircraft and initialization file.

    Returns
    -------
    dict
        ``status`` (``ok`` or ``failed``), the metrics or the ``error``.
    """
    from horizon_plugin.analysis.metrics import ANALYSIS_TOPICS, run_metrics, series
    from horizon_plugin.instrument.gyro import HorizonParams
    from horizon_plugin.log import read_log

    pid = Point(0, params).id
    out: dict[str, Any] = {"status": "failed", "error": None}
    with interrupts.task(), tempfile.TemporaryDirectory(prefix="horizon-sweep-") as tmp:
        work = Path(tmp)
        log = (Path(log_dir) / f"{pid}.mcap") if log_dir else work / f"{pid}.mcap"
        try:
            inst = HorizonParams(
                eps_per_s=float(params["eps_per_s"]), alpha_rad=math.radians(params["alpha_deg"])
            )
            if params["kind"] == "ramp":
                from horizon_plugin.analysis.runs import log_ramp
                from horizon_plugin.paper import model as paper
                from horizon_plugin.paper.ramp import RampSpec

                c = paper.c_for_bank(
                    params["bank_deg"], params["roll_in_time_s"], params["case"], params["speed_kmh"] / 3.6
                )
                spec = RampSpec(
                    c,
                    params["case"],
                    float(params["bank_deg"]),
                    float(params["duration_s"]),
                    left=bool(params["left"]),
                    v_m_s=params["speed_kmh"] / 3.6,
                )
                log_ramp(spec, inst, log)
            else:
                from horizon_plugin.analysis.runs import run_script

                root_dir = Path(root) if root is not None else None
                script = _scenario_copy(params, work, root_dir)
                run_script(
                    script,
                    log,
                    aircraft=params["aircraft"],
                    params=inst,
                    duration_s=float(params["duration_s"]),
                    root=root_dir,
                )
            flown = series(read_log(log, topics=ANALYSIS_TOPICS))
            m = run_metrics(flown)
            out.update(
                status="ok",
                bank_at_1s_deg=m.bank_at_1s_deg,
                E_1s_rad=m.E_1s_rad,
                E_10s_rad=m.E_10s_rad,
                tilt_180_rad=m.tilt_after_turn_rad.get("180", math.nan),
                max_tilt_rad=m.max_tilt_rad,
                peak_roll_error_deg=m.peak_roll_error_deg,
                peak_pitch_error_deg=m.peak_pitch_error_deg,
                steps=len(flown.t_s) - 1,
                log=str(log) if log_dir else None,
            )
        except HorizonError as exc:
            out["error"] = str(exc)
        except Exception as exc:  # a point must never stop the sweep
            out["error"] = f"{type(exc).__name__}: {exc}"
    return out
