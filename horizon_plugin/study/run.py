"""``horizon study``: every scenario flown by JSBSim, its matched linear ramps, the comparison, the report.

Writes under ``out`` (default ``logs/study/``): ``logs/*.mcap`` (the flights; their matched ramps are flown in
memory),
``*.png`` (figures), the report (:mod:`horizon_plugin.report.study_files`: ``report.md``, the detail pages,
``scenarios/*.md``, ``faces/``, ``report.html``), ``summary.csv``, ``sensitivity.csv``, ``options.csv`` (the
instrument's options on the 25 deg flights), ``acceleration.csv`` (the acceleration
scenarios, which have no roll-in and no matched ramp: :mod:`horizon_plugin.analysis.acceleration`) and
``study.json``. A scenario that fails is reported and the others go on. Each file is recorded with
its size and sha256 as it is written (by the worker that wrote it:
:func:`~horizon_plugin.core.ownership.record_written`); ``horizon report`` is
:mod:`horizon_plugin.study.rebuild`.

The scenarios are flown in a pool of worker processes, the longest first; a flight's pieces of the
report (its animation, faces, long ramp: :data:`~horizon_plugin.study.tasks.FOLLOW_UPS`) are tasks
of their own, queued once it is flown, and the last three figures are drawn in the workers too
while this process writes the tables and the report (``python benchmarks/study_profile.py`` shows
the timeline).
"""

from __future__ import annotations

import contextlib
import csv
import os
import sys
from collections.abc import Iterable
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.analysis.acceleration import AccelerationAnalysis, acceleration_rows
from horizon_plugin.analysis.closed_loop import ClosedLoopRow
from horizon_plugin.analysis.compare import Comparison, LongTurn, SensitivityRow, SummaryRow
from horizon_plugin.analysis.effects import OptionRow
from horizon_plugin.analysis.sensitivity import PARAM_SETS, sensitivity, sensitivity_of
from horizon_plugin.analysis.textbook import TextbookRow
from horizon_plugin.analysis.vacuum_failure import FailureRow
from horizon_plugin.core.errors import HorizonError, UserInputError
from horizon_plugin.core.outputs import printable
from horizon_plugin.core.ownership import record_written
from horizon_plugin.figures import plots
from horizon_plugin.report.pages import StudyContent
from horizon_plugin.report.study_files import REPORT_OWNED, long_turn_of, write_report
from horizon_plugin.report.summary import summary_rows

from .tasks import follow_up_task, follow_ups_of, scenario_task

__all__ = [
    "OWNED",
    "PARAM_SETS",
    "StudyResult",
    "run_study",
    "sensitivity",
    "sensitivity_of",
]

#: The kinds of file the study writes: a file of one of these kinds that the study did not make
#: (it is not in the manifest, ``DIR/.horizon-study.json``) makes it refuse the folder unless --force.
OWNED = (
    "*.png",
    *REPORT_OWNED,
    "summary.csv",
    "sensitivity.csv",
    "acceleration.csv",
    "options.csv",
    "closed_loop.csv",
    "vacuum_failure.csv",
    "textbook.csv",
    "study.json",
    "logs/*.mcap",
    "logs/*.partial",
)


@dataclass
class StudyResult:
    out: Path
    comparison: Comparison | None
    summary: list[SummaryRow]
    sensitivity: list[SensitivityRow]
    failures: list[tuple[str, str]] = field(default_factory=list)
    long_turn: LongTurn | None = None
    options: list[OptionRow] = field(default_factory=list)
    acceleration: list[AccelerationAnalysis] = field(default_factory=list)
    closed_loop: list[ClosedLoopRow] = field(default_factory=list)
    vacuum_failure: list[FailureRow] = field(default_factory=list)
    textbook: list[TextbookRow] = field(default_factory=list)
    #: each scenario's flight record (:func:`~horizon_plugin.study.tasks.flight_record`): aircraft, speed,
    #: kind, settle
    flights: list[dict[str, Any]] = field(default_factory=list)
    #: the folder's files the study kept (not its own, or changed since it wrote them), new since the last run
    kept: list[str] = field(default_factory=list)


def _record(out_dir: Path, paths: Iterable[str | Path]) -> None:
    """Record files the study has just written in its folder's journal (any process)."""
    record_written(out_dir, "study", paths)


def _identity(path: Path) -> tuple[int, ...] | None:
    """A file's identity and last change (``None`` if absent), not following a link."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


def _recorded_scenario(
    script: Path,
    out_dir: Path,
    aircraft: str | None,
    root: Path | None = None,
    initial: tuple[float | None, float | None] = (None, None),
) -> dict[str, Any]:
    """:func:`~horizon_plugin.study.tasks.scenario_task`, recording the files it wrote as it returns:
    its figures, and its log if the task made it (also when an interrupt stopped the flight)."""
    log = out_dir / "logs" / f"{script.stem}.mcap"
    was = _identity(log)

    def made_log() -> list[Path]:
        return [log] if _identity(log) not in (None, was) else []

    try:
        res = scenario_task(script, out_dir, aircraft, root, initial)
    except BaseException:
        _record(out_dir, made_log())  # finished and marked incomplete: the study's
        raise
    _record(out_dir, [*made_log(), *res.get("figures", [])])
    return res


def _recorded_follow_up(kind: str, flown: Any, out_dir: Path) -> Any:
    """:func:`~horizon_plugin.study.tasks.follow_up_task`, recording the files it drew as it returns."""
    value = follow_up_task(kind, flown, out_dir)
    if kind == "animation":
        _record(out_dir, [out_dir / value[0]])
    elif kind == "faces":
        _record(out_dir, [out_dir / f.src for f in value])
    return value


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    if not rows:
        path.write_text("")
        return
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def run_study(
    out: str | Path = "logs/study",
    scripts: list[Path] | None = None,
    aircraft: str | None = None,
    quiet: bool = False,
    jobs: int | None = None,
    root: Path | None = None,
    force: bool = False,
    speed_kmh: float | None = None,
    altitude_m: float | None = None,
) -> StudyResult:
    """Fly every scenario, match, compare, write the report; failures are collected, not raised.

    A study with no scenario to fly is refused (:class:`UserInputError`). The folder is held by a
    lock and owned through its manifest (:class:`~horizon_plugin.core.ownership.OwnedDir`): a re-run
    removes only the files the studies wrote that are still as written (the others are kept and
    named on stderr); nothing is written through a link. On SIGINT or SIGTERM the workers stop at a step
    (their logs finished, marked incomplete), the finished scenarios' files are kept and listed, and
    the interrupt is raised.

    Parameters
    ----------
    out
        The output folder.
    scripts
        The scenarios (default: the project's).
    aircraft
        Fly this aircraft instead of each script's own.
    quiet
        No progress bar.
    jobs
        Worker processes (default: the machine's cores, at most one per scenario).
    root
        A user's JSBSim root (its aircraft are found before the project's).
    force
        Write into a folder the study did not make (nothing there is removed).
    speed_kmh, altitude_m
        Fly every scenario at this true airspeed (km/h) and altitude (m) in place of its
        initialization file's.

    Returns
    -------
    StudyResult
        The folder, the comparison, the summary and sensitivity rows, the failures.
    """
    from horizon_plugin.core.ownership import OwnedDir

    scripts = scripts if scripts is not None else _default_scripts()
    if not scripts:
        raise UserInputError("no scenario scripts to fly (expected *.xml JSBSim scripts)")
    owned = OwnedDir(out, "study", OWNED, force=force).acquire()
    state = "failed"
    try:
        owned.remove_owned()
        if owned.kept:
            names = ", ".join(printable(f) for f in owned.kept[:5]) + (", ..." if len(owned.kept) > 5 else "")
            sys.stderr.write(
                f"horizon study: {owned.out}: kept {len(owned.kept)} files it did not write (or that changed "
                f"since it did): {names}\n"
            )
        if force:  # --force replaces files of an output's name: a killed run's unfinished logs too
            for sc in scripts:
                stale = owned.out / "logs" / f"{sc.stem}.mcap.partial"
                if stale.is_file() and not stale.is_symlink():
                    stale.unlink()
                    sys.stderr.write(
                        f"horizon study: {owned.out}: replaced the unfinished {printable(stale.name)}\n"
                    )
        res = _run_study(owned.out, scripts, aircraft, quiet, jobs, root, (speed_kmh, altitude_m))
        res.kept = list(owned.kept)
        state = "complete"
        return res
    except KeyboardInterrupt:
        state = "interrupted"
        raise
    finally:
        with contextlib.suppress(OSError):
            owned.write(state)
        owned.release()


def _longest_first(scripts: list[Path]) -> list[Path]:
    """The scripts in the order the pool should start them: the longest flight first, so that the
    last worker to finish is not left with it (a script that does not parse is the task's failure)."""
    from horizon_plugin import flight

    def flown_s(script: Path) -> float:
        try:
            sc = flight.parse_script(script)
        except HorizonError:
            return 0.0
        return sc.end_s - sc.flown_from_s

    return sorted(scripts, key=flown_s, reverse=True)


def _default_scripts() -> list[Path]:
    from horizon_plugin import flight

    return flight.scenario_scripts()


def _run_study(
    out_dir: Path,
    scripts: list[Path],
    aircraft: str | None,
    quiet: bool,
    jobs: int | None,
    root: Path | None = None,
    initial: tuple[float | None, float | None] = (None, None),
) -> StudyResult:
    import os
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    from horizon_plugin.core.interrupts import worker_init

    (out_dir / "logs").mkdir(exist_ok=True)
    jobs = jobs or min(len(scripts), os.cpu_count() or 1) or 1
    bar = tqdm(total=len(scripts), desc="study", file=sys.stderr, disable=quiet, unit="scenario")
    pool = None
    if jobs > 1:
        import multiprocessing

        pool = ProcessPoolExecutor(
            jobs, mp_context=multiprocessing.get_context("spawn"), initializer=worker_init
        )
    try:
        results, extras = _fly(pool, scripts, out_dir, aircraft, root, bar, initial)
        bar.close()
        return _analyse(pool, out_dir, scripts, results, extras)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)


def _fly(
    pool: Any,
    scripts: list[Path],
    out_dir: Path,
    aircraft: str | None,
    root: Path | None,
    bar: Any,
    initial: tuple[float | None, float | None] = (None, None),
) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any]]]:
    """Every scenario task and its follow-ups, in ``pool`` (or here if ``None``): the tasks' results
    and the follow-ups', by scenario."""
    from concurrent.futures import FIRST_COMPLETED, wait

    from horizon_plugin.core.interrupts import check as check_interrupt
    from horizon_plugin.core.interrupts import stop_children

    results: dict[str, dict[str, Any]] = {}
    extras: dict[str, dict[str, Any]] = {}  # the follow-ups' results, by flight and kind
    if pool is None:
        for script in scripts:
            res = results[script.stem] = _recorded_scenario(script, out_dir, aircraft, root, initial)
            for kind in follow_ups_of(res):
                try:
                    value = _recorded_follow_up(kind, res["pair"].real, out_dir)
                except Exception as exc:
                    _follow_up_failed(results, script.stem, kind, exc)
                else:
                    extras.setdefault(script.stem, {})[kind] = value
            bar.update()
        return results, extras
    futs: dict[Any, tuple[str, str]] = {}
    try:
        for sc in _longest_first(scripts):
            futs[pool.submit(_recorded_scenario, sc, out_dir, aircraft, root, initial)] = (sc.stem, "")
        pending = set(futs)
        while pending:
            check_interrupt()  # SIGINT/SIGTERM to this process: stop now, not at the end
            done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            for fut in done:
                name, kind = futs[fut]
                try:
                    value = fut.result()
                except KeyboardInterrupt:  # the worker was interrupted: so is the study
                    raise
                except Exception as exc:  # a worker that died
                    if kind:
                        _follow_up_failed(results, name, kind, exc)
                    else:
                        results[name] = {"name": name, "failure": f"{type(exc).__name__}: {exc}"}
                    continue
                if kind:
                    extras.setdefault(name, {})[kind] = value
                    continue
                results[name] = value
                # the flight's report pieces: tasks of their own, run beside the flights still flying
                for k in follow_ups_of(value):
                    try:
                        f = pool.submit(_recorded_follow_up, k, value["pair"].real, out_dir)
                    except BrokenProcessPool:  # a worker died: the piece is drawn after the pool
                        continue
                    futs[f] = (name, k)
                    pending.add(f)
                bar.set_postfix_str(name)
                bar.update()
    except BaseException:
        for fut in futs:
            fut.cancel()
        stop_children()  # each stops at a step boundary, its log finished and marked incomplete
        raise
    return results, extras


def _draw(pool: Any, draw: Any, *args: Any) -> list[tuple[Any, Any, tuple[Any, ...]]]:
    """``draw(*args)`` in a worker of ``pool`` (its future, to wait for), or here if ``None`` (or broken)."""
    if pool is not None:
        try:
            return [(pool.submit(draw, *args), draw, args)]
        except BrokenProcessPool:
            pass
    draw(*args)
    return []


def _drawn(drawing: list[tuple[Any, Any, tuple[Any, ...]]]) -> None:
    """Wait for the figures drawn in the workers (their errors raised here; one whose worker died is
    drawn here), stopping on an interrupt."""
    from concurrent.futures import wait

    from horizon_plugin.core.interrupts import check as check_interrupt

    pending = {fut for fut, _draw, _args in drawing}
    while pending:
        check_interrupt()
        _done, pending = wait(pending, timeout=0.2)
    for fut, draw, args in drawing:
        try:
            fut.result()
        except BrokenProcessPool:
            draw(*args)


def _analyse(
    pool: Any,
    out_dir: Path,
    scripts: list[Path],
    results: dict[str, dict[str, Any]],
    extras: dict[str, dict[str, Any]],
) -> StudyResult:
    """The study's tables, figures and report from the scenarios' results (the pool's workers, idle
    now, draw the last three figures while this process writes the rest: it never imports matplotlib)."""
    ordered = [results[sc.stem] for sc in scripts]
    failures = [(r["name"], r["failure"]) for r in ordered if "failure" in r]
    pairs = [r["pair"] for r in ordered if "pair" in r]
    figures = {r["pair"].real.name: r["figures"] for r in ordered if "pair" in r}
    sens = [row for r in ordered for row in r.get("sensitivity", [])]
    opts = [row for r in ordered for row in r.get("options", [])]
    accel = [r["acceleration"] for r in ordered if "acceleration" in r]
    loops = [row for r in ordered for row in r.get("closed_loop", [])]
    vac = [row for r in ordered for row in r.get("vacuum_failure", [])]
    book = [row for r in ordered for row in r.get("textbook", [])]
    flown = [r["flight"] for r in ordered if "flight" in r]
    figures.update({r["name"]: r["figures"] for r in ordered if "acceleration" in r})
    cmp = Comparison(pairs, [], [str(out_dir / "logs" / f"{r['name']}.mcap") for r in ordered if "pair" in r])
    rows = summary_rows(cmp) if pairs else []
    figs: list[tuple[Any, Any, str]] = []
    if rows:
        figs += [
            (plots.first_seconds_figure, pairs, "first2s_all.png"),
            (plots.summary_figure, rows, "summary.png"),
        ]
    if sens:
        figs.append((plots.sensitivity_figure, sens, "sensitivity.png"))
    drawing = [d for draw, of, name in figs for d in _draw(pool, draw, of, out_dir / name)]
    tables = {
        "summary.csv": [r.to_dict() for r in rows],
        "sensitivity.csv": [r.to_dict() for r in sens],
        "options.csv": [r.to_dict() for r in opts],
        "acceleration.csv": acceleration_rows(accel),
        "closed_loop.csv": [r.to_dict() for r in loops],
        "textbook.csv": [r.to_dict() for r in book],
        "vacuum_failure.csv": [
            {
                **{k: v for k, v in r.to_dict().items() if k != "first_over_deg"},
                **{f"first_over_{k}_deg_after_s": v for k, v in r.first_over_deg.items()},
            }
            for r in vac
        ],
    }
    for name, table in tables.items():
        _write_csv(out_dir / name, table)
        _record(out_dir, [out_dir / name])
    done = {n: ex for n, ex in extras.items() if "failure" not in results[n]}
    lt = long_turn_of(pairs, {n: ex["long_turn"] for n, ex in done.items() if "long_turn" in ex})
    rel_figures = {k: [Path(f).name for f in v] for k, v in figures.items()}
    (out_dir / "study.json").write_bytes(
        orjson.dumps(
            {
                "summary": [r.to_dict() for r in rows],
                "sensitivity": [r.to_dict() for r in sens],
                "options": [r.to_dict() for r in opts],
                "acceleration": [a.to_dict() for a in accel],
                "closed_loop": [r.to_dict() for r in loops],
                "vacuum_failure": [r.to_dict() for r in vac],
                "textbook": [r.to_dict() for r in book],
                "failures": failures,
                "figures": rel_figures,
                "flights": flown,
            },
            option=orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY,
        )
    )
    _record(out_dir, [out_dir / "study.json"])
    content = StudyContent(
        cmp if pairs else None,
        rows,
        sens,
        rel_figures,
        failures,
        lt,
        opts,
        accel,
        loops,
        vac,
        book,
        flights=flown,
    )
    animation = next((ex["animation"] for ex in done.values() if "animation" in ex), None)
    drawn = {n: ex["faces"] for n, ex in done.items() if "faces" in ex}
    _drawn(drawing)  # report.html embeds every figure
    _record(out_dir, [out_dir / name for _draw_it, _of, name in figs])
    write_report(out_dir, content, animation=animation, drawn=drawn, record=lambda ps: _record(out_dir, ps))
    return StudyResult(
        out_dir, cmp if pairs else None, rows, sens, failures, lt, opts, accel, loops, vac, book, flown
    )


def _follow_up_failed(results: dict[str, dict[str, Any]], name: str, kind: str, exc: Exception) -> None:
    """A follow-up that raised: the animation's failure is its scenario's (as when the scenario task
    drew it); the faces and the long ramp are drawn again after the pool (the error, if any, is raised
    there)."""
    if kind == "animation":
        why = str(exc) if isinstance(exc, HorizonError) else f"{type(exc).__name__}: {exc}"
        results[name] = {"name": name, "failure": f"analysis failed: {why}"}
