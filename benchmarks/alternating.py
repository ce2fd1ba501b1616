"""Bare JSBSim, the coupled plugin and the native system, alternately, in one process (minima and medians)."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from horizon_plugin import flight
from horizon_plugin.study import bench


def main(repeats: int = 6, duration_s: float = 120.0) -> None:
    work = Path(tempfile.mkdtemp(prefix="horizon-alt-"))
    script = bench.script_120s(work)
    steps = int(round(duration_s * 120))
    times: dict[str, list[float]] = {"bare": [], "coupled": [], "native": []}
    for _ in range(repeats):
        for variant in times:
            with flight.Cosim(script, duration_s=duration_s, native=variant == "native") as c:
                if variant == "coupled":
                    c.load()
                    t0 = time.perf_counter()
                    c.run(None)
                    times[variant].append(time.perf_counter() - t0)
                    continue
                c.load_plain()
                fdm = c.fdm
                with flight.captured_output(True):
                    t0 = time.perf_counter()
                    for _ in range(steps):
                        fdm.run()
                    times[variant].append(time.perf_counter() - t0)
    bare = min(times["bare"])
    for name, t in times.items():
        print(
            f"{name:>8}: min {steps / min(t):8.0f} steps/s, median {steps / statistics.median(t):8.0f} "
            f"steps/s, min ratio to bare {min(t) / bare:.2f}"
        )


if __name__ == "__main__":
    main()
