"""Write cost per step and size per simulated minute of the log, JSON vs CDR per codec, and read speed.

Run: ``.venv/bin/python benchmarks/log_bench.py [--minutes M]``. The steps (a 120 Hz linear ramp and
the instrument's outputs) are computed first; only the writer is timed, into a file in a temporary
folder, best of three.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from horizon_plugin import ramp
from horizon_plugin.instrument import GyroHorizon, HorizonParams
from horizon_plugin.log import LogWriter, read_log
from horizon_plugin.log import writer as log_writer
from horizon_plugin.runner import step_instrument

VARIANTS = (
    ("json (zstd 3)", "json", "zstd", 3),
    ("cdr zstd 1", "cdr", "zstd", 1),
    ("cdr zstd 3", "cdr", "zstd", 3),
    ("cdr zstd 9", "cdr", "zstd", 9),
    ("cdr lz4", "cdr", "lz4", 0),
    ("cdr none", "cdr", "", 0),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--minutes", type=float, default=1.0)
    args = ap.parse_args()
    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=60.0 * args.minutes)
    params = HorizonParams()
    gh = GyroHorizon(params)
    steps = [(k, s, step_instrument(gh, k, spec.dt_s, s)) for k, s in enumerate(ramp.samples(spec))]
    run = ramp.run_description(spec, params)
    print(f"{len(steps)} steps ({args.minutes:g} simulated min at {1 / spec.dt_s:.0f} Hz)")
    print(f"{'variant':16} {'write us/step':>14} {'MB/sim-min':>11} {'read us/step':>13}")
    with tempfile.TemporaryDirectory() as d:
        for name, enc, comp, level in VARIANTS:
            best = float("inf")
            for rep in range(3):
                path = Path(d) / f"{enc}_{comp}_{level}_{rep}.mcap"
                log_writer.ZSTD_LEVEL = level or 3
                t0 = time.perf_counter()
                with LogWriter(path, run, encoding=enc, compression=comp) as w:
                    for k, s, o in steps:
                        w.write_step(k, s, o)
                best = min(best, time.perf_counter() - t0)
            size_mb = path.stat().st_size / 1e6 / args.minutes
            t0 = time.perf_counter()
            read_log(path)
            read_s = time.perf_counter() - t0
            print(
                f"{name:16} {best / len(steps) * 1e6:14.2f} {size_mb:11.3f} {read_s / len(steps) * 1e6:13.2f}"
            )


if __name__ == "__main__":
    main()
