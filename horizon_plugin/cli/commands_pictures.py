"""The ``horizon frames`` and ``horizon animate`` commands: their options and short handlers.

Each handler calls :mod:`horizon_plugin.figures.pictures`; the parser is :mod:`horizon_plugin.cli.main`'s.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

__all__ = ["INTERRUPTED", "add_parsers", "cmd_animate", "cmd_frames"]

#: What an interrupted command left, for its one line (``cli.main``).
INTERRUPTED = {
    "frames": "the frames written before it are whole; no partial file is left",
    "animate": "nothing written (no partial file is left)",
}


def cmd_frames(args: argparse.Namespace) -> int:
    """``horizon frames LOG [--at LIST] --out DIR``: one PNG per instant, one line each."""
    from horizon_plugin.figures.pictures import frames

    res = frames(args.log, args.at, args.out, args.force, args.max_frames)
    for path, r in zip(res.files, res.readings):
        sys.stdout.write(
            f"wrote {path}: t = {r.t_s:.3f} s, bank indicated {math.degrees(r.indicated_roll_rad):.2f} deg, "
            f"true {math.degrees(r.true_roll_rad):.2f} deg, error {math.degrees(r.roll_error_rad):+.2f} deg\n"
        )
    for inst in res.skipped:
        sys.stdout.write(f"  {inst.text}: not reached by this flight, not drawn\n")
    return 0


def cmd_animate(args: argparse.Namespace) -> int:
    """``horizon animate LOG --out FILE``: the animation, then one line of what it holds."""
    from horizon_plugin.figures.pictures import animate

    res = animate(
        args.log, args.out, args.fps, args.speed, args.start_s, args.end_s, args.max_frames, args.force
    )
    sys.stdout.write(
        f"wrote {res.path}: {res.frames} frames at {res.fps} fps ({res.playback_s:.1f} s), t = "
        f"{res.start_s:.2f} to {res.end_s:.2f} s of {args.log} at {res.speed:g}x, "
        f"{res.size_bytes / 1e6:.2f} MB in {res.wall_s:.1f} s\n"
    )
    return 0


def add_parsers(sub: Any) -> None:
    """Add ``frames`` and ``animate`` to the ``horizon`` parser's subcommands.

    Parameters
    ----------
    sub
        ``build_parser``'s subparsers (``argparse._SubParsersAction``).
    """
    from horizon_plugin.figures.pictures import DEFAULT_AT, MAX_FRAMES

    sp = sub.add_parser(
        "frames", help="the attitude indicator at chosen instants, indicated beside true (PNG)"
    )
    sp.add_argument("log", metavar="LOG", help="an MCAP log of this project")
    sp.add_argument(
        "--at",
        metavar="LIST",
        help="comma-separated instants: 1s (s after the roll-in start), 90deg (heading change since "
        "the roll-in), rollout (bank back under 5 deg), or a time t in s such as 12.5; an instant "
        f"the flight never reaches is refused (default {DEFAULT_AT}, skipping those not reached)",
    )
    sp.add_argument("--out", required=True, metavar="DIR", help="folder for <log stem>_<instant>.png")
    sp.add_argument("--force", action="store_true", help="replace existing frames of the same names")
    sp.add_argument(
        "--max-frames", type=int, metavar="N", help=f"refuse more than N instants (default {MAX_FRAMES:,})"
    )
    sp.set_defaults(func=cmd_frames)

    sp = sub.add_parser("animate", help="an animation of both faces with the time, bank and error (GIF, MP4)")
    sp.add_argument("log", metavar="LOG", help="an MCAP log of this project")
    sp.add_argument(
        "--out", required=True, metavar="FILE", help="a .gif (Pillow) or .mp4 (needs ffmpeg on PATH)"
    )
    sp.add_argument(
        "--speed", type=float, default=1.0, metavar="X", help="simulated s per s of playback (default 1)"
    )
    sp.add_argument(
        "--fps",
        type=int,
        default=10,
        metavar="N",
        help="frames per second (default 10; a GIF's frame time is whole 10 ms: 10, 20, 25, 50 keep it "
        "exact)",
    )
    sp.add_argument("--start-s", type=float, metavar="A", help="first log time shown, s (default the start)")
    sp.add_argument("--end-s", type=float, metavar="B", help="last log time shown, s (default the end)")
    sp.add_argument(
        "--max-frames", type=int, metavar="N", help=f"refuse more than N frames (default {MAX_FRAMES:,})"
    )
    sp.add_argument("--force", action="store_true", help="replace an existing file at --out")
    sp.set_defaults(func=cmd_animate)
