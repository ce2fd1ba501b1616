"""Cost of the native gyro-horizon system: bare JSBSim against JSBSim carrying the exported system.

Both variants run the same 120 s turn-entry script (``horizon bench``'s) as a user runs a script
(``Cosim.load_plain()``, then ``fdm.run()`` in a loop; no Python instrument), alternately in one
process, each ``--repeats`` times; it prints the medians, the spread (min-max) and the ratio of
median run times native/bare (also min/min, the least disturbed by other load, and the ratio of
median CPU times of the stepping thread, which leaves out time the thread waits for a core). It also counts
what the system makes JSBSim evaluate each frame: components (per channel and its ``execrate``),
property reads, operators and trig calls.

``--xml NAME=FILE`` (repeatable) adds a variant flying FILE as the system instead of the export,
to compare candidate systems in the same run.

    python benchmarks/native_bench.py [--repeats 15] [--duration-s 120] [--xml lean=sys.xml] [--json]
"""

from __future__ import annotations

import os

# numpy's OpenBLAS threads spin on a second core after a numpy call; on a 2-core machine they take
# CPU from JSBSim in both variants (seen in perf as blas_thread_server): one thread, for less noise
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import statistics
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from horizon_plugin import flight
from horizon_plugin.export import native
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.study import bench

TRIG = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2"}
LEAVES = {"property", "value"}


def counts(xml_text: str) -> dict[str, Any]:
    """Components, property reads, operators and trig calls per frame of a ``<system>`` text."""
    root = ET.fromstring(xml_text.split("\n", 1)[1] if xml_text.startswith("<?xml") else xml_text)
    out: dict[str, Any] = {"channels": []}
    tot = {"components": 0.0, "property_reads": 0.0, "operators": 0.0, "trig": 0.0}
    for ch in root.iter("channel"):
        rate = int(ch.get("execrate", "1") or 1)
        c = {
            "name": ch.get("name"),
            "execrate": rate,
            "components": 0,
            "property_reads": 0,
            "operators": 0,
            "trig": 0,
        }
        for comp in ch:
            c["components"] += 1
            if comp.tag == "fcs_function":
                for el in comp.find("function").iter():
                    if el.tag == "function":
                        continue
                    if el.tag == "property":
                        c["property_reads"] += 1
                    elif el.tag != "value":
                        c["operators"] += 1
                        c["trig"] += el.tag in TRIG
            else:  # integrator, pid...: its <input>, <trigger> and <pvdot> elements are property reads
                c["property_reads"] += sum(len(comp.findall(t)) for t in ("input", "trigger", "pvdot"))
        out["channels"].append(c)
        for k in tot:
            tot[k] += c[k] / rate
    out["per_frame"] = tot
    return out


def _time_variant(script: Path, duration_s: float, xml_text: str | None) -> tuple[float, float]:
    """One timed run, (wall s, this thread's CPU s): bare JSBSim (``xml_text`` None) or JSBSim with
    that system text."""
    original = native.system_xml
    if xml_text is not None:
        native.system_xml = lambda params=None, prefix=None: xml_text  # type: ignore[assignment]
    try:
        with flight.Cosim(script, duration_s=duration_s, native=xml_text is not None) as c:
            c.load_plain()
            fdm = c.fdm
            steps = int(round(duration_s / float(fdm.get_delta_t())))
            run = fdm.run
            with flight.captured_output(True):
                c0, t0 = time.thread_time(), time.perf_counter()
                for _ in range(steps):
                    run()
                return time.perf_counter() - t0, time.thread_time() - c0
    finally:
        native.system_xml = original  # type: ignore[assignment]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--duration-s", type=float, default=120.0)
    ap.add_argument("--xml", action="append", default=[], metavar="NAME=FILE", help="another system to fly")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()

    systems: dict[str, str | None] = {"bare": None, "native": native.system_xml(HorizonParams())}
    for spec in args.xml:
        name, _, path = spec.partition("=")
        systems[name] = Path(path).read_text()
    work = Path(tempfile.mkdtemp(prefix="horizon-native-bench-"))
    script = bench.script_120s(work)
    steps = int(round(args.duration_s * 120))
    times: dict[str, list[float]] = {k: [] for k in systems}
    cpu: dict[str, list[float]] = {k: [] for k in systems}
    _time_variant(script, 5.0, None)  # warm the caches and the JSBSim import
    for _ in range(args.repeats):
        for name, text in systems.items():
            wall_s, cpu_s = _time_variant(script, args.duration_s, text)
            times[name].append(wall_s)
            cpu[name].append(cpu_s)
    bare_med, bare_min = statistics.median(times["bare"]), min(times["bare"])
    bare_cpu = statistics.median(cpu["bare"])
    res: dict[str, Any] = {
        "steps": steps,
        "repeats": args.repeats,
        "machine": bench.machine(),
        "variants": {},
    }
    for name, t in times.items():
        med = statistics.median(t)
        res["variants"][name] = {
            "median_us_per_step": med / steps * 1e6,
            "min_us_per_step": min(t) / steps * 1e6,
            "max_us_per_step": max(t) / steps * 1e6,
            "median_ratio_to_bare": med / bare_med,
            "min_ratio_to_bare": min(t) / bare_min,
            "ratio_spread": [min(t) / bare_med, max(t) / bare_med],
            "median_cpu_us_per_step": statistics.median(cpu[name]) / steps * 1e6,
            "cpu_median_ratio_to_bare": statistics.median(cpu[name]) / bare_cpu,
            "counts": counts(systems[name]) if systems[name] is not None else None,
        }
    if args.json:
        print(json.dumps(res, indent=2))
        return
    print(f"{steps} steps x {args.repeats} alternating repeats ({res['machine'].get('cpu_model', '')})")
    for name, v in res["variants"].items():
        line = (
            f"  {name:>10}: median {v['median_us_per_step']:.3f} us/step (min {v['min_us_per_step']:.3f}, "
            f"max {v['max_us_per_step']:.3f}); ratio to bare: median {v['median_ratio_to_bare']:.3f}, "
            f"min/min {v['min_ratio_to_bare']:.3f}, spread "
            f"{v['ratio_spread'][0]:.3f}-{v['ratio_spread'][1]:.3f}; CPU time: median "
            f"{v['median_cpu_us_per_step']:.3f} us/step, ratio {v['cpu_median_ratio_to_bare']:.3f}"
        )
        print(line)
        if v["counts"] is not None:
            pf = v["counts"]["per_frame"]
            chans = ", ".join(
                f"{c['name']} x{c['execrate']}: {c['components']}" for c in v["counts"]["channels"]
            )
            print(
                f"{'':14}components per frame {pf['components']:.2f} ({chans}); property reads "
                f"{pf['property_reads']:.1f}, operators {pf['operators']:.1f}, trig {pf['trig']:.1f}"
            )


if __name__ == "__main__":
    main()
