"""The ``horizon report`` command: its options and a short handler.

The handler calls :func:`horizon_plugin.study.rebuild.rebuild_report`; the parser is
:mod:`horizon_plugin.cli.main`'s.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["INTERRUPTED", "add_parsers", "cmd_report"]

#: What an interrupted command left, for its one line (``cli.main``).
INTERRUPTED = {"report": "each page is whole (the old one or the new); the folder's manifest lists them"}


def cmd_report(args: argparse.Namespace) -> int:
    """``horizon report DIR``: the pages and ``report.html`` rebuilt, one line each (or one JSON object)."""
    from horizon_plugin.study.rebuild import rebuild_report

    from .commands import print_json

    res = rebuild_report(args.dir, force=args.force, screenshot=args.screenshot)
    if args.json:
        print_json(res)
        return 0 if res.get("browser", {}).get("ok", True) else 1
    sys.stdout.write(f"wrote {len(res['pages'])} pages; report.html is {res['html_bytes'] / 1e6:.2f} MB\n")
    b = res.get("browser")
    if b is not None:
        sys.stdout.write(
            f"{b['chromium']}: {b['images_loaded']} of {b['images']} images loaded, {len(b['errors'])} page "
            f"errors, {len(b['console'])} console lines; screenshot {b['screenshot']}\n"
        )
        for line in b["errors"] + b["console"]:
            sys.stderr.write(f"horizon report: {line}\n")
        return 0 if b["ok"] else 1
    return 0


def add_parsers(sub: Any) -> None:
    """Add ``report`` to the ``horizon`` parser's subcommands.

    Parameters
    ----------
    sub
        ``build_parser``'s subparsers (``argparse._SubParsersAction``).
    """
    sp = sub.add_parser(
        "report",
        help="rebuild a study's report.md, its pages and report.html from its folder, without flying",
    )
    sp.add_argument("dir", metavar="DIR", help="a folder written by horizon study (its study.json and logs/)")
    sp.add_argument(
        "--screenshot",
        action="store_true",
        help="also open report.html in headless Chromium, check that every image loaded and nothing failed, "
        "and keep report_screenshot.png (exit 1 if the check fails)",
    )
    sp.add_argument(
        "--force",
        action="store_true",
        help="write into the folder even where it holds files of the study's kinds that the study did not "
        "make",
    )
    sp.add_argument("--json", action="store_true", help="print one JSON object on stdout (nothing else)")
    sp.set_defaults(func=cmd_report)
