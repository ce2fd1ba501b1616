"""A log read as numpy columns (:class:`LogData`, :func:`read_log`) and the samples it recorded.

The records come from :mod:`.scan`; the checks of the contents and the errors are :mod:`.checks`'.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from horizon_plugin.core.samples import CONTROL_FIELDS, FDM_REQUIRED, FDM_SCALAR_FIELDS, FdmSample

from . import cdr
from .checks import LogError, TruncatedLogError, check_columns, check_run, check_times
from .scan import ScanResult, scan, scan_bytes
from .schema import (
    METADATA_NAME,
    NS_PER_S,
    PROFILE,
    RUN_ATTACHMENT,
    SCHEMA_VERSION,
    TOPIC_FDM,
    TOPIC_HORIZON,
    TOPIC_TF,
)

__all__ = [
    "LogData",
    "LogError",
    "ScanResult",
    "TruncatedLogError",
    "check_run",
    "iter_fdm_samples",
    "meta_value",
    "read_log",
    "run_description",
    "scan",
    "scan_bytes",
]


@dataclass(frozen=True)
class LogData:
    """A log read back: the run's description, the metadata and every topic as columns."""

    path: Path
    run: dict[str, Any]
    metadata: dict[str, str]
    topics: dict[str, dict[str, np.ndarray]]
    message_counts: dict[str, int]
    log_time_ns: dict[str, np.ndarray]
    attachments: dict[str, bytes]
    complete: bool
    #: What the reader could not verify of a complete log (see :class:`ScanResult`).
    unverified: tuple[str, ...] = ()

    def topic(self, name: str) -> dict[str, np.ndarray]:
        """A topic's columns, named as the fields; raises a one-line error if absent."""
        if name not in self.topics or self.message_counts.get(name, 0) == 0:
            raise LogError(f"{self.path}: no {name} messages in this log")
        return self.topics[name]

    @property
    def dt_s(self) -> float:
        return float(self.run["dt_s"])

    @property
    def roll_in_start_s(self) -> float:
        """The manoeuvre's start, s: as stated, else as found (the metadata's), else NaN."""
        t0 = self.run.get("roll_in_start_s", 0.0)
        with contextlib.suppress(ValueError):
            t0 = float(self.metadata.get("roll_in_start_s", "nan")) if t0 is None else float(t0)
        return t0 if isinstance(t0, float) and math.isfinite(t0) else math.nan

    @property
    def status(self) -> str:
        return self.metadata.get("status", "incomplete")


def _columns(payloads: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Turn a list of JSON objects into columns; nested objects become ``parent.child``."""
    if not payloads:
        return {}
    # every message's keys (an optional field, e.g. a measured suction, may be in a few only)
    keys = list(dict.fromkeys(k for p in payloads for k in p))
    cols: dict[str, np.ndarray] = {}
    for k in keys:
        vals = [p.get(k) for p in payloads]
        first = next((v for v in vals if v is not None), None)
        if isinstance(first, dict):
            sub = _columns([v if isinstance(v, dict) else {} for v in vals])
            for sk, sv in sub.items():
                cols[f"{k}.{sk}"] = sv
        elif isinstance(first, list):
            width = len(first)
            cols[k] = np.array(
                [v if isinstance(v, list) and len(v) == width else [np.nan] * width for v in vals],
                dtype=float,
            )
        elif isinstance(first, bool):
            cols[k] = np.array([bool(v) for v in vals])
        elif isinstance(first, str):
            cols[k] = np.array([v if isinstance(v, str) else "" for v in vals])
        else:
            cols[k] = np.array([np.nan if v is None else v for v in vals], dtype=float)
    return cols


def _check_schema_version(p: Path, run: dict[str, Any]) -> None:
    v = run.get("schema_version", SCHEMA_VERSION)
    try:
        v_int = int(v)
    except (TypeError, ValueError):
        raise LogError(f"{p}: schema_version {v!r} is not a number") from None
    if v_int > SCHEMA_VERSION:
        raise LogError(
            f"{p}: log schema version {v_int} is newer than this horizon_plugin reads "
            f"(version {SCHEMA_VERSION}); upgrade horizon_plugin"
        )


def run_description(p: Path, res: ScanResult) -> tuple[dict[str, Any], dict[str, str]]:
    """The run description (``run.json``) and the ``horizon_plugin`` metadata a scan found.

    Parameters
    ----------
    p
        The log's path (for error messages).
    res
        The log's scan.

    Raises
    ------
    LogError
        If the file is not a horizon_plugin log, or is from a newer schema version.
    """
    meta: dict[str, str] = {}
    for m in res.metadata:
        if m.name == METADATA_NAME:
            meta = dict(m.metadata)
    run: dict[str, Any] = {}
    for a in res.attachments:
        if a.name == RUN_ATTACHMENT:
            try:
                obj = orjson.loads(a.data)
            except orjson.JSONDecodeError:
                raise LogError(f"{p}: attachment {RUN_ATTACHMENT} is not valid JSON") from None
            if not isinstance(obj, dict):
                raise LogError(f"{p}: attachment {RUN_ATTACHMENT} is not a JSON object")
            run = obj
    if not run:
        if res.profile is not None and res.profile != PROFILE and not meta:
            raise LogError(f"{p}: not a horizon_plugin log (profile {res.profile!r}, no {RUN_ATTACHMENT})")
        if not meta:
            raise LogError(f"{p}: not a horizon_plugin log (no {RUN_ATTACHMENT} attachment, no metadata)")
    if "schema_version" in meta:
        _check_schema_version(p, {"schema_version": meta["schema_version"]})
    _check_schema_version(p, run)
    return run, meta


def _decode_messages(
    p: Path, res: ScanResult, topics: Sequence[str] | None
) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, int], dict[str, np.ndarray]]:
    by_topic: dict[str, list[dict[str, Any]]] = {}
    cdr_payloads: dict[str, list[bytes]] = {}
    times: dict[str, list[int]] = {}
    counts: dict[str, int] = {}
    for m in res.messages:
        ch = res.channels.get(m.channel_id)
        if ch is None:
            raise LogError(f"{p}: message on unknown channel id {m.channel_id}")
        counts[ch.topic] = counts.get(ch.topic, 0) + 1
        times.setdefault(ch.topic, []).append(m.log_time)
        if topics is not None and ch.topic not in topics:
            continue
        if ch.message_encoding == "cdr":
            cdr_payloads.setdefault(ch.topic, []).append(m.data)
            continue
        if ch.message_encoding != "json":
            raise LogError(
                f"{p}: channel {ch.topic} has encoding {ch.message_encoding!r}, expected 'cdr' or 'json'"
            )
        try:
            obj = orjson.loads(m.data)
        except orjson.JSONDecodeError:
            raise LogError(
                f"{p}: a {ch.topic} message at log time {m.log_time} ns is not valid JSON"
            ) from None
        if not isinstance(obj, dict):
            raise LogError(f"{p}: a {ch.topic} message at log time {m.log_time} ns is not a JSON object")
        by_topic.setdefault(ch.topic, []).append(obj)
    cols = {t: _columns(v) for t, v in by_topic.items()}
    if "regime" in cols.get(TOPIC_HORIZON, {}):  # JSON names the regime: its number, as CDR holds it
        try:
            cols[TOPIC_HORIZON]["regime"] = cdr.regime_numbers(cols[TOPIC_HORIZON]["regime"])
        except ValueError as exc:
            raise LogError(f"{p}: {TOPIC_HORIZON}: {exc}") from None
    fdm = cols.get(TOPIC_FDM)
    if fdm and "suction_inhg" not in fdm:  # JSON messages carry it only where it was measured
        fdm["suction_inhg"] = np.full(len(by_topic[TOPIC_FDM]), np.nan)
    for t, payloads in cdr_payloads.items():
        if t in cols:
            raise LogError(f"{p}: topic {t} holds both CDR and JSON messages")
        cols[t] = _decode_cdr(p, t, payloads)
    return cols, counts, {t: np.array(v, dtype=np.int64) for t, v in times.items()}


def _decode_cdr(p: Path, topic: str, payloads: list[bytes]) -> dict[str, np.ndarray]:
    """A CDR topic's columns: its fixed-size payloads joined and read by one ``np.frombuffer``."""
    n = len(payloads)
    if topic == TOPIC_TF:
        by_child = {cdr.TF_DTYPES[c].itemsize: c for c in cdr.TF_DTYPES}
        sizes = np.fromiter((len(d) for d in payloads), dtype=np.int64, count=n)
        out: dict[str, np.ndarray] = {}
        for size, child in by_child.items():
            where = np.flatnonzero(sizes == size)
            part = cdr.decode_tf(b"".join(payloads[i] for i in where), len(where), child)
            for k, v in part.items():
                col = out.setdefault(k, np.empty(n, dtype=v.dtype if v.dtype.kind != "U" else "U8"))
                col[where] = v
        bad = np.flatnonzero(~np.isin(sizes, list(by_child)))
        if bad.size:
            raise LogError(
                f"{p}: /tf message {int(bad[0])} has {int(sizes[bad[0]])} bytes, not a FrameTransform"
            )
        return out
    decoders = {
        TOPIC_FDM: (cdr.decode_fdm, cdr.FDM_DTYPE),
        TOPIC_HORIZON: (cdr.decode_horizon, cdr.HORIZON_DTYPE),
    }
    if topic not in decoders:
        return {}
    decode, dtype = decoders[topic]
    data = b"".join(payloads)
    if topic == TOPIC_FDM and payloads and len(payloads[0]) == cdr.FDM_DTYPE_V1.itemsize:
        dtype = cdr.FDM_DTYPE_V1  # a log from before the suction field
    bad = next(
        (i for i, d in enumerate(payloads) if len(d) != dtype.itemsize or d[:4] != cdr.CDR_HEADER), None
    )
    if bad is not None:
        raise LogError(
            f"{p}: {topic} message {bad} is not a {dtype.itemsize}-byte little-endian CDR record "
            f"({len(payloads[bad])} bytes)"
        )
    try:
        return decode(data, n)
    except ValueError as exc:
        raise LogError(f"{p}: {topic}: {exc}") from None


def _truncation_message(p: Path, res: ScanResult) -> str:
    last = max((m.log_time for m in res.messages), default=None)
    upto = f"up to t = {last / NS_PER_S:.3f} s" if last is not None else "none"
    why = f" ({res.error})" if res.error else ""
    return (
        f"{p}: truncated or damaged log{why}: {len(res.messages)} messages could be read, {upto}; "
        f"run 'horizon recover {p} --out FIXED.mcap' to save them"
    )


def read_log(path: str | Path, topics: Sequence[str] | None = None, allow_truncated: bool = False) -> LogData:
    """Read a log: the run description, metadata, attachments and topics as numpy columns.

    Parameters
    ----------
    path
        The log file.
    topics
        Decode only these topics (all are counted); ``None`` decodes every topic.
    allow_truncated
        Return what a cut or damaged log holds instead of raising :class:`TruncatedLogError`.

    Raises
    ------
    TruncatedLogError
        If the file was cut or damaged (unless ``allow_truncated``).
    LogError
        If the file is not a horizon_plugin MCAP log, or is from a newer schema version.
    """
    p = Path(path)
    res = scan(p)
    if not res.complete and not allow_truncated:
        last = max((m.log_time for m in res.messages), default=0)
        raise TruncatedLogError(_truncation_message(p, res), len(res.messages), last / NS_PER_S)
    run, meta = run_description(p, res)
    if not run:
        # a complete log whose run.json attachment was lost: rebuild from metadata
        run = {k: meta_value(v) for k, v in meta.items()}
    check_run(p, run)
    cols, counts, times = _decode_messages(p, res, topics)
    check_columns(p, cols, res.complete)
    check_times(p, cols, float(run["dt_s"]))
    atts = {a.name: a.data for a in res.attachments}
    return LogData(p, run, meta, cols, counts, times, atts, res.complete, tuple(res.unverified))


def meta_value(v: str) -> Any:
    """A metadata string as the value it was written from: JSON if it parses, else the string itself."""
    try:
        return orjson.loads(v)
    except orjson.JSONDecodeError:
        return v


def iter_fdm_samples(log: LogData) -> Iterator[FdmSample]:
    """The log's /fdm messages as the samples the instrument consumed."""
    fdm = log.topic(TOPIC_FDM)
    n = len(fdm["t_s"])
    for k in FDM_REQUIRED:
        if k not in fdm:
            raise LogError(f"{log.path}: /fdm has no field {k!r}")
    f = fdm["specific_force_body_m_s2"]
    if f.ndim != 2 or f.shape[1] != 3:
        raise LogError(f"{log.path}: /fdm specific_force_body_m_s2 is not a 3-vector")
    has_controls = "controls.aileron" in fdm
    cols = [fdm[k].tolist() for k in FDM_SCALAR_FIELDS]
    fl = f.tolist()
    ctrl = None
    if has_controls:
        ctrl = list(zip(*(fdm[f"controls.{k}"].tolist() for k in CONTROL_FIELDS)))
    # the suction where logged; math.nan itself (not a copy) where not, as a sample made without it
    suction = fdm.get("suction_inhg")
    vac = [v if v == v else math.nan for v in suction.tolist()] if suction is not None else None
    for i in range(n):
        t, roll, pitch, hdg, p, q, r, w, tas, alt, a, b, nz = (c[i] for c in cols)
        yield FdmSample(
            t,
            roll,
            pitch,
            hdg,
            p,
            q,
            r,
            w,
            tuple(fl[i]),
            tas,
            alt,
            a,
            b,
            nz,  # type: ignore[arg-type]
            ctrl[i] if ctrl is not None else None,
            vac[i] if vac is not None else math.nan,
        )
