"""The ``horizon`` commands on logs, without flying: ``info``, ``replay``, ``import``, ``recover``.

Each takes the parsed command line, calls the library, prints, returns the exit status
(:mod:`horizon_plugin.cli.commands` holds the others and the shared printing).
"""

from __future__ import annotations

import argparse
import sys

from horizon_plugin.core.outputs import log_out

from .commands import emit, instrument_params, print_json
from .instrument_args import instrument_choice

__all__ = ["cmd_import", "cmd_info", "cmd_recover", "cmd_replay"]


def cmd_info(args: argparse.Namespace) -> int:
    """``horizon info``: what a log holds."""
    from horizon_plugin.analysis import info

    d = info.describe(args.log)
    emit(args.json, d, lambda: info.to_text(d))
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    """``horizon replay``: re-run the instrument on a log's recorded inputs (its own or other parameters)."""
    from horizon_plugin.analysis.replay import replay
    from horizon_plugin.report.run_text import run_summary_text

    out = log_out(args.out, args.force) if args.out else None
    choice = instrument_choice(args)
    choice.require_resolved("replay")
    res = replay(args.log, out_path=out, adjust=choice.params)
    obj = res.to_dict()
    if args.json:
        print_json(obj)
    else:
        sys.stdout.write(run_summary_text(obj))
        if not res.same_params:
            sys.stdout.write(
                "  with other parameters than the log's: the difference is how far the indication moved\n"
            )
    return 0


def cmd_import(args: argparse.Namespace) -> int:
    """``horizon import``: a recorded flight (PX4 ULog, ROS 2 MCAP) through the instrument, as a log."""
    from horizon_plugin.importers import import_flight, summary_text

    out = log_out(args.out, args.force)
    res = import_flight(
        args.file,
        out,
        instrument_params(args),
        rate_hz=args.rate_hz,
        segment=args.segment,
        heading_rate=args.heading_rate,
        imu_topic=args.imu_topic,
        attitude_topic=args.attitude_topic,
        px4_imu=args.px4_imu,
        max_steps=args.max_steps,
        max_file_bytes=getattr(args, "max_file_bytes", None),
    )
    emit(args.json, res.to_dict(), lambda: summary_text(res))
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    """``horizon recover``: a valid log of everything before a truncation."""
    from horizon_plugin.log import recover

    out = log_out(args.out, args.force)
    rep = recover(args.log, out, force=args.force)
    state = "was complete" if rep.was_complete else f"was cut ({rep.error})"
    msg = f"{args.log} {state}: saved {rep.messages} messages up to t = {rep.last_time_s:.3f} s into {out}\n"
    if args.json:
        print_json(
            {
                "log": str(out),
                "messages": rep.messages,
                "last_time_s": rep.last_time_s,
                "was_complete": rep.was_complete,
                "error": rep.error,
            }
        )
    else:
        sys.stdout.write(msg)
    return 0
