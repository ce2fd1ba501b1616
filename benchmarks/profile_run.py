"""cProfile of one 60 s coupled run of the 25 deg case-b scenario (``--log``: with MCAP logging)."""

from __future__ import annotations

import cProfile
import pstats
import sys
import tempfile
from pathlib import Path

from horizon_plugin import flight
from horizon_plugin.flight import PROJECT_SCRIPTS_DIR


def main() -> None:
    log = Path(tempfile.mkdtemp()) / "profile.mcap" if "--log" in sys.argv else None
    with flight.Cosim(PROJECT_SCRIPTS_DIR / "turn_entry_25deg_1s_case_b.xml", duration_s=60.0) as c:
        c.load()
        prof = cProfile.Profile()
        prof.enable()
        c.run(log)
        prof.disable()
    pstats.Stats(prof).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
