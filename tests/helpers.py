"""Test helpers: the command line as a user runs it, and logs rewritten (a field changed, a topic
dropped, a payload swapped)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

from mcap.writer import Writer

from horizon_plugin import log as hlog

#: The repository's root and its JSBSim scripts, for tests that run the shipped files.
REPO = Path(__file__).resolve().parent.parent
SCRIPTS = REPO / "scripts"
#: the scenarios' initialization file, in the aircraft's folder (where JSBSim looks for it)
INIT_FILE = REPO / "aircraft" / "a5m4" / "init_300kmh_2000m.xml"


def tool(name: str) -> ModuleType:
    """A developer tool of ``tools/`` (not part of the package), imported by its file name."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"tools_{name}", REPO / "tools" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def horizon(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``python -m horizon_plugin ARGS`` in a subprocess, output captured as text."""
    return subprocess.run(
        [sys.executable, "-m", "horizon_plugin", *args], capture_output=True, text=True, timeout=timeout
    )


def rewrite_log(
    src: Path | bytes,
    dst: Path,
    run_patch: dict | None = None,
    drop_topic: str | None = None,
    meta_patch: dict | None = None,
    payload: dict[str, bytes] | None = None,
    extra_attachments: list[tuple[str, bytes]] = (),
) -> None:
    """Copy a log through the plain mcap writer with the given changes."""
    res = hlog.scan_bytes(src) if isinstance(src, bytes) else hlog.scan(src)
    with open(dst, "wb") as fh:
        w = Writer(fh)
        w.start(profile="horizon_plugin", library="test")
        schemas = {sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in res.schemas.items()}
        chans = {
            cid: w.register_channel(c.topic, c.message_encoding, schemas[c.schema_id])
            for cid, c in res.channels.items()
        }
        for a in res.attachments:
            data = a.data
            if a.name == "run.json" and run_patch:
                data = json.dumps({**json.loads(data), **run_patch}).encode()
            w.add_attachment(0, 0, a.name, a.media_type, data)
        for name, data in extra_attachments:
            w.add_attachment(0, 0, name, "text/plain", data)
        for m in res.messages:
            topic = res.channels[m.channel_id].topic
            if topic == drop_topic:
                continue
            data = (payload or {}).get(topic, m.data)
            w.add_message(chans[m.channel_id], m.log_time, data, m.publish_time)
        for md in res.metadata:
            w.add_metadata(md.name, {**md.metadata, **(meta_patch or {})})
        w.finish()
