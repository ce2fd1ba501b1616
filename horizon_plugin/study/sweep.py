"""``horizon sweep CONFIG``: many runs over a grid or a list, on a local pool or a Dask cluster.

The config is read by :mod:`.sweep_config` (its format is there); each point is run by
:mod:`.sweep_point`.

Each point runs alone (a failure is recorded with its error and the others go on); its result is
written to ``DIR/points/<id>.json`` as soon as it is done, so an interrupted sweep resumes where
it stopped. ``DIR/results.csv`` (one row per point, in the config's order) and
``DIR/summary.png`` are rebuilt from those files. Results do not depend on the executor or the
order: every point is a pure function of its parameters.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.core.errors import HorizonError, UserInputError

from .sweep_config import DEFAULTS, Point, load_config
from .sweep_files import stored_result, write_atomic, write_results
from .sweep_point import run_point

__all__ = [
    "PointsNotRunError",
    "load_config",
    "run_point",
    "run_sweep",
]


#: The kinds of file a sweep writes in DIR (a foreign one of these kinds is refused unless --force).
SWEEP_OUTPUTS = ("results.csv", "summary.png", "points/*", "logs/*")


class PointsNotRunError(HorizonError):
    """Points whose worker stopped (killed, or its pool broke): not stored, a re-run runs them."""

    exit_status = 1


def run_sweep(
    config: str | Path,
    out: str | Path,
    executor: Executor | None = None,
    jobs: int | None = None,
    keep_logs: bool = False,
    progress: bool = True,
    on_result: Callable[[Point, dict[str, Any]], None] | None = None,
    root: str | Path | None = None,
    max_points: int | None = None,
    force: bool = False,
    defaults: dict[str, Any] | None = None,
    max_steps: int | None = None,
) -> list[dict[str, Any]]:
    """Run every point not already done; return the rows of ``results.csv`` (config order).

    ``out`` is held by a lock (a second sweep on it is refused) and marked as a sweep's folder
    (``.horizon-sweep.json``); a folder with other files, or with the results of another config, is
    refused unless ``force`` (nothing is ever removed). Only a point that ran to its end is stored
    (``points/<id>.json``, ``ok`` or ``failed``); a point whose worker was interrupted or killed is
    not, so a re-run runs it. On SIGINT or SIGTERM the workers stop at a step, the finished points
    are kept and ``results.csv`` is written, then the interrupt is raised.

    Parameters
    ----------
    config
        The TOML config.
    out
        The output folder.
    executor
        Run the points on this executor (e.g. a Dask client's); default a local process pool.
    jobs
        Worker processes of the local pool (default: the machine's cores).
    keep_logs
        Keep every point's log in ``out/logs``.
    progress
        Show a progress bar.
    on_result
        Called with each point and its result as it finishes.
    root
        A user's JSBSim root (scripts, aircraft, initialization files looked up there first).
    max_points
        The grid bound (default :data:`~horizon_plugin.core.limits.MAX_POINTS`).
    force
        Write into a folder holding other files or another sweep's results.
    defaults
        As :func:`load_config`'s: the points' values where the config gives none.
    max_steps
        The bound on each point's steps (default :data:`~horizon_plugin.core.limits.MAX_STEPS`).

    Returns
    -------
    list of dict
        The rows of ``results.csv``.

    Raises
    ------
    PointsNotRunError
        If workers died (not interrupted) and some points were not run.
    """
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    from horizon_plugin.core.ownership import OwnedDir
    from horizon_plugin.flight import check_root

    root_dir = check_root(root)
    root_str = str(root_dir) if root_dir is not None else None

    points, _base = load_config(config, root_dir, max_points, defaults, max_steps)
    owned = OwnedDir(out, "sweep", SWEEP_OUTPUTS, force=True).acquire()
    try:
        out_dir = owned.out
        _check_same_sweep(owned, points, force)
        (out_dir / "points").mkdir(parents=True, exist_ok=True)
        log_dir = out_dir / "logs" if keep_logs else None
        if log_dir is not None:
            log_dir.mkdir(exist_ok=True)
        owned.previous["points"] = sorted({p.id for p in points} | set(owned.previous.get("points", [])))
        _write_marker(owned, points)
        done = set()
        for p in points:
            stored = out_dir / "points" / f"{p.id}.json"
            res, why = stored_result(stored, p.params)
            if res is not None:
                done.add(p.id)
            elif why is not None:  # cut or damaged: its point runs again (and is stored anew)
                sys.stderr.write(f"horizon sweep: {stored}: {why}; point {p.index} is run again\n")
        todo = [p for p in points if p.id not in done]
        own = executor is None
        if own:
            import multiprocessing

            from horizon_plugin.core.interrupts import worker_init
            from horizon_plugin.core.limits import default_jobs

            executor = ProcessPoolExecutor(
                jobs or default_jobs(),
                mp_context=multiprocessing.get_context("spawn"),
                initializer=worker_init,
            )
        assert executor is not None
        bar = tqdm(
            total=len(points),
            initial=len(points) - len(todo),
            desc="sweep",
            unit="point",
            disable=not progress,
        )
        not_run: list[tuple[Point, str]] = []
        interrupted = True
        try:
            _run_points(executor, todo, out_dir, log_dir, on_result, bar, not_run, own, root_str)
            interrupted = False
        finally:
            bar.close()
            if own:
                executor.shutdown(wait=True, cancel_futures=True)
            # interrupted: the table now, the figure at the resume (drawing it would delay the stop)
            rows = write_results(points, out_dir, sorted(DEFAULTS), figure=not interrupted)
        if not_run:
            _p, why = not_run[0]
            raise PointsNotRunError(
                f"{len(not_run)} of {len(points)} points were not run (their worker stopped: {why}); they "
                f"are not stored as failed: run the same sweep again to run them ({out_dir / 'results.csv'} "
                f"holds the {len(rows)} finished)"
            )
        return rows
    finally:
        owned.release()


def _check_same_sweep(owned: Any, points: list[Point], force: bool) -> None:
    """Refuse a folder holding files, or finished results, of something other than this sweep."""
    out = owned.out
    if force:
        return
    if not owned.manifest_path.is_file():
        present = sorted(f for f in owned.foreign)
        if present:
            raise UserInputError(
                f"--out {out}: not empty ({len(present)} files, e.g. {present[0]}) and not a sweep's folder "
                f"(no {owned.manifest_path.name}); choose a new folder, or pass --force (nothing is removed)"
            )
        return
    before = set(owned.previous.get("points", []))
    if (out / "results.csv").is_file() and before and not before & {p.id for p in points}:
        raise UserInputError(
            f"--out {out}: holds the finished results of another sweep (none of this config's points); "
            "choose a new folder, or pass --force to add this sweep's results to it"
        )


def _write_marker(owned: Any, points: list[Point]) -> None:
    from horizon_plugin import __version__

    blob = orjson.dumps(
        {"tool": "horizon sweep", "version": __version__, "points": owned.previous["points"]},
        option=orjson.OPT_INDENT_2,
    )
    write_atomic(owned.manifest_path, blob)


def _run_points(
    executor: Executor,
    todo: list[Point],
    out_dir: Path,
    log_dir: Path | None,
    on_result: Callable[[Point, dict[str, Any]], None] | None,
    bar: Any,
    not_run: list[tuple[Point, str]],
    own: bool,
    root: str | None = None,
) -> None:
    """Submit the points and store each as it finishes; interrupted or killed work is not stored."""
    from concurrent.futures import FIRST_COMPLETED, CancelledError, wait

    from horizon_plugin.core.interrupts import check as check_interrupt
    from horizon_plugin.core.interrupts import stop_children

    futs = {executor.submit(run_point, p.params, str(log_dir) if log_dir else None, root): p for p in todo}
    pending = set(futs)
    interrupt: BaseException | None = None
    try:
        while pending:
            check_interrupt()  # SIGINT/SIGTERM to this process: stop now, not at the end
            done, pending = wait(pending, timeout=0.05, return_when=FIRST_COMPLETED)
            for fut in done:
                p = futs[fut]
                try:
                    res = fut.result()
                except KeyboardInterrupt as exc:  # the worker got the signal (a group SIGTERM)
                    interrupt = interrupt or exc
                    continue
                except (Exception, CancelledError) as exc:  # the worker died: not the point's failure
                    not_run.append((p, f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__))
                    continue
                if not isinstance(res, dict) or "status" not in res:
                    not_run.append((p, f"the worker returned {type(res).__name__}"))
                    continue
                write_atomic(
                    out_dir / "points" / f"{p.id}.json",
                    orjson.dumps({"params": p.params, "result": res}, option=orjson.OPT_SORT_KEYS),
                )
                if on_result is not None:
                    on_result(p, res)
                bar.update()
            if interrupt is not None:
                raise interrupt
    except BaseException:
        for fut in pending:
            fut.cancel()
        if own:
            stop_children()  # each stops at a step boundary; its point is not stored
        raise
