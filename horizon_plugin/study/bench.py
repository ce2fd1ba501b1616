"""``horizon bench``: the plugin's speed against bare JSBSim, in one process.

Variants, on the default turn-entry script extended to 120 s of simulated time, each repeated
(default 5 times; medians and the spread min-max are reported):

(a) bare JSBSim stepping the script and aircraft (FCS and autopilot included), no plugin;
(b) coupled: the instrument and the property-tree writes, no log;
(c) coupled with full MCAP logging (all channels);
(d) bare JSBSim writing the same signals with its own ``<output type="CSV">`` at every step;
(e) the ramp (instrument only, no FDM) and the replay of a logged flight;
(f) batch replay of N parameter sets over one logged flight, as ns per set-step;
(g) bare JSBSim flying the aircraft with the exported native gyro-horizon system included.

The trim (done once per FDM, before the timed loop) is not timed.
"""

from __future__ import annotations

import math
import platform
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from horizon_plugin import __version__
from horizon_plugin.core import properties as P

__all__ = [
    "machine",
    "run_bench",
    "script_120s",
    "to_text",
]


#: the /fdm signals JSBSim's own CSV output writes in variant (d)
CSV_SIGNALS = tuple(
    p.name
    for p in (
        P.ROLL,
        P.PITCH,
        P.HEADING,
        P.P,
        P.Q,
        P.R,
        P.PSI_DOT,
        P.FX_TOTAL,
        P.FY_TOTAL,
        P.FZ_TOTAL,
        P.MASS,
        P.TAS,
        P.ALTITUDE,
        P.ALPHA,
        P.BETA,
        P.LOAD_FACTOR,
        P.AILERON_POS,
        P.ELEVATOR_POS,
        P.RUDDER_POS,
        P.THROTTLE_POS,
    )
)


def machine() -> dict[str, Any]:
    """What the bench ran on: Python, platform, processor, cores, numpy, jsbsim and this package."""
    import os

    import numpy as np

    info: dict[str, Any] = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "numpy": np.__version__,
        "horizon_plugin": __version__,
    }
    from horizon_plugin.flight import JSBSIM_VERSION

    info["jsbsim"] = JSBSIM_VERSION
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return info


def _stats(samples: list[float], steps: int) -> dict[str, float]:
    rates = [steps / s for s in samples]
    return {
        "steps_per_s": statistics.median(rates),
        "min_steps_per_s": min(rates),
        "max_steps_per_s": max(rates),
        "median_s": statistics.median(samples),
        "repeats": len(samples),
        "steps": steps,
    }


def script_120s(work: Path) -> Path:
    """The bench's flight: the 25 deg case-b scenario run to 125 s, written into ``work``."""
    from horizon_plugin.flight import PROJECT_SCRIPTS_DIR

    src = PROJECT_SCRIPTS_DIR / "turn_entry_25deg_1s_case_b.xml"
    text = src.read_text().replace('end="70.0"', 'end="125.0"')
    out = work / "bench_turn_entry_120s.xml"
    out.write_text(text)
    return out


def _csv_script(script: Path, work: Path) -> Path:
    """The bench script with JSBSim's own CSV output of the /fdm signals at every step (rate 120 Hz)."""
    props = "\n".join(f"    <property> {p} </property>" for p in CSV_SIGNALS)
    out_el = f'  <output name="{work / "bench.csv"}" type="CSV" rate="120">\n{props}\n  </output>\n'
    text = script.read_text().replace("  <run ", out_el + "  <run ", 1)
    path = work / "bench_turn_entry_120s_csv.xml"
    path.write_text(text)
    return path


def run_bench(
    repeats: int = 5,
    duration_s: float = 120.0,
    batch_sizes: tuple[int, ...] = (1, 100, 10_000),
    batch_steps: int = 600,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """All variants (a-g) in one process; the JSON-ready result: steps/s, ratios, machine.

    Parameters
    ----------
    repeats
        Runs of each variant (the result holds medians and min/max).
    duration_s
        Simulated time of each flight, s.
    batch_sizes
        Numbers of parameter sets of the batch replay (f).
    batch_steps
        Steps of the flight each batch set replays.
    progress
        Called with a short status text before each run.

    Returns
    -------
    dict
        Variants' steps/s, the ratios of the command-line contract (``coupled_over_bare`` ...),
        ``batch_replay``,
        the targets and the machine.
    """
    from horizon_plugin.analysis.replay import replay_rows
    from horizon_plugin.analysis.runs import fly
    from horizon_plugin.flight import Cosim, captured_output
    from horizon_plugin.instrument.batch import prepare, replay_batch
    from horizon_plugin.instrument.gyro import HorizonParams
    from horizon_plugin.log import iter_fdm_samples, read_log
    from horizon_plugin.paper.ramp import RampSpec, run_ramp

    def say(msg: str) -> None:
        if progress is not None:
            progress(msg)

    spec = RampSpec(0.05, "b", 25.0, duration_s=duration_s)  # checked before the first variant runs
    res: dict[str, Any] = {"machine": machine(), "duration_s": duration_s, "variants": {}}
    with tempfile.TemporaryDirectory(prefix="horizon-bench-") as tmp:
        work = Path(tmp)
        script = script_120s(work)
        csv_script = _csv_script(script, work)
        times: dict[str, list[float]] = {
            "a_bare": [],
            "b_coupled": [],
            "c_logged": [],
            "d_jsbsim_csv": [],
            "g_native_bare": [],
        }
        steps = 0
        for r in range(repeats):
            for variant in ("a_bare", "b_coupled", "c_logged", "d_jsbsim_csv", "g_native_bare"):
                say(f"{variant} {r + 1}/{repeats}")
                path = csv_script if variant == "d_jsbsim_csv" else script
                with Cosim(path, duration_s=duration_s, native=variant == "g_native_bare") as c:
                    c.output_dirs.append(work)  # the CSV variant's output, the bench's own file
                    if variant in ("a_bare", "d_jsbsim_csv", "g_native_bare"):
                        # bare JSBSim as a user runs a script: load, initialize, step (the autopilot
                        # engaged at the initial condition's speed and altitude; the project's trim
                        # re-initializes JSBSim's outputs, so it is left out of the bare variants)
                        c.load_plain()
                        fdm = c.fdm
                    else:
                        c.load()
                        fdm = c.fdm
                    dt = float(fdm.get_delta_t())
                    steps = int(round(duration_s / dt))
                    if variant in ("a_bare", "d_jsbsim_csv", "g_native_bare"):
                        run = fdm.run
                        with captured_output(True):
                            t0 = time.perf_counter()
                            for _ in range(steps):
                                run()
                            times[variant].append(time.perf_counter() - t0)
                    else:
                        log = work / f"bench_{r}.mcap" if variant == "c_logged" else None
                        t0 = time.perf_counter()
                        fly(c, log, summary_only=variant == "b_coupled")
                        times[variant].append(time.perf_counter() - t0)
        for k, v in times.items():
            res["variants"][k] = _stats(v, steps)
        csv_path = work / "bench.csv"
        res["variants"]["d_jsbsim_csv"]["csv_bytes"] = csv_path.stat().st_size if csv_path.exists() else None
        log_path = work / "bench_0.mcap"
        res["variants"]["c_logged"]["log_bytes"] = log_path.stat().st_size
        # (e) ramp and replay
        t_ramp, t_replay = [], []
        flight = read_log(log_path, topics=("/fdm", "/horizon"))
        for r in range(repeats):
            say(f"ramp/replay {r + 1}/{repeats}")
            t0 = time.perf_counter()
            run_ramp(spec, HorizonParams())
            t_ramp.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            replay_rows(flight, HorizonParams())
            t_replay.append(time.perf_counter() - t0)
        res["variants"]["e_ramp"] = _stats(t_ramp, spec.steps + 1)
        res["variants"]["e_replay"] = _stats(t_replay, len(flight.topic("/fdm")["t_s"]))
        # (f) batch replay
        samples = list(iter_fdm_samples(flight))[:batch_steps]
        inputs = prepare(samples, flight.dt_s, HorizonParams().min_specific_force_m_s2)
        batch: dict[str, Any] = {}
        for n in batch_sizes:
            say(f"batch N = {n}")
            sets = [
                HorizonParams(eps_per_s=(1 / 12) * (0.5 + i / max(n, 1)), alpha_rad=math.radians(3.0))
                for i in range(n)
            ]
            reps = []
            for _ in range(max(1, min(repeats, 3 if n >= 10_000 else repeats))):
                t0 = time.perf_counter()
                replay_batch(inputs, sets)
                reps.append(time.perf_counter() - t0)
            med = statistics.median(reps)
            batch[str(n)] = {
                "ns_per_set_step": med / (n * len(samples)) * 1e9,
                "median_s": med,
                "steps": len(samples),
                "repeats": len(reps),
            }
        res["batch_replay"] = batch
    v = res["variants"]
    a, b, c, d = (v[k]["steps_per_s"] for k in ("a_bare", "b_coupled", "c_logged", "d_jsbsim_csv"))
    # ratios of run times (lower is faster)
    res["coupled_over_bare"] = a / b
    res["logged_over_bare"] = a / c
    res["logged_over_jsbsim_csv"] = d / c
    res["native_over_bare"] = a / v["g_native_bare"]["steps_per_s"]
    res["targets"] = {
        # the speed targets
        "coupled_over_bare<=1.35": a / b <= 1.35,
        "logged_over_bare<=2.2": a / c <= 2.2,
        "logged_faster_than_jsbsim_csv": c > d,
        "batch_10000_under_120ns": batch.get("10000", {}).get("ns_per_set_step", math.inf) <= 120,
        "native_over_bare<=1.25": res["native_over_bare"] <= 1.25,
    }
    return res


def to_text(res: dict[str, Any]) -> str:
    """The bench result as lines for a terminal."""
    lines = [
        f"horizon bench: {res['duration_s']:.0f} s of simulated time at 120 Hz "
        f"({res['machine'].get('cpu_model', res['machine']['processor'])}, {res['machine']['cpus']} cpus)"
    ]
    names = {
        "a_bare": "(a) bare JSBSim",
        "b_coupled": "(b) coupled, no log",
        "c_logged": "(c) coupled + MCAP log",
        "d_jsbsim_csv": "(d) bare JSBSim + its CSV output",
        "e_ramp": "(e) ramp (instrument only)",
        "e_replay": "(e) replay",
        "g_native_bare": "(g) bare JSBSim + native gyro system",
    }
    for k, label in names.items():
        s = res["variants"][k]
        lines.append(
            f"  {label:<36} {s['steps_per_s']:>10.0f} steps/s  (min {s['min_steps_per_s']:.0f}, "
            f"max {s['max_steps_per_s']:.0f}, {s['repeats']} runs)"
        )
    for n, s in res["batch_replay"].items():
        lines.append(f"  (f) batch replay, N = {n:>6}          {s['ns_per_set_step']:>10.1f} ns per set-step")
    lines.append(
        f"  ratios (run time, lower is faster): coupled/bare {res['coupled_over_bare']:.2f}, "
        f"logged/bare {res['logged_over_bare']:.2f}, logged/jsbsim-csv {res['logged_over_jsbsim_csv']:.2f}, "
        f"native/bare {res['native_over_bare']:.2f}"
    )
    lines.append(
        "  targets: " + ", ".join(f"{k} {'met' if ok else 'NOT met'}" for k, ok in res["targets"].items())
    )
    return "\n".join(lines) + "\n"
