"""Speed of the instrument step: pure-Python reference against the compiled kernel, and the batch replay.

Prints the per-call cost of ``GyroHorizon.step`` and ``CompiledGyroHorizon.step`` called from
Python (the median of several timed runs over a linear-ramp turn entry), and the batch replay's
nanoseconds per set-step at N = 1, 100 and 10,000 parameter sets over 600 steps of that ramp (or
of a log's recorded inputs with ``--log``). The first compiled call in a process loads (or, with
a cold cache, compiles) the kernel; that cost is printed apart and kept out of the timings.

    python benchmarks/kernel_bench.py [--log FLIGHT.mcap] [--steps 600] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.batch import prepare, replay_batch
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
from horizon_plugin.log import iter_fdm_samples, read_log
from horizon_plugin.paper.ramp import RampSpec, samples

t_import_start_s = time.perf_counter()
from horizon_plugin.instrument import compiled, kernel  # noqa: E402  (numba is imported and the step loaded or compiled here)

KERNEL_IMPORT_S = time.perf_counter() - t_import_start_s


def _inputs(log_path: str | None, steps: int) -> tuple[list[FdmSample], float]:
    if log_path:
        log = read_log(log_path, topics=("/fdm",))
        return list(iter_fdm_samples(log))[:steps], log.dt_s
    spec = RampSpec(0.05, "b", 25.0, duration_s=20.0)
    return list(samples(spec))[:steps], spec.dt_s


def per_call_us(
    instrument: GyroHorizon | compiled.CompiledGyroHorizon, rows: list[tuple[float, ...]]
) -> float:
    """Median cost of one ``step`` call from Python over the rows, microseconds."""
    step = instrument.step
    runs = []
    for _ in range(7):
        instrument.reset()
        t0 = time.perf_counter()
        for r in rows:
            step(*r)
        runs.append((time.perf_counter() - t0) / len(rows) * 1e6)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", help="an MCAP log whose /fdm inputs to use (default: a linear ramp)")
    ap.add_argument("--steps", type=int, default=600, help="steps of the batch replay (default 600)")
    ap.add_argument("--sizes", default="1,100,10000", help="batch sizes N (default 1,100,10000)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()

    smp, dt_s = _inputs(args.log, args.steps)
    rows = [
        (0.0 if k == 0 else dt_s, s.turn_rate_rad_s, *s.specific_force_body_m_s2, s.roll_rad, s.pitch_rad)
        for k, s in enumerate(smp)
    ]
    res: dict[str, object] = {
        "compiled": kernel.COMPILED,
        "steps": len(rows),
        "kernel_import_s": KERNEL_IMPORT_S,
    }
    t0 = time.perf_counter()
    comp = compiled.CompiledGyroHorizon()
    comp.step(*rows[0])
    res["first_compiled_call_s"] = time.perf_counter() - t0
    res["pure_step_us"] = per_call_us(GyroHorizon(), rows)
    res["compiled_step_us"] = per_call_us(comp, rows)

    inputs = prepare(smp, dt_s, HorizonParams().min_specific_force_m_s2)
    t0 = time.perf_counter()
    replay_batch(inputs, [HorizonParams()])  # load (or compile) the batch loop outside the timings
    res["batch_first_call_s"] = time.perf_counter() - t0
    batch: dict[str, float] = {}
    for n in (int(v) for v in args.sizes.split(",")):
        sets = [
            HorizonParams(eps_per_s=(1 / 12) * (0.5 + i / max(n, 1)), alpha_rad=math.radians(3.0))
            for i in range(n)
        ]
        reps = []
        for _ in range(3 if n >= 10_000 else 7):
            t0 = time.perf_counter()
            replay_batch(inputs, sets)
            reps.append(time.perf_counter() - t0)
        batch[str(n)] = statistics.median(reps) / (n * len(rows)) * 1e9
    res["batch_ns_per_set_step"] = batch

    if args.json:
        print(json.dumps(res))
        return
    print(
        f"compiled kernel: {res['compiled']}; kernel import (numba, the step loaded or compiled)"
        f" {KERNEL_IMPORT_S:.3f} s; batch loop's first call {res['batch_first_call_s']:.3f} s"
    )
    print(f"step per call, pure Python       {res['pure_step_us']:8.3f} us")
    print(f"step per call, compiled          {res['compiled_step_us']:8.3f} us")
    for n, ns in batch.items():
        print(f"batch replay, N = {n:>6}         {ns:8.1f} ns per set-step ({len(rows)} steps)")


if __name__ == "__main__":
    main()
