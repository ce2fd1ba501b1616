"""Write cost per step and size per simulated minute of the log, per encoding and codec, and read speed.

Run: ``.venv/bin/python benchmarks/log_bench.py [--minutes M]``. A real JSBSim flight (the 25 deg
case-b roll-in and its turn) is flown first, everything kept; only the writer is timed, into a file
in a temporary folder, best of three. ``block`` writes the flight as the co-simulation's compiled
producer does (one simulated second of rows at a time, ``LogWriter.write_block``), ``step`` a
one-row block at a time (as ``horizon_plugin.flight.attach`` logs a user's frames).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from horizon_plugin import flight
from horizon_plugin.log import LogWriter, read_log
from horizon_plugin.log import writer as log_writer

VARIANTS = (
    ("json zstd 3, step", "json", "zstd", 3, False),
    ("cdr zstd 3, step", "cdr", "zstd", 3, False),
    ("cdr zstd -1, block", "cdr", "zstd", -1, True),
    ("cdr zstd 1, block", "cdr", "zstd", 1, True),
    ("cdr zstd 3, block", "cdr", "zstd", 3, True),
    ("cdr zstd 9, block", "cdr", "zstd", 9, True),
    ("cdr lz4, block", "cdr", "lz4", 0, True),
    ("cdr none, block", "cdr", "", 0, True),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--minutes", type=float, default=1.0)
    args = ap.parse_args()
    script = flight.PROJECT_SCRIPTS_DIR / "turn_entry_25deg_1s_case_b.xml"
    with flight.Cosim(script, duration_s=60.0 * args.minutes) as c:
        res = c.run(None, keep_all=True)
    col = res.collector
    assert col is not None
    rows = col.rows
    per_block = int(round(1.0 / res.summary.dt_s))
    n = len(rows)
    print(f"{n} steps ({args.minutes:g} simulated min at {per_block} Hz, JSBSim)")
    print(f"{'variant':20} {'write us/step':>14} {'MB/sim-min':>11} {'read us/step':>13}")
    default_level = log_writer.ZSTD_LEVEL
    with tempfile.TemporaryDirectory() as d:
        for name, enc, comp, level, block in VARIANTS:
            best = float("inf")
            for rep in range(3):
                path = Path(d) / f"{enc}_{comp}_{level}_{block}_{rep}.mcap"
                log_writer.ZSTD_LEVEL = level or default_level
                t0 = time.perf_counter()
                with LogWriter(path, res.run, encoding=enc, compression=comp) as w:
                    if block:
                        for k in range(0, n, per_block):
                            w.write_block(k, rows[k : k + per_block])
                    else:
                        for k in range(n):
                            w.write_block(k, rows[k : k + 1])
                best = min(best, time.perf_counter() - t0)
            log_writer.ZSTD_LEVEL = default_level
            size_mb = path.stat().st_size / 1e6 / args.minutes
            t0 = time.perf_counter()
            read_log(path)
            read_s = time.perf_counter() - t0
            print(f"{name:20} {best / n * 1e6:14.2f} {size_mb:11.3f} {read_s / n * 1e6:13.2f}")


if __name__ == "__main__":
    main()
