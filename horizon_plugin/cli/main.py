"""The ``horizon`` command line: parses arguments and calls the library, nothing more."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from horizon_plugin import __version__
from horizon_plugin.core.errors import HorizonError
from horizon_plugin.core.properties import OUT_PREFIX, VACUUM_SUCTION

from . import commands_pictures, commands_report
from .commands import (
    cmd_bench,
    cmd_compare,
    cmd_compensate,
    cmd_export_fmu,
    cmd_export_system,
    cmd_paper,
    cmd_ramp,
    cmd_run,
    cmd_study,
    cmd_sweep,
)
from .commands_logs import cmd_import, cmd_info, cmd_recover, cmd_replay
from .instrument_args import add_instrument_args

__all__ = [
    "build_parser",
    "main",
]


def _json_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (nothing else)")


def _flight_args(p: argparse.ArgumentParser, where: str = "in place of the initialization file's") -> None:
    """The initial condition's speed and altitude in place of the initialization file's."""
    p.add_argument("--speed-kmh", type=float, metavar="V", help=f"fly at this true airspeed, km/h, {where}")
    p.add_argument(
        "--altitude-m", type=float, metavar="H", help=f"fly at this altitude above sea level, m, {where}"
    )


def _root_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--root",
        metavar="DIR",
        help="a JSBSim root (aircraft/, engine/, systems/, scripts/) searched before the project's "
        "aircraft and scenarios and JSBSim's stock aircraft",
    )


# -- the parser -----------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"horizon: {message} (see 'horizon --help')\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The ``horizon`` argument parser: every command and option, each with its help."""
    p = _Parser(
        prog="horizon",
        description="How wrong an air-driven (Sperry) gyro horizon reads as an aircraft "
        "enters and flies a turn: the instrument, the founding paper, a JSBSim co-simulation, MCAP logs "
        "and the study. Start with 'horizon study'.",
    )
    p.add_argument("--version", action="version", version=f"horizon_plugin {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")

    sp = sub.add_parser("paper", help="reproduce the founding paper's Tables 2-4 and errors at 1 s")
    _json_arg(sp)
    sp.add_argument("--out", metavar="DIR", help="also write CSV, text, JSON and a PNG here")
    sp.set_defaults(func=cmd_paper)

    sp = sub.add_parser("ramp", help="the paper's linear-ramp turn entry through the instrument, no FDM")
    sp.add_argument("--c", type=float, required=True, metavar="C", help="ramp rate of the turn rate, rad/s^2")
    sp.add_argument(
        "--case", choices=["a", "b"], required=True, help="a: constant angle of attack, b: constant speed"
    )
    sp.add_argument("--bank-deg", type=float, required=True, metavar="B", help="steady bank, deg")
    sp.add_argument("--left", action="store_true", help="a left turn")
    sp.add_argument(
        "--duration-s", type=float, default=60.0, metavar="S", help="simulated time, s (default 60)"
    )
    sp.add_argument("--dt-s", type=float, default=1 / 120, metavar="DT", help="step, s (default 1/120)")
    sp.add_argument(
        "--lead-in-s", type=float, default=2.0, metavar="S", help="level flight first, s (default 2)"
    )
    sp.add_argument("--speed-kmh", type=float, default=300.0, metavar="V", help="speed, km/h (default 300)")
    sp.add_argument("--out", required=True, metavar="LOG", help="the MCAP log to write")
    _json_arg(sp)
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_ramp)

    sp = sub.add_parser("run", help="one JSBSim co-simulation run of a scenario script")
    sp.add_argument(
        "script", metavar="SCRIPT", help="a JSBSim script (e.g. scripts/turn_entry_25deg_1s_case_b.xml)"
    )
    sp.add_argument("--aircraft", metavar="NAME", help="fly this JSBSim aircraft instead of the script's")
    sp.add_argument("--out", metavar="LOG", help="the MCAP log to write")
    sp.add_argument("--duration-s", type=float, metavar="S", help="stop after this much simulated time")
    sp.add_argument("--verbose", action="store_true", help="show JSBSim's console output")
    sp.add_argument(
        "--native",
        action="store_true",
        help="fly the exported JSBSim system (export-system, with these parameters) aboard the aircraft "
        "instead of the Python instrument; the log records which",
    )
    sp.add_argument(
        "--roll-in-start-s",
        type=float,
        metavar="S",
        help="the roll-in starts at this time, s (default: the script's ap/roll-in-start-s, else found "
        "from the flight: the bank passing 10 deg from below 5 deg)",
    )
    _flight_args(sp)
    _root_arg(sp)
    _json_arg(sp)
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("export-system", help="the instrument as a JSBSim <system> file")
    sp.add_argument("--out", required=True, metavar="FILE", help="the <system> XML file to write")
    sp.add_argument(
        "--prefix",
        default=OUT_PREFIX,
        metavar="PATH",
        help="property prefix of its inputs and outputs (default instrumentation/gyro-horizon; "
        "instrumentation/attitude-indicator: FlightGear's attitude indicator's inputs and outputs, "
        "with the rotor and air supply)",
    )
    sp.add_argument(
        "--suction-property",
        default=VACUUM_SUCTION.name,
        metavar="PATH",
        help="the suction the rotor reads, inHg, where the aircraft has it "
        "(default systems/vacuum/suction-inhg, FlightGear's)",
    )
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_export_system)

    sp = sub.add_parser("export-fmu", help="the instrument as an FMI 2.0 co-simulation FMU (pythonfmu)")
    sp.add_argument("--out", required=True, metavar="FILE", help="the .fmu file to write")
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_export_fmu)

    sp = sub.add_parser(
        "compensate", help="the compensating tilt that best cancels a turn's error, from the model"
    )
    sp.add_argument("--bank-deg", type=float, default=25.0, metavar="B", help="steady bank, deg (default 25)")
    sp.add_argument("--speed-kmh", type=float, default=300.0, metavar="V", help="speed, km/h (default 300)")
    sp.add_argument(
        "--c",
        type=float,
        default=0.05,
        metavar="C",
        help="roll-in ramp rate of the turn rate, rad/s^2 (default 0.05)",
    )
    sp.add_argument(
        "--turn-s", type=float, default=120.0, metavar="S", help="steady turn flown, s (default 120)"
    )
    _json_arg(sp)
    add_instrument_args(sp, options=False)
    sp.set_defaults(func=cmd_compensate)

    sp = sub.add_parser("compare", help="realistic vs linear-ramp runs: figures, tables, report")
    sp.add_argument("logs", nargs="+", metavar="LOG", help="MCAP logs of this project (JSBSim or ramp runs)")
    sp.add_argument("--out", required=True, metavar="DIR", help="folder for the report and figures")
    _json_arg(sp)
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser("study", help="the main job: every scenario, its matched ramps, the report")
    sp.add_argument("--out", default="logs/study", metavar="DIR", help="output folder (default logs/study)")
    sp.add_argument("--scripts", metavar="DIR", help="scenario folder (default the project's scripts/)")
    sp.add_argument("--aircraft", metavar="NAME", help="fly this aircraft instead of the scripts' own")
    sp.add_argument(
        "--set",
        choices=("paper", "beyond", "all"),
        help="which scenarios: paper (the open-loop turns, the founding question: the default for the "
        "project's scenarios), beyond (accelerations, flights on the instrument, the pump failure) or "
        "all (the default with --scripts or --root)",
    )
    _flight_args(sp)
    _root_arg(sp)
    _json_arg(sp)
    sp.set_defaults(func=cmd_study)

    sp = sub.add_parser("bench", help="speed of the plugin against bare JSBSim, in one process")
    sp.add_argument("--repeats", type=int, default=5, metavar="N", help="runs of each variant (default 5)")
    sp.add_argument(
        "--duration-s", type=float, default=120.0, metavar="S", help="simulated time (default 120)"
    )
    sp.add_argument("--out", metavar="FILE", help="also write the JSON result here")
    _json_arg(sp)
    sp.set_defaults(func=cmd_bench)

    sp = sub.add_parser("sweep", help="many runs over a grid (TOML), local pool or Dask")
    sp.add_argument(
        "config",
        metavar="CONFIG",
        help="a TOML sweep config (e.g. examples/sweep.toml, shipped with the package)",
    )
    sp.add_argument(
        "--out", required=True, metavar="DIR", help="folder for results.csv and per-point results"
    )
    sp.add_argument("-j", "--jobs", type=int, metavar="N", help="local worker processes (default: cores)")
    sp.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler address")
    sp.add_argument("--keep-logs", action="store_true", help="keep every point's log in DIR/logs")
    _flight_args(sp, "where the config gives none")
    _root_arg(sp)
    _json_arg(sp)
    sp.set_defaults(func=cmd_sweep)

    sp = sub.add_parser("info", help="what a log holds")
    sp.add_argument("log", metavar="LOG", help="an MCAP log of this project")
    _json_arg(sp)
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("replay", help="re-run the instrument on a log's recorded inputs")
    sp.add_argument("log", metavar="LOG", help="the MCAP log whose recorded inputs are replayed")
    sp.add_argument("--out", metavar="LOG2", help="write the replayed run as a new log")
    _json_arg(sp)
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_replay)

    _import_parser(sub)

    sp = sub.add_parser("recover", help="a valid log of everything before a truncation")
    sp.add_argument("log", metavar="LOG", help="a damaged or unfinished log (e.g. a .partial file)")
    sp.add_argument("--out", required=True, metavar="LOG2", help="the recovered log to write")
    _json_arg(sp)
    sp.set_defaults(func=cmd_recover)
    commands_pictures.add_parsers(sub)
    commands_report.add_parsers(sub)
    _safety_options(sub.choices)
    return p


def _import_parser(sub: Any) -> None:
    """``horizon import``: a real flight (PX4 ULog, ROS 2 MCAP) through the instrument (docs/import.md)."""
    sp = sub.add_parser("import", help="a recorded flight (PX4 ULog, ROS 2 MCAP Imu) through the instrument")
    sp.add_argument(
        "file", metavar="FILE", help="a PX4 ULog (.ulg) or an MCAP file with a sensor_msgs/msg/Imu topic"
    )
    sp.add_argument("--out", required=True, metavar="LOG", help="the MCAP log to write")
    sp.add_argument(
        "--rate-hz",
        type=float,
        metavar="HZ",
        help="the step's rate (default: the IMU's median rate, at most 250)",
    )
    sp.add_argument(
        "--segment", type=int, metavar="N", help="import gap-free segment N (0 = first; default: the longest)"
    )
    sp.add_argument(
        "--heading-rate",
        choices=["body-rates", "attitude"],
        default="body-rates",
        help="the heading rate from the body rates' Euler kinematics (default) or d(heading)/dt of the "
        "attitude",
    )
    sp.add_argument(
        "--imu-topic", metavar="TOPIC", help="MCAP: the sensor_msgs/msg/Imu topic (default: the first)"
    )
    sp.add_argument(
        "--attitude-topic",
        metavar="TOPIC",
        help="MCAP: an Imu, PoseStamped, PoseWithCovarianceStamped or Odometry topic for the attitude "
        "(default: the Imu's orientation, else the first pose or odometry topic)",
    )
    sp.add_argument(
        "--px4-imu",
        choices=["auto", "sensor_combined", "vehicle"],
        default="auto",
        help="ULog: body rates and specific force from sensor_combined, from vehicle_angular_velocity and "
        "vehicle_acceleration, or (auto) from these where logged as fast as sensor_combined",
    )
    sp.add_argument(
        "--max-file-bytes",
        type=int,
        metavar="N",
        help="refuse a recorded flight larger than N bytes before reading it (default 1 GiB)",
    )
    _json_arg(sp)
    add_instrument_args(sp)
    sp.set_defaults(func=cmd_import)


#: Commands that write outputs, and what --force lets them replace.
_FORCE_HELP = {
    "paper": "replace the files of an earlier 'paper --out' in DIR",
    "ramp": "replace an existing log at --out",
    "run": "replace an existing log at --out",
    "replay": "replace an existing log at --out",
    "recover": "replace an existing log at --out (the input is never touched)",
    "import": "replace an existing log at --out (the input is never touched)",
    "export-system": "replace an existing file at --out",
    "export-fmu": "replace an existing file at --out",
    "compare": "replace the report, figures and ramp logs of the same names in DIR",
    "study": "write into a folder the study did not make (nothing there is removed; files of an "
    "output's name are replaced)",
    "bench": "replace an existing file at --out",
    "sweep": "write into a folder that holds another sweep's results or other files (nothing is removed)",
}


def _safety_options(parsers: dict[str, argparse.ArgumentParser]) -> None:
    """--force on every command that writes, and the size bounds (limits.py) where a run can grow."""
    from horizon_plugin.core import limits

    for name, text in _FORCE_HELP.items():
        parsers[name].add_argument(
            "--force", action="store_true", help=text + "; without it an existing output is refused"
        )
    for name in ("run", "ramp", "study", "import", "compensate", "sweep"):
        parsers[name].add_argument(
            "--max-steps",
            type=int,
            metavar="N",
            help=f"refuse a run of more than N steps before it starts (default {limits.MAX_STEPS:,})",
        )
    sw = parsers["sweep"]
    sw.add_argument(
        "--max-points",
        type=int,
        metavar="N",
        help=f"refuse a grid of more than N points before it starts (default {limits.MAX_POINTS:,})",
    )
    sw.add_argument(
        "--tls-ca-file", metavar="FILE", help="CA certificate to check the Dask scheduler with (TLS)"
    )
    sw.add_argument("--tls-cert-file", metavar="FILE", help="client certificate for the Dask scheduler (TLS)")
    sw.add_argument("--tls-key-file", metavar="FILE", help="client private key for the Dask scheduler (TLS)")


#: What an interrupted command left, for its one line.
_INTERRUPTED = {
    "": "any log in progress with a step in it was finished and marked incomplete",
    "recover": "nothing written (the input is untouched)",
    "sweep": "finished points are kept; run the same command again to resume",
    "study": "finished scenarios' files are kept and listed in the folder's manifest",
    **commands_pictures.INTERRUPTED,
    **commands_report.INTERRUPTED,
}


def _os_error(command: str, exc: OSError) -> int:
    """An OSError that reached the top: one line; a path the user gave (exit 2), else a failed run (1)."""
    import errno

    where = f"{exc.filename}: " if exc.filename else ""
    sys.stderr.write(f"horizon {command}: {where}{exc.strerror or exc}\n")
    user = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.EEXIST}
    return 2 if exc.errno in user else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``horizon`` and ``python -m horizon_plugin``."""
    from horizon_plugin.core.interrupts import Terminated, install, restore

    parser = build_parser()
    args = parser.parse_args(argv)
    previous = install()
    try:
        from horizon_plugin.core.limits import check_args

        from .instrument_args import EDGE_RANGES

        check_args(args, EDGE_RANGES)
        return int(args.func(args))
    except HorizonError as exc:
        sys.stderr.write(f"horizon {args.command}: {exc}\n")
        return exc.exit_status
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        sys.stderr.write(
            f"horizon {args.command}: {what}; {_INTERRUPTED.get(args.command, _INTERRUPTED[''])}\n"
        )
        return 143 if isinstance(exc, Terminated) else 130
    except OSError as exc:  # a file the user named that cannot be read or written: one line
        return _os_error(args.command, exc)
    except BrokenPipeError:
        return 1
    finally:
        restore(previous)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
