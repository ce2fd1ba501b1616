"""Speed of the batch replay alone: ns per set-step at N = 100 and 10,000, as ``horizon bench`` (f).

The inputs are built as :func:`horizon_plugin.study.bench.run_bench` section (f) builds them: the
bench's flight (the 25 deg case-b turn entry, 120 s of simulated time) flown and logged once,
its first 600 ``/fdm`` samples prepared, and N sets of the bench's parameter sets (``eps`` spread
over 0.5-1.5 of 1/12 per s, ``alpha`` 3 deg). The first call (the batch loop loaded or compiled)
is kept out of the timings; each size reports the median of the repeats and their spread.

    python benchmarks/batch_bench.py [--log FLIGHT.mcap] [--sizes 100,10000] [--repeats 5] [--json]

With ``--log`` an existing log is used instead of flying the bench's flight (``--keep PATH``
keeps the flown log for the next run).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import tempfile
import time
from pathlib import Path

from horizon_plugin.instrument.batch import prepare, replay_batch
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.log import iter_fdm_samples, read_log


def _flown_log(work: Path) -> Path:
    """Fly and log the bench's flight (``bench.script_120s``, 120 s) into ``work``."""
    from horizon_plugin.flight import run_script
    from horizon_plugin.study.bench import script_120s

    path = work / "bench_flight.mcap"
    run_script(script_120s(work), path, duration_s=120.0)
    return path


def _sets(n: int) -> list[HorizonParams]:
    """The bench's N parameter sets (bench.run_bench, section f)."""
    return [
        HorizonParams(eps_per_s=(1 / 12) * (0.5 + i / max(n, 1)), alpha_rad=math.radians(3.0))
        for i in range(n)
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", help="an MCAP log whose /fdm inputs to use (default: fly the bench's flight)")
    ap.add_argument("--keep", help="keep the flown log at this path (and reuse it if it exists)")
    ap.add_argument(
        "--steps", type=int, default=600, help="steps of the batch replay (default 600, as the bench)"
    )
    ap.add_argument("--sizes", default="100,10000", help="batch sizes N (default 100,10000)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per size (default 5)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="horizon-batch-bench-") as tmp:
        if args.log:
            log_path = Path(args.log)
        elif args.keep and Path(args.keep).exists():
            log_path = Path(args.keep)
        else:
            log_path = _flown_log(Path(tmp))
            if args.keep:
                os.replace(log_path, args.keep)
                log_path = Path(args.keep)
        flight = read_log(log_path, topics=("/fdm",))
        samples = list(iter_fdm_samples(flight))[: args.steps]
        dt_s = flight.dt_s
    inputs = prepare(samples, dt_s, HorizonParams().min_specific_force_m_s2)
    t0 = time.perf_counter()
    replay_batch(inputs, _sets(1))  # load (or compile) the batch loop outside the timings
    res: dict[str, object] = {"steps": len(samples), "first_call_s": time.perf_counter() - t0}
    sizes: dict[str, dict[str, float]] = {}
    for n in (int(v) for v in args.sizes.split(",")):
        sets = _sets(n)
        ns = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            replay_batch(inputs, sets)
            ns.append((time.perf_counter() - t0) / (n * len(samples)) * 1e9)
        sizes[str(n)] = {"ns_per_set_step": statistics.median(ns), "min": min(ns), "max": max(ns)}
    res["batch_ns_per_set_step"] = sizes
    res["loadavg"] = os.getloadavg()
    if args.json:
        print(json.dumps(res))
        return
    print(f"batch loop's first call {res['first_call_s']:.3f} s; {len(samples)} steps; load {res['loadavg']}")
    for n, s in sizes.items():
        print(
            f"batch replay, N = {n:>6}   {s['ns_per_set_step']:7.1f} ns per set-step"
            f"  (min {s['min']:.1f}, max {s['max']:.1f}, {args.repeats} runs)"
        )


if __name__ == "__main__":
    main()
