"""The ``horizon`` commands: each takes the parsed command line, calls the library, returns the exit status.

:mod:`horizon_plugin.cli.main` owns the parser and the top-level error handling; this module owns what
each command does with its arguments (outputs checked before anything is flown or written).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.outputs import check_sweep_out, file_out, log_out, out_dir, refuse_existing

from .instrument_args import instrument_choice

__all__ = [
    "PAPER_OUTPUTS",
    "cmd_bench",
    "cmd_compare",
    "cmd_compensate",
    "cmd_export_fmu",
    "cmd_export_system",
    "cmd_paper",
    "cmd_ramp",
    "cmd_run",
    "cmd_study",
    "cmd_sweep",
    "emit",
    "instrument_params",
    "print_json",
]


def print_json(obj: Any) -> None:
    """Print one JSON object on stdout (NaN as null).

    Parameters
    ----------
    obj
        The object.
    """
    sys.stdout.write(orjson.dumps(obj, option=orjson.OPT_SERIALIZE_NUMPY).decode() + "\n")


def emit(as_json: bool, obj: Any, text: Callable[[], str]) -> None:
    """One JSON object on stdout (``--json``), or the human text.

    Parameters
    ----------
    as_json
        Print ``obj`` as JSON instead of the text.
    obj
        The command's result.
    text
        Makes the human text (called only when it is printed).
    """
    if as_json:
        print_json(obj)
    else:
        sys.stdout.write(text())


# -- commands -------------------------------------------------------------
def cmd_paper(args: argparse.Namespace) -> int:
    """``horizon paper``: reproduce the paper's Tables 2-4 and errors at 1 s (written with ``--out``)."""
    from horizon_plugin.paper import report as paper_report
    from horizon_plugin.paper import tables as paper_tables

    rep = paper_tables.reproduce()
    if args.out:
        out = out_dir(args.out)
        refuse_existing([out / n for n in PAPER_OUTPUTS], args.force)
        paper_report.write_csv(rep, out / "paper_rows.csv")
        paper_report.write_summary_csv(rep, out / "paper_summary.csv")
        (out / "paper.txt").write_text(paper_report.to_text(rep))
        (out / "paper.json").write_bytes(
            orjson.dumps(paper_report.to_json_obj(rep), option=orjson.OPT_INDENT_2)
        )
        from horizon_plugin.figures import plots

        plots.paper_figure(rep, out / "paper_xy.png")
    if args.json:
        print_json(paper_report.to_json_obj(rep))
    else:
        sys.stdout.write(paper_report.to_text(rep))
        if args.out:
            sys.stdout.write(
                f"wrote {args.out}/paper_rows.csv, paper_summary.csv, paper.txt, paper.json, paper_xy.png\n"
            )
    return 0


PAPER_OUTPUTS = ("paper_rows.csv", "paper_summary.csv", "paper.txt", "paper.json", "paper_xy.png")


def instrument_params(args: argparse.Namespace) -> Any:
    """The instrument of a command that flies no aircraft (a named location or latitude refused)."""
    choice = instrument_choice(args)
    choice.require_resolved(args.command)
    return choice.params()


def cmd_ramp(args: argparse.Namespace) -> int:
    """``horizon ramp``: fly the paper's linear-ramp turn entry through the instrument and log it."""
    from horizon_plugin.paper import ramp
    from horizon_plugin.report.run_text import run_summary_text

    spec = ramp.RampSpec(
        args.c,
        args.case,
        args.bank_deg,
        args.duration_s,
        left=args.left,
        dt_s=args.dt_s,
        lead_in_s=args.lead_in_s,
        v_m_s=args.speed_kmh / 3.6,
    )
    params = instrument_params(args)
    from horizon_plugin.core.limits import check_steps

    check_steps("--duration-s / --dt-s", args.duration_s, args.dt_s, args.max_steps)
    out = log_out(args.out, args.force)
    from horizon_plugin.analysis.runs import log_ramp

    summary = log_ramp(spec, params, out)
    obj = {
        "log": str(out),
        **summary.to_dict(),
        "c_rad_s2": spec.c_rad_s2,
        "case": spec.case,
        "bank_deg": spec.bank_deg,
        "left": spec.left,
        "roll_in_time_s": spec.roll_in_time_s,
    }
    emit(args.json, obj, lambda: run_summary_text(obj))
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """``horizon run``: a JSBSim co-simulation of a scenario, the instrument resolved from the aircraft."""
    from horizon_plugin.report.run_text import run_summary_text

    choice = instrument_choice(args)
    from horizon_plugin.core.limits import MAX_STEPS
    from horizon_plugin.flight import check_run_size

    check_run_size(args.script, args.duration_s, args.max_steps, args.root)
    out = log_out(args.out, args.force) if args.out else None
    from horizon_plugin.analysis.runs import run_script

    res = run_script(
        args.script,
        out,
        aircraft=args.aircraft,
        params=choice.params(),
        verbose=args.verbose,
        duration_s=args.duration_s,
        native=args.native,
        root=args.root,
        location_name=choice.location_name,
        latitude_from_flight=choice.latitude_from_flight,
        roll_in_start_s=args.roll_in_start_s,
        speed_kmh=args.speed_kmh,
        altitude_m=args.altitude_m,
        max_steps=MAX_STEPS if args.max_steps is None else args.max_steps,
    )
    obj = res.to_dict()
    if args.json:
        for w in res.warnings:  # stdout holds the JSON alone; its "warnings" repeat these
            sys.stderr.write(f"warning: {w}\n")
        print_json(obj)
    else:
        sys.stdout.write(run_summary_text(obj))
        t = res.trim
        if t is not None:
            sys.stdout.write(
                f"  {res.aircraft}, trimmed at {t.tas_m_s * 3.6:.1f} km/h, {t.altitude_m:.0f} m "
                f"(alpha {math.degrees(t.alpha_rad):.2f} deg, throttle {t.throttle_norm:.3f}): "
                f"{t.method}; {res.wall_s:.2f} s wall\n"
            )
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """``horizon compare``: realistic against linear-ramp runs: figures, tables, report."""
    from horizon_plugin.analysis.compare import compare, output_files
    from horizon_plugin.figures import plots
    from horizon_plugin.report.comparison import comparison_markdown
    from horizon_plugin.report.summary import summary_rows, summary_text

    out = out_dir(args.out)
    refuse_existing(output_files(out, args.logs), args.force)
    cmp = compare(args.logs)
    figures: dict[str, list[str]] = {}
    for pair in cmp.pairs:
        figures[pair.real.name] = plots.scenario_figures(pair, out)
    (out / "report.md").write_text(comparison_markdown(cmp, figures))
    rows = summary_rows(cmp)
    if args.json:
        print_json(
            {
                "report": str(out / "report.md"),
                "summary": [r.to_dict() for r in rows],
                "runs": [p.real_metrics.to_dict() for p in cmp.pairs],
                "differences": {p.real.name: p.diffs for p in cmp.pairs},
            }
        )
    else:
        sys.stdout.write(summary_text(rows))
        sys.stdout.write(f"wrote {out / 'report.md'} and its figures\n")
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    """``horizon study``: every scenario, its matched ramps, the sensitivity and options tables, report."""
    import atexit
    import gc

    from horizon_plugin.flight import check_root, scenario_scripts
    from horizon_plugin.loop.manoeuvres import SPEED_CHANGES
    from horizon_plugin.report.summary import summary_text
    from horizon_plugin.study.run import run_study

    # the flights in memory, numba, scipy and matplotlib are not scanned by the interpreter's last
    # garbage collections at exit (~0.25 s); the operating system reclaims the process whole
    atexit.register(gc.freeze)
    root = check_root(args.root)
    scripts = None
    folder = args.scripts or (str(root / "scripts") if root is not None else None)
    if folder:
        scripts = scenario_scripts(folder)
        if not scripts:
            raise UserInputError(
                f"{folder}: no JSBSim scripts there (expected *.xml with a <runscript> root)"
            )
    from horizon_plugin.flight import check_study_size
    from horizon_plugin.study.tasks import select_scenarios

    which = args.set or ("all" if scripts is not None else "paper")
    scripts = select_scenarios(scripts if scripts is not None else scenario_scripts(), which)
    if not scripts:
        raise UserInputError(f"--set {which}: no scenario of that set to fly")
    check_study_size(scripts, args.max_steps)
    res = run_study(
        args.out,
        scripts=scripts,
        aircraft=args.aircraft,
        quiet=args.json,
        root=root,
        force=args.force,
        speed_kmh=args.speed_kmh,
        altitude_m=args.altitude_m,
    )
    if args.json:
        print_json(
            {
                "out": str(res.out),
                "summary": [r.to_dict() for r in res.summary],
                "acceleration": [a.to_dict() for a in res.acceleration],
                "closed_loop": [r.to_dict() for r in res.closed_loop],
                "vacuum_failure": [r.to_dict() for r in res.vacuum_failure],
                "flights": res.flights,
                "failures": res.failures,
            }
        )
    else:
        sys.stdout.write(summary_text(res.summary))
        for f in res.flights:
            if f["kind"] not in ("turn entry", *SPEED_CHANGES):
                sys.stdout.write(f"{f['name']}: {f['sentence']}\n")
        sys.stdout.write(f"report: {res.out / 'report.md'} (one page: {res.out / 'report.html'})\n")
        for name, why in res.failures:
            sys.stderr.write(f"horizon study: scenario {name} failed: {why}\n")
    for f in res.flights:
        for w in f["warnings"]:
            sys.stderr.write(f"horizon study: warning: scenario {f['name']}: {w}\n")
    if not (res.summary or res.acceleration or res.closed_loop or res.vacuum_failure or res.flights):
        sys.stderr.write("horizon study: no scenario was flown and analysed; the report says nothing\n")
        return 1
    return 1 if res.failures else 0


def cmd_bench(args: argparse.Namespace) -> int:
    """``horizon bench``: the plugin's speed against bare JSBSim, in one process."""
    from horizon_plugin.study import bench

    def progress(msg: str) -> None:
        if not args.json:
            sys.stderr.write(f"\r  {msg:<40}")
            sys.stderr.flush()

    if args.out:
        file_out(args.out, args.force, "e.g. bench.json")
    from horizon_plugin.core.limits import check_steps

    check_steps("bench", args.duration_s * args.repeats * 4, 1 / 120, None)
    from horizon_plugin.paper.ramp import DEFAULT_LEAD_IN_S

    if not args.duration_s > DEFAULT_LEAD_IN_S:  # the ramp variant's lead-in, refused before any run
        raise UserInputError(
            f"--duration-s {args.duration_s:g}: expected a flight longer than the ramp's "
            f"{DEFAULT_LEAD_IN_S:g} s lead-in"
        )
    res = bench.run_bench(repeats=args.repeats, duration_s=args.duration_s, progress=progress)
    if not args.json:
        sys.stderr.write("\r" + " " * 44 + "\r")
    if args.out:
        Path(args.out).write_bytes(orjson.dumps(res, option=orjson.OPT_INDENT_2))
    emit(args.json, res, lambda: bench.to_text(res))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """``horizon sweep``: many runs over a grid, on a local pool or Dask."""
    from horizon_plugin.core.layout import find_shipped
    from horizon_plugin.flight import check_root
    from horizon_plugin.study.sweep import load_config, run_sweep

    config = find_shipped(args.config) or Path(args.config)
    defaults = {"speed_kmh": args.speed_kmh, "altitude_m": args.altitude_m}
    load_config(
        config, check_root(args.root), args.max_points, defaults, args.max_steps
    )  # a bad config is refused before any connection
    check_sweep_out(args.out)
    executor = None
    from horizon_plugin.study.scheduler import dask_client

    client = (
        dask_client(args.scheduler, args.tls_ca_file, args.tls_cert_file, args.tls_key_file)
        if args.scheduler is not None
        else None
    )
    if client is not None:
        executor = client.get_executor()
    try:
        rows = run_sweep(
            config,
            args.out,
            executor=executor,
            jobs=args.jobs,
            keep_logs=args.keep_logs,
            progress=not args.json,
            root=args.root,
            max_points=args.max_points,
            force=args.force,
            defaults=defaults,
            max_steps=args.max_steps,
        )
    finally:
        if client is not None:
            client.close()
    failed = [r for r in rows if r["status"] != "ok"]
    if args.json:
        print_json(
            {
                "results": str(Path(args.out) / "results.csv"),
                "points": len(rows),
                "failed": len(failed),
                "rows": rows,
            }
        )
    else:
        sys.stdout.write(f"{len(rows)} points, {len(failed)} failed: {Path(args.out) / 'results.csv'}\n")
        for r in failed:
            sys.stdout.write(f"  point {r['point']} failed: {r['error']}\n")
    return 1 if failed else 0


def cmd_export_system(args: argparse.Namespace) -> int:
    """``horizon export-system``: the instrument as a JSBSim ``<system>`` file."""
    from horizon_plugin.export.native import check_property_path, write_system

    out = file_out(args.out, args.force, f"e.g. {args.out}/gyro_horizon.xml")
    # a leading "/" is kept: the root of the property tree (FlightGear's global tree)
    prefix = check_property_path(args.prefix.rstrip("/"), "--prefix")
    suction = check_property_path(args.suction_property, "--suction-property")
    write_system(out, instrument_params(args), prefix, suction=suction)
    sys.stdout.write(
        f'wrote {out}: include it in an aircraft with <system file="{out.stem}"/> '
        f"(in the aircraft's Systems/ folder)\n"
    )
    return 0


def cmd_export_fmu(args: argparse.Namespace) -> int:
    """``horizon export-fmu``: the instrument as an FMI 2.0 co-simulation FMU (:mod:`..export.fmu`)."""
    from horizon_plugin.export.fmu import check_fmu_out, export_fmu

    params = instrument_params(args)
    res = export_fmu(check_fmu_out(args.out, args.force), params)
    sys.stdout.write(
        f"wrote {res.path} ({res.size_bytes / 1000:.0f} kB, FMI 2.0 co-simulation): it runs in a Python "
        ">= 3.11 with horizon_plugin installed (README: The horizon as an FMU)\n"
    )
    return 0


#: A JSBSim property path: names of letters, digits, '_' and '-', joined by '/' (no '.', no '..').
def cmd_compensate(args: argparse.Namespace) -> int:
    """``horizon compensate``: the compensating tilt that best cancels a turn's error, from the model."""
    from horizon_plugin.analysis.compensation import optimal_tilt

    params = instrument_params(args)
    for flag, value in (("--turn-s", args.turn_s), ("--speed-kmh", args.speed_kmh), ("--c", args.c)):
        if not (math.isfinite(value) and value > 0):
            raise UserInputError(f"{flag} {value!r}: expected a positive number")
    r = optimal_tilt(
        params,
        math.radians(args.bank_deg),
        args.speed_kmh / 3.6,
        args.c,
        args.turn_s,
        max_steps=args.max_steps,
    )
    obj = {
        **r.to_dict(),
        "optimal_tilt_deg": math.degrees(r.optimal_tilt_rad),
        "small_angle_tilt_deg": math.degrees(r.small_angle_tilt_rad),
    }

    def text() -> str:
        d = math.degrees
        return (
            f"compensating tilt for a {args.bank_deg:g} deg turn at {args.speed_kmh:g} km/h (turn rate "
            f"{d(r.turn_rate_rad_s):.3f} deg/s): {d(r.optimal_tilt_rad):.3f} deg forward (small-angle "
            f"eps*alpha/Omega: {d(r.small_angle_tilt_rad):.3f} deg)\n  largest tilt "
            f"{d(r.max_tilt_uncompensated_rad):.3f} -> {d(r.max_tilt_rad):.3f} deg, E at 1 s "
            f"{d(r.E_1s_uncompensated_rad):.4f} -> {d(r.E_1s_rad):.4f} deg, tilt after {args.turn_s:g} s "
            f"{d(r.tilt_end_uncompensated_rad):.3f} -> {d(r.tilt_end_rad):.3f} deg\n  fly it with "
            f"--compensating-tilt-deg {d(r.optimal_tilt_rad):.4f}\n"
        )

    emit(args.json, obj, text)
    return 0
