"""Recovery: a valid, indexed log of everything a cut or damaged log holds before its cut."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from horizon_plugin.core.errors import UserInputError

from .checks import LogError, check_run
from .reader import meta_value, run_description
from .scan import scan
from .schema import NS_PER_S, RUN_ATTACHMENT, TOPIC_FDM, TOPIC_HORIZON, TOPIC_TF
from .writer import LogWriter, partial_path

__all__ = ["RecoveryReport", "recover"]


@dataclass(frozen=True)
class RecoveryReport:
    messages: int
    last_time_s: float
    was_complete: bool
    error: str | None


def recover(src: str | Path, dst: str | Path, force: bool = False) -> RecoveryReport:
    """Write a valid, indexed log of everything in ``src`` before its cut (whole chunks only).

    ``src`` is only read, never moved or removed. The copy is written to its own partial file
    (created exclusively: a path another writer holds is refused) and renamed to ``dst`` once
    whole; an existing ``dst`` is refused unless ``force``.

    Parameters
    ----------
    src
        The cut or damaged log (a ``.partial`` file, say).
    dst
        Where the recovered log goes.
    force
        Replace an existing ``dst``.
    """
    sp, dp = Path(src), Path(dst)
    if sp.resolve() == dp.resolve():
        raise UserInputError(f"--out {dp}: must differ from the log being recovered")
    if dp.exists() and not force:
        raise UserInputError(f"--out {dp}: exists; pass --force to replace it")
    tmp = partial_path(dp)
    if tmp.resolve() == sp.resolve():
        # recovering X.partial into X: never write over (or remove) the input
        tmp = dp.with_name(dp.name + ".recovering.partial")
    res = scan(sp)
    run, meta = run_description(sp, res)
    if not run:
        run = {k: meta_value(v) for k, v in meta.items()}
    if "dt_s" not in run:
        raise LogError(f"{sp}: no dt_s in the run description; cannot rebuild log times")
    check_run(sp, run)
    chan_topic = {cid: ch.topic for cid, ch in res.channels.items()}
    msgs = [m for m in res.messages if chan_topic.get(m.channel_id) in (TOPIC_FDM, TOPIC_HORIZON, TOPIC_TF)]
    # keep whole steps only: a step is whole when /fdm, /horizon and both /tf messages are there
    per_time: dict[int, int] = {}
    for m in msgs:
        per_time[m.log_time] = per_time.get(m.log_time, 0) + 1
    whole = sorted(t for t, n in per_time.items() if n >= 4)
    cut_ns = whole[-1] if whole else -1
    msgs = [m for m in msgs if m.log_time <= cut_ns]
    last_ns = max(cut_ns, 0)
    extra_att = [(a.name, a.media_type, a.data) for a in res.attachments if a.name != RUN_ATTACHMENT]
    run_clean = {k: v for k, v in run.items() if k != "schema_version"}
    status = meta.get("status", "incomplete") if res.complete else "incomplete"
    reason = meta.get("reason") if res.complete else f"recovered from a truncated log ({res.error})"
    # the copy keeps the source's encoding (a JSON log stays JSON, schema version 1)
    encoding = "cdr" if any(ch.message_encoding == "cdr" for ch in res.channels.values()) else "json"
    w = LogWriter(dp, run_clean, extra_att, partial=tmp, encoding=encoding)
    try:
        msgs.sort(key=lambda m: m.log_time)  # stable: keeps the per-step order of the original
        for m in msgs:
            w.write_raw(chan_topic[m.channel_id], m.log_time, m.data, m.sequence)
        extra: dict[str, Any] = {"recovered_from": sp.name}
        w.close(status, reason=reason, **extra)
    except BaseException:
        w.abort()
        raise
    return RecoveryReport(len(msgs), last_ns / NS_PER_S, res.complete, res.error)
