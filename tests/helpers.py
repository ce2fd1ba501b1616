"""Test helpers: the command line as a user runs it, and logs rewritten (a field changed, a topic
dropped, a payload swapped)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from mcap.writer import Writer

from horizon_plugin import log as hlog

#: The repository's root and its JSBSim scripts, for tests that run the shipped files.
REPO = Path(__file__).resolve().parent.parent
SCRIPTS = REPO / "scripts"
#: the scenarios' initialization file, in the aircraft's folder (where JSBSim looks for it)
INIT_FILE = REPO / "aircraft" / "a5m4" / "init_300kmh_2000m.xml"


#: A user's own script: the stock 737 trimmed in cruise by JSBSim, then an aileron ramp at 5 s and
#: its release at ``hold_deg`` of bank (20); no property of the project's.
USER_SCRIPT = """<?xml version="1.0"?>
<runscript name="my roll-in">
  <use aircraft="737" initialize="cruise_init"/>
  <run start="0.0" end="{end}" dt="0.008333333333333333">
    <event name="engines">
      <condition>simulation/sim-time-sec le 0.1</condition>
      <set name="propulsion/engine[0]/set-running" value="1"/>
      <set name="propulsion/engine[1]/set-running" value="1"/>
    </event>
    <event name="trim">
      <condition>simulation/sim-time-sec gt 0.1</condition>
      <set name="simulation/do_simple_trim" value="1"/>
    </event>
    <event name="roll in">
      <condition>simulation/sim-time-sec ge {roll_s}</condition>
      <set name="fcs/aileron-cmd-norm" value="0.3" action="FG_RAMP" tc="0.2"/>
    </event>
    <event name="hold">
      <condition>attitude/phi-deg ge {hold_deg}</condition>
      <set name="fcs/aileron-cmd-norm" value="0.0" action="FG_RAMP" tc="0.2"/>
    </event>
  </run>
  {output}
</runscript>
"""


def user_script(end: float, roll_s: float, output: str = "", hold_deg: float = 20.0) -> str:
    """:data:`USER_SCRIPT` to ``end`` s, its aileron ramp at ``roll_s``, released at ``hold_deg``."""
    return USER_SCRIPT.format(end=end, roll_s=roll_s, output=output, hold_deg=hold_deg)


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
    message: Callable[[str, int, bytes], bytes] | None = None,
) -> None:
    """Copy a log through the plain mcap writer with the given changes (``message(topic, i, data)``:
    the ``i``-th message of ``topic`` rewritten)."""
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
        index: dict[str, int] = {}
        for m in res.messages:
            topic = res.channels[m.channel_id].topic
            if topic == drop_topic:
                continue
            data = (payload or {}).get(topic, m.data)
            if message is not None:
                i = index[topic] = index.get(topic, -1) + 1
                data = message(topic, i, data)
            w.add_message(chans[m.channel_id], m.log_time, data, m.publish_time)
        for md in res.metadata:
            w.add_metadata(md.name, {**md.metadata, **(meta_patch or {})})
        w.finish()


#: The interpreter's warning filters as the test session started (a subprocess has its own).
_WARNING_FILTERS = list(warnings.filters)


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    """``horizon ARGS`` run in this process (:func:`horizon_plugin.cli.main.main`), reported as
    :func:`horizon` reports it: the exit status, and stdout and stderr captured at file descriptors
    1 and 2, with ``sys.stdout`` and ``sys.stderr`` on those descriptors as in a process of its own
    (so what the command keeps out of its output, JSBSim's console, stays out, and the output of
    the study's worker processes is in). An exception the command line does not handle is a
    traceback on stderr and status 1, as the interpreter would print it; warnings are printed under
    the interpreter's filters. The working directory and the SIGINT and SIGTERM handlers are as they
    were after."""
    import ctypes
    import io
    import os
    import signal
    import tempfile
    import traceback

    from horizon_plugin.cli.main import main

    libc = ctypes.CDLL(None)
    cwd = os.getcwd()
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    streams = sys.stdout, sys.stderr
    for s in streams:
        s.flush()
    libc.fflush(None)
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, warnings.catch_warnings():
        warnings.filters[:] = _WARNING_FILTERS
        warnings.showwarning = lambda m, c, f, n, file=None, line=None: sys.stderr.write(
            warnings.formatwarning(m, c, f, n, line)
        )
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        sys.stdout = io.TextIOWrapper(open(1, "wb", closefd=False), encoding="utf-8")
        sys.stderr = io.TextIOWrapper(
            open(2, "wb", closefd=False), encoding="utf-8", errors="backslashreplace", line_buffering=True
        )
        try:
            status = main(list(args))
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except Exception:
            traceback.print_exc()
            status = 1
        finally:
            for s in (sys.stdout, sys.stderr):
                s.flush()
            libc.fflush(None)
            sys.stdout, sys.stderr = streams
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            os.chdir(cwd)
            for s, h in handlers.items():
                signal.signal(s, h)
        out.seek(0)
        err.seek(0)
        text = out.read().decode(), err.read().decode()
    return subprocess.CompletedProcess(["horizon", *args], status, *text)
