"""``horizon sweep CONFIG``: many runs over a grid or a list, on a local pool or a Dask cluster.

A TOML file describes the points::

    [defaults]                # optional: applies to every point
    duration_s = 30.0

    [grid]                    # every combination of the lists (scalars are single values)
    kind = "jsbsim"           # "jsbsim" (a scenario script) or "ramp" (the paper's linear ramp)
    script = ["turn_entry_25deg_1s_case_b.xml"]   # relative to the config file, or to scripts/
    bank_deg = [20, 25]       # jsbsim: rewrites the script's roll-in command
    roll_in_time_s = [1.0]    # jsbsim: the roll-in command's ramp time; ramp: time to the bank
    speed_kmh = [300]         # and altitude_m (absent: the initialization file's)
    case = ["b"]              # a: constant angle of attack, b: constant speed
    aircraft = ["a5m4"]
    eps_per_s = [0.0833333]
    alpha_deg = [2, 3, 5]

    [[point]]                 # and/or explicit points
    kind = "ramp"
    bank_deg = 25
    ...

Each point runs alone (a failure is recorded with its error and the others go on); its result is
written to ``DIR/points/<id>.json`` as soon as it is done, so an interrupted sweep resumes where
it stopped. ``DIR/results.csv`` (one row per point, in the config's order) and
``DIR/summary.png`` are rebuilt from those files. Results do not depend on the executor or the
order: every point is a pure function of its parameters.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.core import interrupts
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import HorizonError, UserInputError

from .sweep_files import check_point_steps, read_config, stored_result, write_atomic, write_results

__all__ = [
    "PointsNotRunError",
    "load_config",
    "run_point",
    "run_sweep",
]


KINDS = ("jsbsim", "ramp")
DEFAULTS: dict[str, Any] = {
    "kind": "jsbsim",
    "script": "turn_entry_25deg_1s_case_b.xml",
    "bank_deg": 25.0,
    "roll_in_time_s": 1.0,
    "speed_kmh": 300.0,
    "case": "b",
    "aircraft": "a5m4",
    "eps_per_s": 1.0 / 12.0,
    "alpha_deg": 3.0,
    "duration_s": 30.0,
    "left": False,
}
#: The keys a point may give: the defaulted ones, and the altitude (absent: the initialization file's).
KEYS = {*DEFAULTS, "altitude_m"}


@dataclass(frozen=True)
class Point:
    index: int
    params: dict[str, Any]

    @property
    def id(self) -> str:
        """A stable id from the parameters (not the order), so results key on what was run."""
        blob = orjson.dumps(self.params, option=orjson.OPT_SORT_KEYS)
        return hashlib.sha256(blob).hexdigest()[:16]


def load_config(
    path: str | Path,
    root: Path | None = None,
    max_points: int | None = None,
    defaults: dict[str, Any] | None = None,
    max_steps: int | None = None,
) -> tuple[list[Point], Path]:
    """Parse a sweep config into points (validated; errors name the file and the key).

    Parameters
    ----------
    path
        The TOML config.
    root
        A user's JSBSim root, where the points' scripts are looked for after the config's own folder.
    max_points
        A grid of more than this many points (default :data:`~horizon_plugin.core.limits.MAX_POINTS`) is
        refused before it is expanded.
    defaults
        Values for the points whose config gives none (the command line's ``--speed-kmh``,
        ``--altitude-m``): they replace the built-in defaults, the config's own values win.
    max_steps
        A point of more steps than this (default :data:`~horizon_plugin.core.limits.MAX_STEPS`) is
        refused before any point runs.

    Returns
    -------
    tuple of list of Point and Path
        The points, and the config's folder.
    """
    from horizon_plugin.core.limits import check_points

    p = Path(path)
    data = read_config(p)
    unknown_sections = set(data) - {"defaults", "grid", "point"}
    if unknown_sections:
        raise UserInputError(
            f"{p}: unknown section(s) {sorted(unknown_sections)}; expected defaults, grid, point"
        )
    if not isinstance(data.get("point", []), list):
        raise UserInputError(f"{p}: point must be an array of tables ([[point]] entries)")
    base = dict(DEFAULTS)
    base.update({k: v for k, v in (defaults or {}).items() if v is not None})
    base.update(_check(p, "defaults", data.get("defaults", {})))
    raw: list[dict[str, Any]] = []
    if "grid" in data:
        grid = _check(p, "grid", data["grid"])
        keys = sorted(grid)
        values = [v if isinstance(v, list) else [v] for v in (grid[k] for k in keys)]
        check_points(str(p), math.prod(len(v) for v in values) + len(data.get("point", [])), max_points)
        for combo in itertools.product(*values):
            raw.append(dict(base, **dict(zip(keys, combo))))
    for i, pt in enumerate(data.get("point", [])):
        raw.append(dict(base, **_check(p, f"point[{i}]", pt)))
    if not raw:
        raise UserInputError(f"{p}: no points (expected a [grid] section or [[point]] entries)")
    points = []
    for i, params in enumerate(raw):
        _validate(p, i, params)
        for key in ("bank_deg", "roll_in_time_s", "speed_kmh", "eps_per_s", "alpha_deg", "duration_s"):
            params[key] = float(params[key])
        if params["kind"] == "jsbsim":
            params["script"] = str(_script_path(p.parent, params["script"], root))
        points.append(Point(i, params))
    check_point_steps(p, points, max_steps)
    return points, p.parent


def _check(path: Path, where: str, table: Any) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise UserInputError(f"{path}: [{where}] must be a table")
    bad = set(table) - KEYS
    if bad:
        raise UserInputError(
            f"{path}: [{where}] has unknown key(s) {sorted(bad)}; expected some of {sorted(KEYS)}"
        )
    return dict(table)


def _validate(path: Path, i: int, q: dict[str, Any]) -> None:
    def bad(key: str, expected: str) -> UserInputError:
        return UserInputError(f"{path}: point {i}: {key} = {q[key]!r}, expected {expected}")

    if q["kind"] not in KINDS:
        raise bad("kind", "'jsbsim' or 'ramp'")
    for key in ("script", "aircraft"):
        if not isinstance(q[key], str):
            raise bad(key, "a string (a file name)" if key == "script" else "a string (an aircraft name)")
    if q["case"] not in ("a", "b"):
        raise bad("case", "'a' or 'b'")
    for key, lo, hi in (
        ("bank_deg", 0.0, 80.0),
        ("roll_in_time_s", 0.05, 60.0),
        ("speed_kmh", 50.0, 1500.0),
        ("eps_per_s", 0.0, 10.0),
        ("alpha_deg", 0.01, 45.0),
        ("duration_s", 0.1, 36000.0),
        ("altitude_m", -500.0, 30000.0),  # given or not: absent, the initialization file's
    ):
        if key not in q:
            continue
        v = q[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and lo <= v <= hi):
            raise bad(key, f"a number in [{lo}, {hi}]")
    if not isinstance(q["left"], bool):
        raise bad("left", "true or false")


def _script_path(base: Path, name: str, root: Path | None = None) -> Path:
    from horizon_plugin.core.layout import find_shipped

    cand = base / name
    if cand.is_file():
        return cand.resolve()
    found = find_shipped(name, *([root] if root is not None else []))
    if found is not None and found.is_file():
        return found.resolve()
    return (base / name).resolve()  # reported as a failed point when run


def _scenario_copy(params: dict[str, Any], work: Path, root: Path | None = None) -> Path:
    """The point's script: its roll-in command, ramp time, mode, speed and altitude rewritten."""
    from horizon_plugin.flight import initialization_file_for, read_script_tree

    src = Path(params["script"])
    tree = read_script_tree(src)
    sign = -1.0 if params["left"] else 1.0
    for s in tree.getroot().iter("set"):
        name = s.get("name")
        if name == P.AP_BANK_CMD.name and s.get("value") not in (None, "0"):
            s.set("value", repr(sign * float(params["bank_deg"])))
            if s.get("action") == "FG_RAMP":
                s.set("tc", repr(0.5 * float(params["roll_in_time_s"])))
        if name == P.AP_MODE_CASE_A.name:
            s.set("value", "1" if params["case"] == "a" else "0")
    use = tree.getroot().find("use")
    init_src = initialization_file_for(src, root)
    if init_src is not None and use is not None:
        # the point's own initialization file, beside its script copy under a name no aircraft
        # folder holds (the aircraft's folder is searched first)
        itree = ET.parse(init_src)
        vt = itree.getroot().find("vt")
        if vt is not None:
            vt.set("unit", "FT/SEC")
            vt.text = f" {float(params['speed_kmh']) / 3.6 / 0.3048!r} "
        alt = itree.getroot().find("altitude")
        if alt is not None and params.get("altitude_m") is not None:
            alt.set("unit", "M")
            alt.text = f" {float(params['altitude_m'])!r} "
        point_init = f"{init_src.stem}_sweep_point"
        itree.write(work / f"{point_init}.xml")
        use.set("initialize", point_init)
    out = work / src.name
    tree.write(out)
    return out


def run_point(params: dict[str, Any], log_dir: str | None = None, root: str | None = None) -> dict[str, Any]:
    """One point, start to finish: returns its metrics, or its error (never raises for a bad point).

    Parameters
    ----------
    params
        The point's parameters (a config row).
    log_dir
        Keep the point's log in this folder (``--keep-logs``); else it is temporary.
    root
        A user's JSBSim root for the point's aircraft and initialization file.

    Returns
    -------
    dict
        ``status`` (``ok`` or ``failed``), the metrics or the ``error``.
    """
    from horizon_plugin.analysis.metrics import ANALYSIS_TOPICS, run_metrics, series
    from horizon_plugin.instrument.gyro import HorizonParams
    from horizon_plugin.log import read_log

    pid = Point(0, params).id
    out: dict[str, Any] = {"status": "failed", "error": None}
    with interrupts.task(), tempfile.TemporaryDirectory(prefix="horizon-sweep-") as tmp:
        work = Path(tmp)
        log = (Path(log_dir) / f"{pid}.mcap") if log_dir else work / f"{pid}.mcap"
        try:
            inst = HorizonParams(
                eps_per_s=float(params["eps_per_s"]), alpha_rad=math.radians(params["alpha_deg"])
            )
            if params["kind"] == "ramp":
                from horizon_plugin.analysis.runs import log_ramp
                from horizon_plugin.paper import model as paper
                from horizon_plugin.paper.ramp import RampSpec

                c = paper.c_for_bank(
                    params["bank_deg"], params["roll_in_time_s"], params["case"], params["speed_kmh"] / 3.6
                )
                spec = RampSpec(
                    c,
                    params["case"],
                    float(params["bank_deg"]),
                    float(params["duration_s"]),
                    left=bool(params["left"]),
                    v_m_s=params["speed_kmh"] / 3.6,
                )
                log_ramp(spec, inst, log)
            else:
                from horizon_plugin.analysis.runs import run_script

                root_dir = Path(root) if root is not None else None
                script = _scenario_copy(params, work, root_dir)
                run_script(
                    script,
                    log,
                    aircraft=params["aircraft"],
                    params=inst,
                    duration_s=float(params["duration_s"]),
                    root=root_dir,
                )
            flown = series(read_log(log, topics=ANALYSIS_TOPICS))
            m = run_metrics(flown)
            out.update(
                status="ok",
                bank_at_1s_deg=m.bank_at_1s_deg,
                E_1s_rad=m.E_1s_rad,
                E_10s_rad=m.E_10s_rad,
                tilt_180_rad=m.tilt_after_turn_rad.get("180", math.nan),
                max_tilt_rad=m.max_tilt_rad,
                peak_roll_error_deg=m.peak_roll_error_deg,
                peak_pitch_error_deg=m.peak_pitch_error_deg,
                steps=len(flown.t_s) - 1,
                log=str(log) if log_dir else None,
            )
        except HorizonError as exc:
            out["error"] = str(exc)
        except Exception as exc:  # a point must never stop the sweep
            out["error"] = f"{type(exc).__name__}: {exc}"
    return out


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
                f"{len(not_run)} of {len(points)} points were not run (their worker stopped: {why}); "
                f"they are not stored as failed: run the same sweep again to run them ({out_dir / 'results.csv'} "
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
