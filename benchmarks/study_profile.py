"""Where ``horizon study``'s time goes: the wall time of each phase, in the workers and after them.

    python benchmarks/study_profile.py [--set paper|beyond|all] [--out DIR] [--jobs N] [--cprofile N]

Runs :func:`horizon_plugin.study.run.run_study` as ``horizon study`` does (the same process pool), with
time stamps around each phase (the functions are wrapped, nothing else changes): in each worker the
package's import, the flight, the comparison with the matched ramps, the figures, the sensitivity
replays, the options' replays, the textbook replays and the animation; in the main process the
import, the pool's start, the summary figures, the CSV and JSON files, the faces, the pages and
``report.html``. Prints one row per scenario (in the order the workers started them, with the
worker and the second it started at) and one row per phase of the main process. ``--cprofile N``
also profiles every worker task and the main process's analysis, printing the top N functions by
own time of each.
"""

from __future__ import annotations

import time

_LOADED = time.time()  # a spawned worker loads this module first: about when the process started

import argparse  # noqa: E402
import functools  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import types  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

#: The worker's phases: (name in the table, module, function) of what ``scenario_task`` calls.
WORKER_PHASES = (
    ("flight", "horizon_plugin.study.tasks", "fly_series"),
    ("compare", "horizon_plugin.study.tasks", "compare_series"),
    ("figures", "horizon_plugin.figures.plots", "scenario_figures"),
    ("figures", "horizon_plugin.figures.plots", "acceleration_figure"),
    ("animation", "horizon_plugin.study.tasks", "animate_flight"),  # in scenario_task before the follow-ups
    ("sensitivity", "horizon_plugin.study.tasks", "sensitivity_of"),
    ("options", "horizon_plugin.study.tasks", "option_effects_of"),
    ("textbook", "horizon_plugin.study.tasks", "textbook_pattern"),
    ("accel", "horizon_plugin.study.tasks", "acceleration_analysis"),
)
#: The main process's phases after the pool (a figure drawn in a worker counts only its submission).
MAIN_PHASES = (
    ("summary figure (here or a worker)", "horizon_plugin.study.run", "plots.summary_figure"),
    ("sensitivity figure (here or a worker)", "horizon_plugin.study.run", "plots.sensitivity_figure"),
    ("first seconds figure", "horizon_plugin.study.run", "plots.first_seconds_figure"),
    ("wait for the workers' figures", "horizon_plugin.study.run", "_drawn"),
    ("csv", "horizon_plugin.study.run", "_write_csv"),
    ("long turn (1500 s ramp)", "horizon_plugin.study.run", "long_turn_of"),
    ("faces (png)", "horizon_plugin.report.study_files", "write_frames"),
    ("study.json", "horizon_plugin.study.run", "orjson.dumps"),
    ("animation (gif)", "horizon_plugin.report.study_files", "_animate"),
    ("pages (md)", "horizon_plugin.report.study_files", "study_pages"),
    ("report.html", "horizon_plugin.report.study_files", "render_html"),
    ("write_report", "horizon_plugin.study.run", "write_report"),
    ("pool shutdown (the workers exit)", "concurrent.futures", "ProcessPoolExecutor.shutdown"),
    ("manifest", "horizon_plugin.core.ownership", "OwnedDir.write"),
)

_TIMES: dict[str, float] = {}


def _timed(name: str, fn: Any) -> Any:
    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            _TIMES[name] = _TIMES.get(name, 0.0) + time.perf_counter() - t0

    return wrapper


def _patch(phases: tuple[tuple[str, str, str], ...]) -> None:
    import importlib

    for name, module, attr in phases:
        owner: Any = importlib.import_module(module)
        *path, last = attr.split(".")
        for part in path:
            owner = getattr(owner, part)
        fn = getattr(owner, last, None)
        if fn is None:  # another version of the study
            continue
        if not getattr(fn, "_study_profile", False):
            wrapped = _timed(name, fn)
            wrapped._study_profile = True  # type: ignore[attr-defined]
            # pickled by this name if the study submits it to a worker (which runs it untimed)
            if isinstance(owner, types.ModuleType):
                wrapped.__module__, wrapped.__qualname__ = owner.__name__, last
            setattr(owner, last, wrapped)


def _run(label: str, side: str, prof: int, call: Any) -> Any:
    """``call(tasks)`` (:mod:`horizon_plugin.study.tasks`) with its phases timed; the times go to a JSON file
    in ``side``."""
    start = time.time()
    t0 = time.perf_counter()
    import horizon_plugin.study.tasks as st

    imported = time.perf_counter() - t0
    _TIMES.clear()
    _patch(WORKER_PHASES)
    profile = None
    if prof:
        import cProfile

        profile = cProfile.Profile()
        profile.enable()
    t1, c1 = time.perf_counter(), time.process_time()
    res = call(st)
    total, cpu = time.perf_counter() - t1, time.process_time() - c1
    if profile is not None:
        profile.disable()
        profile.dump_stats(os.path.join(side, f"{label}.prof"))
    rec = {
        "scenario": label,
        "pid": os.getpid(),
        "process_start": _LOADED,
        "start": start,
        "import": imported,
        "task": total,
        "cpu": cpu,
        "phases": dict(_TIMES),
        "failure": res.get("failure") if isinstance(res, dict) else None,
    }
    Path(side, f"{label}.json").write_text(json.dumps(rec))
    return res


def _task(script: Path, out_dir: Path, aircraft: str | None, root: Path | None, side: str, prof: int) -> Any:
    """``scenario_task``, timed."""
    return _run(script.stem, side, prof, lambda st: st.scenario_task(script, out_dir, aircraft, root))


def _follow_up(kind: str, flown: Any, out_dir: Path, side: str, prof: int) -> Any:
    """``follow_up_task``, timed (its one phase: the kind)."""

    def call(st: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return st.follow_up_task(kind, flown, out_dir)
        finally:
            _TIMES[kind] = time.perf_counter() - t0

    return _run(f"{flown.name}.{kind}", side, prof, call)


def _print_top(stats_files: list[str], n: int, head: str) -> None:
    import pstats

    if not stats_files:
        return
    print(f"\n{head}")
    st = pstats.Stats(stats_files[0], stream=sys.stdout)
    for f in stats_files[1:]:
        st.add(f)
    st.sort_stats("tottime").print_stats(n)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", default="paper", choices=("paper", "beyond", "all"))
    ap.add_argument("--out", default=None, help="the study folder (default: a temporary one)")
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--cprofile", type=int, default=0, metavar="N", help="also print the top N functions")
    a = ap.parse_args(argv)

    wall0 = time.perf_counter()
    t0 = time.perf_counter()
    import horizon_plugin.study.run as study
    from horizon_plugin import flight
    from horizon_plugin.study.tasks import select_scenarios

    t_import = time.perf_counter() - t0
    out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="study-profile-")) / "study"
    side = tempfile.mkdtemp(prefix="study-profile-times-")
    t0 = time.perf_counter()
    scripts = select_scenarios(flight.scenario_scripts(), a.set)
    t_select = time.perf_counter() - t0

    _patch(MAIN_PHASES)
    task = functools.partial(_task, side=side, prof=a.cprofile)
    pool_end: list[float] = []

    def scenario_task(script: Path, out_dir: Path, aircraft: str | None, root: Path | None = None) -> Any:
        return task(script, out_dir, aircraft, root)

    # the pool pickles its callable by name: a partial of this module's function (the worker loads
    # this file as __mp_main__); with --jobs 1 the wrapper runs here
    jobs = a.jobs or min(len(scripts), os.cpu_count() or 1) or 1
    study.scenario_task = task if jobs > 1 else scenario_task  # type: ignore[assignment]
    if hasattr(study, "follow_up_task"):
        study.follow_up_task = functools.partial(_follow_up, side=side, prof=a.cprofile)  # type: ignore[attr-defined]
    real_summary = study.summary_rows

    def summary_rows(cmp: Any) -> Any:  # the first thing after the pool
        pool_end.append(time.perf_counter())
        try:
            return real_summary(cmp)
        finally:
            _TIMES["summary rows"] = time.perf_counter() - pool_end[-1]

    study.summary_rows = summary_rows  # type: ignore[assignment]
    profile = None
    if a.cprofile:
        import cProfile

        profile = cProfile.Profile()
    import resource

    t_study0 = time.perf_counter()
    study_start = time.time()
    cpu0 = time.process_time()
    if profile is not None:
        profile.enable()
    study.run_study(out, scripts, quiet=True, jobs=a.jobs)
    if profile is not None:
        profile.disable()
        profile.dump_stats(os.path.join(side, "main.prof"))
    t_study = time.perf_counter() - t_study0
    cpu_main = time.process_time() - cpu0
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter() - wall0

    recs = sorted((json.loads(p.read_text()) for p in Path(side).glob("*.json")), key=lambda r: r["start"])
    cols = [
        "flight",
        "compare",
        "figures",
        "sensitivity",
        "options",
        "textbook",
        "animation",
        "faces",
        "long_turn",
        "accel",
    ]
    cols = [c for c in cols if any(c in r["phases"] for r in recs)]
    pids = {pid: i for i, pid in enumerate(dict.fromkeys(r["pid"] for r in recs))}
    print(f"horizon study --set {a.set}: {len(scripts)} scenarios, {len(pids)} workers, out {out}")
    print(f"load {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}\n")
    hdr = f"{'task':40s} {'w':>1s} {'start':>6s} {'import':>6s} " + " ".join(f"{c:>11s}" for c in cols)
    print(hdr + f" {'other':>6s} {'task':>6s} {'cpu':>6s} {'end':>6s}")
    sums = dict.fromkeys(cols, 0.0)
    for r in recs:
        ph = r["phases"]
        other = r["task"] - sum(ph.values())
        for c in cols:
            sums[c] += ph.get(c, 0.0)
        fail = "  FAILED" if r["failure"] else ""
        print(
            f"{r['scenario']:40s} {pids[r['pid']]:1d} {r['start'] - study_start:6.2f} {r['import']:6.2f} "
            + " ".join(f"{ph.get(c, 0.0):11.2f}" for c in cols)
            + f" {other:6.2f} {r['task']:6.2f} {r['cpu']:6.2f}"
            + f" {r['start'] - study_start + r['import'] + r['task']:6.2f}{fail}"
        )
    print(
        f"{'sum over the workers':40s} {'':1s} {'':6s} {sum(r['import'] for r in recs):6.2f} "
        + " ".join(f"{sums[c]:11.2f}" for c in cols)
        + f" {'':6s} {sum(r['task'] for r in recs):6.2f} {sum(r['cpu'] for r in recs):6.2f}"
    )
    first = min((r["process_start"] for r in recs), default=study_start)
    after = t_study0 + t_study - pool_end[0] if pool_end else 0.0
    print("\nmain process")
    rows = [
        ("import horizon_plugin.study.run", t_import),
        ("select the scenarios", t_select),
        ("pool: study start -> first worker loaded", first - study_start),
        ("pool: study start -> last result", (pool_end[0] - t_study0) if pool_end else t_study),
        ("after the pool (analysis and report)", after),
    ]
    names = ["summary rows", *dict.fromkeys(n for n, _m, _a in MAIN_PHASES)]
    rows += [(f"  {n}", _TIMES.get(n, 0.0)) for n in names]
    rows += [("run_study", t_study), ("wall (this script)", wall)]
    rows += [
        ("cpu: main process in run_study", cpu_main),
        ("cpu: the workers (user + sys)", ch.ru_utime + ch.ru_stime),
    ]
    for name, v in rows:
        print(f"{name:44s} {v:6.2f} s")
    if a.cprofile:
        _print_top(
            [str(p) for p in Path(side).glob("*.prof") if p.name != "main.prof"],
            a.cprofile,
            "workers (all tasks), by own time:",
        )
        _print_top([os.path.join(side, "main.prof")], a.cprofile, "main process (its own work), by own time:")


if __name__ == "__main__":
    main()
