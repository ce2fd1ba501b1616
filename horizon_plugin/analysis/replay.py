"""Re-run the instrument on a log's recorded inputs, with its own or other parameters."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.samples import FdmSample
from horizon_plugin.instrument.gyro import HorizonOutput, HorizonParams
from horizon_plugin.log import (
    HORIZON_FLOAT_FIELDS,
    TOPIC_FDM,
    TOPIC_HORIZON,
    LogData,
    LogWriter,
    iter_fdm_samples,
    read_log,
)
from horizon_plugin.loop.runner import Collector, RollInSummary, StepSink, drive, instrument_step, summarize

__all__ = [
    "ReplayResult",
    "instrument_outputs",
    "logged_params",
    "output_columns",
    "params_with",
    "replay",
    "run_instrument",
    "sha256",
]


@dataclass(frozen=True)
class ReplayResult:
    """What a replay found: its summary and how far it moved from the log it read."""

    summary: RollInSummary
    params: HorizonParams
    same_params: bool
    max_abs_diff_rad: float
    max_abs_diff_by_field_rad: dict[str, float]
    regime_mismatches: int
    log: str | None
    parent: str

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-ready dict: the written log, the summary, the differences and the parameters."""
        return {
            "log": self.log,
            **self.summary.to_dict(),
            "max_abs_diff_rad": self.max_abs_diff_rad,
            "max_abs_diff_by_field_rad": self.max_abs_diff_by_field_rad,
            "regime_mismatches": self.regime_mismatches,
            "same_params": self.same_params,
            "instrument": self.params.to_dict(),
            "parent": self.parent,
        }


def logged_params(log: LogData) -> HorizonParams:
    """The instrument parameters a log was made with.

    Returns
    -------
    HorizonParams
        From the run description's ``instrument`` field.

    Raises
    ------
    UserInputError
        The run description has no parameters, or invalid ones.
    """
    raw = log.run.get("instrument")
    if not isinstance(raw, dict):
        raise UserInputError(f"{log.path}: the run description has no instrument parameters")
    try:
        return HorizonParams.from_dict(raw)
    except (TypeError, ValueError) as exc:
        raise UserInputError(f"{log.path}: logged instrument parameters are invalid: {exc}") from None


def params_with(
    base: HorizonParams, eps_per_s: float | None = None, alpha_deg: float | None = None
) -> HorizonParams:
    """``base`` with ε and/or α replaced (α given in degrees, as on the command line).

    Parameters
    ----------
    base
        The parameters to start from.
    eps_per_s
        The erection constant ε, 1/s (``None`` keeps ``base``'s).
    alpha_deg
        The saturation angle α, deg (``None`` keeps ``base``'s).

    Returns
    -------
    HorizonParams
        The new parameters.

    Raises
    ------
    UserInputError
        A value the parameters reject, named as the command line's option.
    """
    changes: dict[str, float] = {}
    if eps_per_s is not None:
        changes["eps_per_s"] = eps_per_s
    if alpha_deg is not None:
        changes["alpha_rad"] = math.radians(alpha_deg)
    try:
        return replace(base, **changes)
    except ValueError as exc:
        raise UserInputError(
            str(exc)
            .replace("HorizonParams.alpha_rad", "--alpha-deg (as alpha_rad)")
            .replace("HorizonParams.eps_per_s", "--eps-per-s")
        ) from None


def run_instrument(
    log: LogData, params: HorizonParams, sinks: Sequence[StepSink] = ()
) -> list[HorizonOutput]:
    """The instrument's outputs on the log's /fdm inputs, step by step as the run made them.

    Parameters
    ----------
    log
        A log read with its /fdm topic.
    params
        Instrument parameters.
    sinks
        Further sinks of the loop (e.g. a log writer), after the collector.

    Returns
    -------
    list of HorizonOutput
        One output per /fdm message.
    """
    return instrument_outputs(iter_fdm_samples(log), log.dt_s, params, sinks)


def instrument_outputs(
    samples: Iterable[FdmSample], dt_s: float, params: HorizonParams, sinks: Sequence[StepSink] = ()
) -> list[HorizonOutput]:
    """The instrument's outputs on recorded inputs (a log's, or a flight's held in memory).

    Parameters
    ----------
    samples
        The inputs, one per step.
    dt_s
        The step, s.
    params
        Instrument parameters.
    sinks
        Further sinks of the loop (e.g. a log writer), after the collector.

    Returns
    -------
    list of HorizonOutput
        One output per sample.
    """
    from horizon_plugin.instrument.compiled import make_instrument

    col = Collector(keep_all=True)
    drive(samples, instrument_step(make_instrument(params)), dt_s, [col, *sinks])
    return col.out


def _columns_of(outs: Sequence[HorizonOutput]) -> dict[str, np.ndarray]:
    """Outputs as columns (:func:`output_columns`' layout)."""
    n = len(outs)
    cols = {
        f: np.fromiter((getattr(o, f) for o in outs), dtype=float, count=n)
        for f in HorizonOutput._fields
        if f not in ("regime", "tumbled", "spin_axis")
    }
    cols["regime"] = np.array([o.regime for o in outs], dtype=np.int64)
    cols["tumbled"] = np.array([o.tumbled for o in outs], dtype=bool)
    cols["spin_axis"] = np.array([o.spin_axis for o in outs], dtype=float).reshape(n, 3)
    return cols


def output_columns(samples: Sequence[FdmSample], dt_s: float, params: HorizonParams) -> dict[str, np.ndarray]:
    """The instrument's outputs on recorded inputs, as columns: the compiled flight loop where numba is.

    Equal, value for value, to :func:`instrument_outputs` (the same instrument stepped the same
    way); the pure-Python reference steps where the compiled path is unavailable.

    Parameters
    ----------
    samples
        The inputs, one per step.
    dt_s
        The step, s.
    params
        Instrument parameters.

    Returns
    -------
    dict
        :class:`~horizon_plugin.instrument.gyro.HorizonOutput`'s fields as arrays.
    """
    from horizon_plugin.instrument.compiled import flight_outputs
    from horizon_plugin.instrument.kernel import COMPILED

    if COMPILED:
        return flight_outputs(list(samples), dt_s, params)
    return _columns_of(instrument_outputs(samples, dt_s, params))


def sha256(path: Path) -> str:
    """The SHA-256 of a file, read in blocks of 1 MiB (a replay log names its parent by it).

    Returns
    -------
    str
        The hex digest.
    """
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def replay(
    log_path: str | Path,
    eps_per_s: float | None = None,
    alpha_deg: float | None = None,
    out_path: str | Path | None = None,
    adjust: Callable[[HorizonParams], HorizonParams] | None = None,
) -> ReplayResult:
    """Replay a log; with ``out_path`` write the new run as a log (source ``replay``).

    The new log carries the parent's run description (source, parameters and SHA-256 under
    ``parent``) and its attachments.

    Parameters
    ----------
    log_path
        The log to replay.
    eps_per_s
        The erection constant ε, 1/s (default: the logged one).
    alpha_deg
        The saturation angle α, deg (default: the logged one).
    out_path
        Write the replay's log here (must differ from ``log_path``); none if ``None``.
    adjust
        Maps the logged parameters (with ``eps_per_s`` and ``alpha_deg`` applied) to the ones to
        replay with, e.g. an instrument option switched on (``None``: as they are).

    Returns
    -------
    ReplayResult
        The summary and the largest differences from the logged outputs, rad.

    Raises
    ------
    UserInputError
        ``out_path`` is the log itself, the log's parameters are missing or invalid, or its /fdm
        and /horizon counts differ.
    """
    src = Path(log_path)
    if out_path is not None and Path(out_path).resolve() == src.resolve():
        raise UserInputError(f"--out {out_path}: must differ from the log being replayed")
    log = read_log(src, topics=(TOPIC_FDM, TOPIC_HORIZON))
    base = logged_params(log)
    params = params_with(base, eps_per_s, alpha_deg)
    if adjust is not None:
        params = adjust(params)
    hor = log.topic(TOPIC_HORIZON)
    fdm = log.topic(TOPIC_FDM)
    n_fdm, n_hor = len(fdm["t_s"]), len(hor["t_s"])
    if n_hor != n_fdm and (log.status == "complete" or abs(n_hor - n_fdm) > 1):
        raise UserInputError(f"{src}: /horizon has {n_hor} messages but /fdm has {n_fdm}")
    if out_path is None:
        cols = output_columns(list(iter_fdm_samples(log)), log.dt_s, params)
        written = None
    else:
        run = {k: v for k, v in log.run.items() if k != "schema_version"}
        run.update(
            source="replay",
            instrument=params.to_dict(),
            parent={
                "file": src.name,
                "sha256": sha256(src),
                "source": log.run.get("source"),
                "instrument": base.to_dict(),
            },
        )
        atts = [
            (
                name,
                "application/octet-stream"
                if not name.endswith((".xml", ".json"))
                else ("application/xml" if name.endswith(".xml") else "application/json"),
                data,
            )
            for name, data in log.attachments.items()
            if name != "run.json"
        ]
        with LogWriter(out_path, run, atts) as w:
            cols = _columns_of(run_instrument(log, params, [w]))
        written = str(out_path)
    # an interrupted log may end inside its last step: compare the whole steps
    n = min(len(cols["tilt_rad"]), n_hor)
    hor = {k: v[:n] for k, v in hor.items()}
    diffs: dict[str, float] = {}
    for name in HORIZON_FLOAT_FIELDS:
        diffs[name] = float(np.max(np.abs(cols[name][:n] - hor[name]))) if n else 0.0
    mismatches = int(np.count_nonzero(cols["regime"][:n] != hor["regime"])) if n else 0
    tilt = cols["tilt_rad"][:n]
    summary = summarize(fdm["t_s"][:n], fdm["roll_rad"][:n], tilt, log.dt_s, log.roll_in_start_s)
    return ReplayResult(
        summary,
        params,
        params == base,
        max(diffs.values(), default=0.0),
        diffs,
        mismatches,
        written,
        str(src),
    )
