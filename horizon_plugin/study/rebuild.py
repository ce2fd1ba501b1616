"""``horizon report DIR``: a study's pages and ``report.html`` rebuilt from its folder, without flying.

``study.json`` is read as a file anyone could have written: every row is checked field by field
against its row class (a number where a number goes: JSON's ``null`` is NaN), every name that
becomes a path (a scenario's log, a figure) is a plain file name, and every file read is inside
the folder and not a link. Anything else is one line naming the field (exit status 2).
"""

from __future__ import annotations

import contextlib
import dataclasses
import glob
import math
import typing
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.analysis.closed_loop import ClosedLoopRow
from horizon_plugin.analysis.compare import SensitivityRow, SummaryRow
from horizon_plugin.analysis.effects import OptionRow
from horizon_plugin.analysis.textbook import TextbookRow
from horizon_plugin.analysis.vacuum_failure import FailureRow
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.outputs import printable
from horizon_plugin.core.ownership import OwnedDir, inside
from horizon_plugin.report.pages import StudyContent
from horizon_plugin.report.study_files import REPORT_OWNED, long_turn_of, write_report

from .run import OWNED

__all__ = ["rebuild_report", "study_rows"]

#: The row lists of ``study.json`` and their row classes.
ROWS: dict[str, type] = {
    "summary": SummaryRow,
    "sensitivity": SensitivityRow,
    "options": OptionRow,
    "closed_loop": ClosedLoopRow,
    "vacuum_failure": FailureRow,
    "textbook": TextbookRow,
}
#: The screenshot ``--screenshot`` keeps.
SCREENSHOT = "report_screenshot.png"
#: The strings of a flight record (:func:`~horizon_plugin.study.tasks.flight_record`) and its numbers
#: (``None``: unknown).
FLIGHT_TEXT = ("name", "aircraft", "kind", "source", "sentence")
FLIGHT_NUMBERS = ("tas_kmh", "altitude_m")


class _BadFieldError(UserInputError):
    """A field of ``study.json`` that is not what the study writes there."""


def _bad(where: str, expected: str, value: Any) -> _BadFieldError:
    shown = printable(repr(value))
    shown = shown if len(shown) <= 40 else shown[:37] + "..."
    return _BadFieldError(f"{where}: expected {expected}, got {type(value).__name__} {shown}")


#: The largest magnitude a study's number may have (its angles in rad or deg, times in s, ratios,
#: step counts: all far below): beyond it a value is damage, and the pages would print it as inf.
MAX_RESULT_MAGNITUDE = 1e12


def _number(v: Any, where: str, none: float | None = math.nan) -> float | None:
    if v is None:
        return none
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise _bad(where, "a number", v)
    try:
        x = float(v)
    except OverflowError:
        raise _bad(where, "a number of a float's range", v) from None
    if not abs(x) <= MAX_RESULT_MAGNITUDE:  # no result of a study comes near it; a page would say 'inf'
        raise _bad(where, f"a number within +-{MAX_RESULT_MAGNITUDE:g}", v)
    return x


def _text(v: Any, where: str, none: bool = False) -> str | None:
    if v is None and none:
        return None
    if not isinstance(v, str):
        raise _bad(where, "a string", v)
    return v


def _list(v: Any, where: str) -> list[Any]:
    if not isinstance(v, list):
        raise _bad(where, "a list", v)
    return v


def _object(v: Any, where: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise _bad(where, "an object", v)
    return v


def _file_name(v: Any, where: str) -> str:
    """A name that becomes a file's (a scenario's, a figure's): no folder, not hidden, printable."""
    name = _text(v, where)
    assert name is not None
    if (
        not name
        or len(name) > 200
        or name.startswith(".")
        or not name.isprintable()
        or "/" in name
        or "\\" in name
    ):
        raise _bad(where, "a file name (no folder, not hidden)", v)
    return name


def _field(tp: Any, v: Any, where: str) -> Any:
    if tp is float:
        return _number(v, where)
    if tp is str:
        return _text(v, where)
    if tp is bool:
        if not isinstance(v, bool):
            raise _bad(where, "true or false", v)
        return v
    if tp is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise _bad(where, "an integer", v)
        return v
    if typing.get_origin(tp) is dict:
        _key, value_tp = typing.get_args(tp)
        return {_text(k, where): _field(value_tp, x, f"{where}.{k}") for k, x in _object(v, where).items()}
    raise TypeError(f"{where}: a field of type {tp} is not checked")  # a row class this module does not know


def _row(cls: type, obj: Any, where: str) -> Any:
    """One row of ``cls`` from ``study.json``, each field checked against its type."""
    obj = _object(obj, where)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    extra = sorted(set(obj) - set(fields))
    if extra:
        raise _BadFieldError(f"{where}.{printable(extra[0])}: not a field of a {cls.__name__}")
    values = {}
    for name, f in fields.items():
        if name in obj:
            values[name] = _field(hints[name], obj[name], f"{where}.{name}")
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise _BadFieldError(f"{where}: no {name}")
    return cls(**values)


def _flight(obj: Any, where: str) -> dict[str, Any]:
    f = dict(_object(obj, where))
    for k in FLIGHT_TEXT:
        f[k] = _text(f.get(k), f"{where}.{k}", none=True)
    for k in FLIGHT_NUMBERS:
        f[k] = _number(f.get(k), f"{where}.{k}", none=None)
    f["warnings"] = [
        _text(w, f"{where}.warnings[{i}]") for i, w in enumerate(_list(f.get("warnings", []), where))
    ]
    if f.get("figures") is not None:
        figs = _object(f["figures"], f"{where}.figures")
        f["figures"] = {str(k): _number(v, f"{where}.figures.{k}", none=None) for k, v in figs.items()}
    if f.get("settle") is not None:
        _object(f["settle"], f"{where}.settle")
    return f


def study_rows(data: Any, folder: Path) -> dict[str, Any]:
    """``study.json``'s content checked: the rows, the failures, the figures, the flights.

    Parameters
    ----------
    data
        The parsed file.
    folder
        The study folder (every figure named must be a file in it, not a link).

    Returns
    -------
    dict
        The row objects by list (:data:`ROWS`), ``acceleration`` (the scenarios' names),
        ``failures`` (name and why), ``figures`` (file names by scenario) and ``flights``.
    """
    data = _object(data, "study.json")
    out: dict[str, Any] = {}
    for key, cls in ROWS.items():
        if key not in data:
            raise _BadFieldError(f"no {key}")
        out[key] = [_row(cls, r, f"{key}[{i}]") for i, r in enumerate(_list(data[key], key))]
    for r in out["summary"]:
        _file_name(r.scenario, "summary: a scenario's name")
    accel = _list(data.get("acceleration", []), "acceleration")
    out["acceleration"] = [
        _file_name(_object(a, f"acceleration[{i}]").get("name"), f"acceleration[{i}].name")
        for i, a in enumerate(accel)
    ]
    failures = []
    for i, pair in enumerate(_list(data.get("failures", []), "failures")):
        if not isinstance(pair, list) or len(pair) != 2:
            raise _bad(f"failures[{i}]", "a [scenario, why] pair", pair)
        failures.append((_text(pair[0], f"failures[{i}][0]"), _text(pair[1], f"failures[{i}][1]")))
    out["failures"] = failures
    figures: dict[str, list[str]] = {}
    for name, files in _object(data.get("figures", {}), "figures").items():
        where = f"figures.{printable(name)}"
        figures[_file_name(name, "figures: a scenario's name")] = [
            _figure(folder, f, f"{where}[{i}]") for i, f in enumerate(_list(files, where))
        ]
    out["figures"] = figures
    out["flights"] = [
        _flight(f, f"flights[{i}]") for i, f in enumerate(_list(data.get("flights", []), "flights"))
    ]
    return out


def _figure(folder: Path, v: Any, where: str) -> str:
    name = _file_name(v, where)
    if not name.endswith(".png"):
        raise _bad(where, "a figure's file name (*.png)", v)
    if not inside(folder, name, f"study.json's {where}").is_file():
        raise _BadFieldError(f"{where}: {printable(name)} is not in the folder")
    return name


def _study_flights(folder: Path, names: list[str]) -> list[Any]:
    """The named flights' logs read back (their /fdm and /horizon), each a file of the folder's ``logs/``."""
    from horizon_plugin.analysis.metrics import ANALYSIS_TOPICS
    from horizon_plugin.log import read_log

    logs = []
    for name in names:
        path = inside(folder, f"logs/{name}.mcap", "study.json")
        if not path.is_file():
            raise UserInputError(
                f"{folder}: its log {path.relative_to(folder)} is missing; cannot rebuild the report"
            )
        logs.append(read_log(path, topics=ANALYSIS_TOPICS))
    return logs


def rebuild_report(folder: str | Path, force: bool = False, screenshot: bool = False) -> dict[str, Any]:
    """``horizon report DIR``: the report's pages and ``report.html`` again from a study folder, not flown.

    The rows come from ``study.json`` (:func:`study_rows`); the flights from ``logs/`` (their matched
    ramps are flown again in memory, as the study did, and the acceleration scenarios analysed
    again), the faces are drawn from them. The folder is locked, each file written is recorded and
    the manifest updated as by the study; a folder holding a link where the study writes or reads
    is refused before anything is written, and so is one holding a kept file (not the study's, or
    changed since it wrote it) of a name the report writes, unless ``force``.

    Parameters
    ----------
    folder
        A folder written by ``horizon study``.
    force
        Write even where the folder holds foreign files of the kinds the study writes.
    screenshot
        Also render ``report.html`` in headless Chromium (:func:`horizon_plugin.report.browser.check_page`),
        keeping ``report_screenshot.png``.

    Returns
    -------
    dict
        ``pages`` (the files written), ``html_bytes`` and, with ``screenshot``, ``browser`` (the check).
    """
    from horizon_plugin.analysis.acceleration import acceleration_analysis
    from horizon_plugin.analysis.compare import compare_series
    from horizon_plugin.analysis.metrics import series

    d = Path(folder)
    if not (d / "study.json").is_file() or not (d / ".horizon-study.json").is_file():
        raise UserInputError(
            f"{folder}: not a study folder (no study.json and .horizon-study.json in it); expected the --out "
            "folder of a finished horizon study"
        )
    owned = OwnedDir(d, "study", OWNED, force=force, writes=(*REPORT_OWNED, SCREENSHOT)).acquire()
    wrote = False
    try:
        state = str(owned.previous.get("state", "complete"))
        try:
            c = study_rows(orjson.loads(inside(d, "study.json").read_bytes()), d)
        except orjson.JSONDecodeError as exc:
            raise UserInputError(
                f"{d / 'study.json'}: not a study's results (JSONDecodeError: {exc})"
            ) from None
        except _BadFieldError as exc:
            raise UserInputError(f"{d / 'study.json'}: not a study's results: {exc}") from None
        rows, figures = c["summary"], c["figures"]
        flights = _study_flights(d, [r.scenario for r in rows])
        cmp = compare_series([series(log) for log in flights], sources=[str(log.path) for log in flights])
        accel = [
            acceleration_analysis(series(log), log.topic("/fdm")["altitude_m"])
            for log in _study_flights(d, c["acceleration"])
        ]
        for name in [r.scenario for r in rows] + c["acceleration"]:
            figures.setdefault(name, sorted(p.name for p in d.glob(f"{glob.escape(name)}_*.png")))
        content = StudyContent(
            cmp if rows else None,
            rows,
            c["sensitivity"],
            figures,
            c["failures"],
            long_turn_of(cmp.pairs),
            c["options"],
            accel,
            c["closed_loop"],
            c["vacuum_failure"],
            c["textbook"],
            flights=c["flights"],
        )
        wrote = True  # from here the manifest records what was written, even if a page fails
        pages = write_report(d, content, record=owned.record)
        out: dict[str, Any] = {
            "pages": [str(p) for p in pages],
            "html_bytes": (d / "report.html").stat().st_size,
        }
        if screenshot:
            from horizon_plugin.report.browser import check_page

            out["browser"] = check_page(d / "report.html", d / SCREENSHOT).to_dict()
            owned.record([d / SCREENSHOT])
        return out
    finally:
        if wrote:
            with contextlib.suppress(OSError):
                owned.write(state)
        owned.release()
