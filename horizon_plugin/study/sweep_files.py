"""The files a sweep reads and writes: its config, the points' results, ``results.csv``.

The config is a regular file of bounded size; the points' stored results are checked on resume (a
damaged one is run again); the bound on each point's steps is checked before any point runs.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import stat
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import orjson

from horizon_plugin.core.errors import UserInputError

__all__ = [
    "MAX_CONFIG_BYTES",
    "MAX_POINT_FILE_BYTES",
    "check_point_steps",
    "read_config",
    "stored_result",
    "write_atomic",
    "write_results",
]

#: The largest sweep config read (a grid of the largest allowed size fits in far less).
MAX_CONFIG_BYTES = 1 << 20
#: The largest stored point result read (one is well under a kilobyte).
MAX_POINT_FILE_BYTES = 1 << 16
#: The result fields of a stored point (``results.csv``'s columns after the parameters) and the
#: types each may hold (``None``: a NaN metric, as JSON writes it, or a field the status has not).
RESULT_TYPES: dict[str, tuple[type, ...]] = {
    "status": (str,),
    "error": (str, type(None)),
    "bank_at_1s_deg": (float, int, type(None)),
    "E_1s_rad": (float, int, type(None)),
    "E_10s_rad": (float, int, type(None)),
    "tilt_180_rad": (float, int, type(None)),
    "max_tilt_rad": (float, int, type(None)),
    "peak_roll_error_deg": (float, int, type(None)),
    "peak_pitch_error_deg": (float, int, type(None)),
    "steps": (int, type(None)),
    "log": (str, type(None)),
}
RESULT_FIELDS = tuple(RESULT_TYPES)
_TYPE_NAMES = {str: "a string", float: "a number", int: "a number", type(None): "null"}


def read_config(p: Path) -> dict[str, Any]:
    """A sweep config parsed: a regular file of at most :data:`MAX_CONFIG_BYTES`, valid TOML.

    Parameters
    ----------
    p
        The config.

    Raises
    ------
    UserInputError
        One line naming the file and what was expected.
    """
    try:
        st = p.stat()
        if stat.S_ISDIR(st.st_mode):
            raise UserInputError(f"{p}: is a directory, expected a sweep config (TOML file)")
        if not stat.S_ISREG(st.st_mode):  # a FIFO or a device: it could block or never end
            raise UserInputError(f"{p}: not a regular file, expected a sweep config (TOML file)")
        with open(p, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise UserInputError(f"{p}: no such sweep config") from None
    except OSError as exc:
        raise UserInputError(f"{p}: cannot read the sweep config: {exc.strerror or exc}") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise UserInputError(
            f"{p}: more than {MAX_CONFIG_BYTES} bytes, expected a sweep config (TOML; a [grid] section "
            "of lists makes large sweeps from a few lines)"
        )
    try:
        return tomllib.loads(raw.decode())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise UserInputError(f"{p}: not valid TOML ({exc})") from None


def stored_result(path: Path, params: dict[str, Any]) -> tuple[dict[str, Any] | None, str | None]:
    """A point's stored result if it is whole: ``(result, None)``; else ``(None, why)``.

    Parameters
    ----------
    path
        ``points/<id>.json``.
    params
        The point's parameters (the file must hold the same).

    Returns
    -------
    tuple
        The result, or ``None`` and why the file is not one (``None`` too if there is no file).
    """
    try:
        st = path.stat()
    except FileNotFoundError:
        return None, None
    except OSError as exc:
        return None, f"cannot be read ({exc.strerror or exc})"
    if not stat.S_ISREG(st.st_mode):
        return None, "not a regular file"
    if st.st_size > MAX_POINT_FILE_BYTES:
        return None, f"{st.st_size} bytes, more than a point's result ({MAX_POINT_FILE_BYTES})"
    try:
        obj = orjson.loads(path.read_bytes())
    except (OSError, orjson.JSONDecodeError):
        return None, "not valid JSON (cut or damaged)"
    if not isinstance(obj, dict) or not isinstance(obj.get("result"), dict):
        return None, "no result object"
    if obj.get("params") != params:
        return None, "the parameters it holds are not the point's"
    res = obj["result"]
    if res.get("status") not in ("ok", "failed"):
        return None, f"status {res.get('status')!r}, expected 'ok' or 'failed'"
    for key, types in RESULT_TYPES.items():
        v = res.get(key)
        if isinstance(v, bool) or not isinstance(v, types):
            what = dict.fromkeys(_TYPE_NAMES[t] for t in types)
            return None, f"{key} = {v!r}, expected {' or '.join(what)}"
        if isinstance(v, float) and not math.isfinite(v):
            return None, f"{key} = {v!r}, expected a finite number"
    if res["status"] == "failed" and res.get("error") is None:
        return None, "a failed point with no error"
    return res, None


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename (never half a file).

    Parameters
    ----------
    path
        The file.
    data
        Its bytes.
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_results(
    points: Sequence[Any], out_dir: Path, columns: Sequence[str], figure: bool = True
) -> list[dict[str, Any]]:
    """results.csv (config order) and summary.png from the per-point files (whole ones only).

    Parameters
    ----------
    points
        The sweep's points (``index``, ``id``, ``params``).
    out_dir
        The sweep's folder.
    columns
        The parameters written before the results.
    figure
        Draw summary.png too.

    Returns
    -------
    list of dict
        The rows.
    """
    rows = []
    for p in points:
        res, _why = stored_result(out_dir / "points" / f"{p.id}.json", p.params)
        if res is None:
            continue
        row = {"point": p.index, "id": p.id, **{k: p.params[k] for k in columns}}
        row.update({k: res.get(k) for k in RESULT_FIELDS})
        row["script"] = Path(str(row["script"])).name
        rows.append(row)
    tmp = out_dir / ".results.csv.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["point"])
        w.writeheader()
        for r in rows:
            w.writerow(
                {k: (repr(v) if isinstance(v, float) else ("" if v is None else v)) for k, v in r.items()}
            )
    os.replace(tmp, out_dir / "results.csv")
    if not figure:
        return rows
    from horizon_plugin.figures.plots import sweep_figure

    with contextlib.suppress(Exception):
        sweep_figure(rows, out_dir / "summary.png")
    return rows


def check_point_steps(config: Path, points: Sequence[Any], max_steps: int | None) -> None:
    """Refuse a sweep with a point of more than ``max_steps`` steps (default
    :data:`~horizon_plugin.core.limits.MAX_STEPS`, as ``run`` and ``ramp``), before any point runs.

    A point's script that does not parse is left to fail as that point.

    Parameters
    ----------
    config
        The config, named in the message.
    points
        Its points (``index``, ``params``).
    max_steps
        The bound (``--max-steps``).
    """
    from horizon_plugin.core.limits import check_steps
    from horizon_plugin.flight import parse_script
    from horizon_plugin.paper.ramp import DEFAULT_DT_S

    windows: dict[str, tuple[float, float, float] | None] = {}
    for p in points:
        duration_s = float(p.params["duration_s"])
        if p.params["kind"] == "ramp":
            span_s, dt_s = duration_s, DEFAULT_DT_S
        else:
            script = str(p.params["script"])
            if script not in windows:
                try:
                    sc = parse_script(script)
                    windows[script] = (sc.flown_from_s, sc.end_s, sc.dt_s)
                except UserInputError:
                    windows[script] = None
            window = windows[script]
            if window is None:
                continue
            start_s, end_s, dt_s = window
            span_s = min(end_s, start_s + duration_s) - start_s
        check_steps(f"{config}: point {p.index}", span_s, dt_s, max_steps)
