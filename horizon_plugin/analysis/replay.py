"""Re-run the instrument on a log's recorded inputs, with its own or other parameters."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.core.samples import CONTROL_FIELDS, FdmSample
from horizon_plugin.instrument.gyro import REGIME_OF_INDEX, HorizonOutput, HorizonParams
from horizon_plugin.instrument.rows import ROW, ROW_SIZE
from horizon_plugin.log import (
    HORIZON_FLOAT_FIELDS,
    TOPIC_FDM,
    TOPIC_HORIZON,
    LogData,
    LogWriter,
    iter_fdm_samples,
    read_log,
)
from horizon_plugin.loop.runner import (
    BlockSink,
    Collector,
    RollInSummary,
    drive,
    instrument_step,
    sample_blocks,
    steps_per_block,
    summarize,
)

__all__ = [
    "ReplayResult",
    "logged_params",
    "output_columns",
    "params_with",
    "replay",
    "replay_blocks",
    "replay_rows",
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
        """The result as a JSON-ready dict: the written log, the summary, the differences, the parameters."""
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


def replay_rows(
    source: LogData | Sequence[FdmSample],
    params: HorizonParams,
    sinks: Sequence[BlockSink] = (),
    dt_s: float | None = None,
) -> np.ndarray:
    """The instrument re-run on recorded inputs (a log's /fdm columns, or samples held in memory).

    The one replay: the producer (:func:`replay_blocks`) through the one loop, every block of rows
    also to ``sinks`` (e.g. a log writer).

    Parameters
    ----------
    source
        A log read with its /fdm topic, or one sample per step.
    params
        Instrument parameters.
    sinks
        Further sinks of the loop, after the collector.
    dt_s
        The step, s (a log's own where ``source`` is a log).

    Returns
    -------
    numpy.ndarray
        One row per step (:data:`~horizon_plugin.instrument.rows.ROW_COLUMNS`); its outputs as
        columns by :func:`output_columns`, as objects by ``rows.outputs_from_rows``.
    """
    if isinstance(source, LogData):
        samples, dt = list(iter_fdm_samples(source)), source.dt_s
    else:
        if dt_s is None:
            raise ValueError("replay_rows: the step dt_s is needed for samples")
        samples, dt = list(source), dt_s
    col = Collector(keep_all=True)
    drive(replay_blocks(samples, dt, params), [col, *sinks])
    return col.rows


def replay_blocks(
    samples: Sequence[FdmSample], dt_s: float, params: HorizonParams
) -> Iterator[tuple[int, np.ndarray]]:
    """A replay's producer: the recorded samples through the instrument, as blocks of rows.

    The compiled instrument steps the whole flight in one compiled call
    (:meth:`~horizon_plugin.instrument.compiled.CompiledGyroHorizon.run_flight`, equal value for
    value to stepping it); where it is unavailable, or an input is refused (so that the sinks get
    the steps before it, and the step loop's error), the instrument steps sample by sample
    (:func:`~horizon_plugin.loop.runner.sample_blocks`).

    Parameters
    ----------
    samples
        The recorded inputs, one per step.
    dt_s
        The step, s.
    params
        Instrument parameters.

    Yields
    ------
    (int, numpy.ndarray)
        The block's first step and its rows (a simulated second's).
    """
    from horizon_plugin.instrument.compiled import CompiledGyroHorizon, make_instrument

    inst = make_instrument(params)
    if isinstance(inst, CompiledGyroHorizon) and samples:
        try:
            cols = inst.run_flight(list(samples), dt_s)
        except ValueError:
            inst = make_instrument(params)
        else:
            rows = _sample_rows(samples)
            rows[:, _OUT_COLUMNS[:8]] = np.column_stack([cols[f] for f in _OUT_FLOAT_FIELDS])
            rows[:, ROW["regime_index"]] = _REGIME_INDEX_OF[cols["regime"]]
            rows[:, ROW["tumbled"]] = cols["tumbled"]
            rows[:, [ROW["spin_x"], ROW["spin_y"], ROW["spin_z"]]] = cols["spin_axis"]
            per = steps_per_block(dt_s)
            for k0 in range(0, len(rows), per):
                yield k0, rows[k0 : k0 + per]
            return
    yield from sample_blocks(samples, instrument_step(inst), dt_s)


def _sample_rows(samples: Sequence[FdmSample]) -> np.ndarray:
    """Rows holding the samples' columns (as :func:`~horizon_plugin.instrument.rows.step_row` writes them)."""
    rows = np.zeros((len(samples), ROW_SIZE))
    for name, col in zip(FdmSample._fields, zip(*samples)):
        if name == "specific_force_body_m_s2":
            rows[:, [ROW[f"specific_force_{a}_m_s2"] for a in "xyz"]] = col
        elif name == "controls":
            known = [c is not None for c in col]
            rows[:, ROW["has_controls"]] = known
            rows[:, [ROW[f"controls.{c}"] for c in CONTROL_FIELDS]] = [
                c if c is not None else (0.0, 0.0, 0.0, 0.0) for c in col
            ]
        else:
            rows[:, ROW[name]] = col
    return rows


_OUT_FLOAT_FIELDS = HorizonOutput._fields[: HorizonOutput._fields.index("regime")]
_OUT_COLUMNS = [ROW[f] for f in _OUT_FLOAT_FIELDS]
_REGIME_INDEX_OF = np.zeros(max(REGIME_OF_INDEX) + 1)
_REGIME_INDEX_OF[list(REGIME_OF_INDEX)] = np.arange(len(REGIME_OF_INDEX), dtype=float)


def output_columns(rows: np.ndarray) -> dict[str, np.ndarray]:
    """The outputs of rows as columns: :class:`~horizon_plugin.instrument.gyro.HorizonOutput`'s fields.

    Parameters
    ----------
    rows
        ``(n, ROW_SIZE)`` rows (e.g. :func:`replay_rows`').

    Returns
    -------
    dict
        The float fields as arrays, ``regime`` (1-4) int64, ``tumbled`` bool, ``spin_axis`` ``(n, 3)``.
    """
    cols = {f: rows[:, ROW[f]] for f in _OUT_FLOAT_FIELDS}
    cols["regime"] = np.array(REGIME_OF_INDEX, dtype=np.int64)[rows[:, ROW["regime_index"]].astype(np.int64)]
    cols["tumbled"] = rows[:, ROW["tumbled"]] != 0.0
    cols["spin_axis"] = rows[:, [ROW["spin_x"], ROW["spin_y"], ROW["spin_z"]]]
    return cols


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
        cols = output_columns(replay_rows(log, params))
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
            cols = output_columns(replay_rows(log, params, [w]))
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
