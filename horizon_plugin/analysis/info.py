"""What a log holds: channels, counts, duration, rate, metadata and the roll-in summary."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.outputs import printable
from horizon_plugin.instrument.gyro import regime_name
from horizon_plugin.log import NS_PER_S, TOPIC_FDM, TOPIC_HORIZON, read_log
from horizon_plugin.loop.runner import summarize

__all__ = ["describe", "to_text"]


def describe(path: str | Path) -> dict[str, Any]:
    """A JSON-ready description of a log (raises a one-line error for a damaged one).

    Parameters
    ----------
    path
        The MCAP log.

    Returns
    -------
    dict
        The log's size and status, its channels (messages, rate in Hz), duration and step in s,
        attachments, metadata and the roll-in summary (bank and E at 1 s, max tilt, max roll and
        pitch errors in deg, whether it tumbled, the regime history).
    """
    log = read_log(path, topics=(TOPIC_FDM, TOPIC_HORIZON))
    fdm = log.topic(TOPIC_FDM)
    hor = log.topic(TOPIC_HORIZON)
    channels = []
    for topic, count in sorted(log.message_counts.items()):
        times = log.log_time_ns.get(topic)
        dur = float(times[-1] - times[0]) / NS_PER_S if times is not None and times.size > 1 else 0.0
        channels.append(
            {"topic": topic, "messages": count, "rate_hz": count / (dur + log.dt_s) if dur > 0 else math.nan}
        )
    t = fdm["t_s"]
    summary = summarize(t, fdm["roll_rad"], hor["tilt_rad"], log.dt_s, log.roll_in_start_s)
    regimes = hor["regime"]
    history = []
    if regimes.size:
        change = np.flatnonzero(regimes[1:] != regimes[:-1]) + 1
        starts = np.concatenate([[0], change])
        history = [{"regime": regime_name(int(regimes[i])), "t_s": float(t[i])} for i in starts]
    return {
        "log": str(path),
        "size_bytes": Path(path).stat().st_size,
        "status": log.status,
        "source": log.run.get("source"),
        "channels": channels,
        "messages": int(sum(log.message_counts.values())),
        "duration_s": float(t[-1] - t[0]) if t.size else 0.0,
        "dt_s": log.dt_s,
        "attachments": sorted(log.attachments),
        "metadata": log.metadata,
        "unverified": list(log.unverified),
        "summary": {
            **summary.to_dict(),
            "max_abs_roll_error_deg": math.degrees(float(np.max(np.abs(hor["roll_error_rad"])))),
            "max_abs_pitch_error_deg": math.degrees(float(np.max(np.abs(hor["pitch_error_rad"])))),
            "tumbled": bool(np.any(hor["tumbled"])),
            "regime_history": history[:50],
        },
    }


def to_text(d: dict[str, Any]) -> str:
    """The description of a log as text for a terminal.

    Parameters
    ----------
    d
        What :func:`describe` returned.

    Returns
    -------
    str
        Lines ending in a newline: the channels, attachments, metadata and the roll-in summary. Every
        string the log holds is printed with its control characters escaped
        (:func:`~horizon_plugin.core.outputs.printable`):
        a log's metadata cannot set the terminal's title or clear its screen.
    """
    s = d["summary"]
    p = printable
    lines = [
        f"{p(d['log'])}: {p(d['source'])} log, {p(d['status'])}, {d['duration_s']:.3f} s at dt = "
        f"{d['dt_s']:.6g} s, {d['messages']} messages, {d['size_bytes'] / 1e6:.2f} MB",
        "channels:",
    ]
    for ch in d["channels"]:
        lines.append(f"  {p(ch['topic']):<10} {ch['messages']:>8} messages  {ch['rate_hz']:8.2f} Hz")
    lines.append("attachments: " + ", ".join(p(a) for a in d["attachments"]))
    for what in d.get("unverified", []):
        lines.append(f"not verified: {p(what)}")
    lines.append("metadata:")
    for k, v in d["metadata"].items():
        lines.append(f"  {p(k)}: {p(v)}")
    lines.append(f"roll-in (start at {s['roll_in_start_s']:.3f} s):")
    lines.append(f"  bank at 1 s        {s['bank_at_1s_deg']:.3f} deg")
    lines.append(
        f"  E at 1 s           {s['E_1s_rad']:.4e} rad ({math.degrees(s['E_1s_rad']) * 60:.2f} arcmin)"
    )
    lines.append(
        f"  max tilt           {s['max_tilt_rad']:.4e} rad ({math.degrees(s['max_tilt_rad']):.3f} deg)"
    )
    lines.append(f"  max |roll error|   {s['max_abs_roll_error_deg']:.3f} deg")
    lines.append(f"  max |pitch error|  {s['max_abs_pitch_error_deg']:.3f} deg")
    lines.append(f"  tumbled            {s['tumbled']}")
    hist = ", ".join(f"{p(h['regime'])}@{h['t_s']:.2f}s" for h in s["regime_history"][:12])
    lines.append(f"  regimes            {hist}")
    return "\n".join(lines) + "\n"
