"""Faults, interruptions and hostile input: a clear message, nothing finished lost,
nothing half-written passed off as whole."""

from __future__ import annotations

import errno
import math
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import INIT_FILE, SCRIPTS, cli, horizon, rewrite_log
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from horizon_plugin import log as hlog
from horizon_plugin.analysis import info
from horizon_plugin.analysis.replay import replay
from horizon_plugin.analysis.runs import log_ramp
from horizon_plugin.core.errors import HorizonError, RunFailedError
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
from horizon_plugin.instrument.rows import step_row
from horizon_plugin.paper import ramp


@pytest.fixture(scope="module")
def small_log(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """A 3 s ramp log (three chunks), as bytes: the seed of the damaged files."""
    path = tmp_path_factory.mktemp("seed") / "seed.mcap"
    log_ramp(
        ramp.RampSpec(0.05, "b", 25.0, duration_s=3.0, lead_in_s=0.5, dt_s=1 / 60), HorizonParams(), path
    )
    return path.read_bytes()


# -- hostile and damaged logs ---------------------------------------------------------------
def _exercise(path: Path, out: Path) -> None:
    """info, replay and recover on a file: each must succeed or raise a HorizonError, nothing else."""
    for fn in (lambda: info.describe(path), lambda: replay(path), lambda: hlog.recover(path, out)):
        try:
            fn()
        except HorizonError as exc:
            msg = str(exc)
            assert msg and "\n" not in msg.strip(), msg
        finally:
            for stray in (out, hlog.partial_path(out)):
                if stray.exists():
                    stray.unlink()


def _fuzz_case(small_log: bytes, tmp_path: Path, data: st.DataObject) -> None:
    """One damaged file: truncated, bit-flipped, empty, a huge length, garbage or spliced."""
    # truncations, bit flips, zero-length, huge record lengths and random garbage: never a hang,
    # a crash, a traceback or unbounded memory; a clear error or a correct result
    kind = data.draw(st.sampled_from(["truncate", "flip", "empty", "length", "garbage", "splice"]))
    b = bytearray(small_log)
    if kind == "truncate":
        b = b[: data.draw(st.integers(0, len(b) - 1))]
    elif kind == "flip":
        for _ in range(data.draw(st.integers(1, 8))):
            i = data.draw(st.integers(0, len(b) - 1))
            b[i] ^= 1 << data.draw(st.integers(0, 7))
    elif kind == "empty":
        b = bytearray()
    elif kind == "length":
        # overwrite an 8-byte little-endian field with a huge value (record lengths live there)
        i = data.draw(st.integers(8, len(b) - 9))
        b[i : i + 8] = data.draw(st.sampled_from([2**63 - 1, 2**40, 2**32 + 7, len(b) * 1000])).to_bytes(
            8, "little"
        )
    elif kind == "garbage":
        b = bytearray(data.draw(st.binary(min_size=0, max_size=300)))
        if data.draw(st.booleans()):
            b = bytearray(b"\x89MCAP0\r\n") + b
    else:
        i = data.draw(st.integers(0, len(b)))
        b = b[:i] + bytearray(data.draw(st.binary(min_size=1, max_size=64))) + b[i:]
    path = tmp_path / "damaged.mcap"
    path.write_bytes(bytes(b))
    _exercise(path, tmp_path / "recovered.mcap")


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_fuzz_damaged_logs(small_log, tmp_path, data):
    _fuzz_case(small_log, tmp_path, data)


@pytest.mark.slow
@settings(max_examples=10_000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_fuzz_damaged_logs_long(small_log, tmp_path, data):
    # the longer opt-in run: python -m pytest -m slow
    _fuzz_case(small_log, tmp_path, data)


def test_wrong_schema_messages_are_a_clear_error(small_log, tmp_path):
    # a log whose /fdm messages are not what the schema says: a CDR record of the wrong size or
    # encapsulation; in a JSON log, a JSON array, then a missing field
    from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
    from horizon_plugin.loop.runner import step_instrument

    json_log = tmp_path / "json.mcap"
    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=3.0)
    gh = GyroHorizon()
    with hlog.LogWriter(json_log, ramp.run_description(spec, HorizonParams()), encoding="json") as w:
        for k, s in enumerate(ramp.samples(spec)):
            w.write_block(k, np.array([step_row(s, step_instrument(gh, k, spec.dt_s, s))]))
    cases = (
        (small_log, b"\x00\x01\x00\x00" + bytes(5), "not a 180-byte little-endian CDR record"),
        (small_log, b"\x01\x00\x00\x00" + bytes(161), "not a 165-byte little-endian CDR record"),
        (json_log, b"[1, 2, 3]", "not a JSON object"),
        (json_log, b'{"t_s": 1.0}', "has no field"),
    )
    for src, payload, needle in cases:
        path = tmp_path / "wrong.mcap"
        rewrite_log(src, path, payload={"/fdm": payload})
        p = cli("replay", str(path))
        assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_nothing_from_a_log_is_used_as_a_path(small_log, tmp_path):
    # an attachment named like a path, and metadata pointing elsewhere: replay and recover write only
    # where the user said
    path = tmp_path / "evil.mcap"
    target = tmp_path / "should_not_exist.txt"
    rewrite_log(
        small_log,
        path,
        meta_patch={"log": str(target), "script": str(target)},
        extra_attachments=[(str(target), b"owned")],
    )
    out = tmp_path / "out.mcap"
    assert cli("replay", str(path), "--out", str(out)).returncode == 0
    assert cli("recover", str(path), "--out", str(tmp_path / "rec.mcap")).returncode == 0
    assert not target.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evil.mcap", "out.mcap", "rec.mcap"]


# -- disk full and I/O errors ----------------------------------------------------------------
def test_disk_full_while_logging_stops_with_one_line_and_removes_the_partial_file(tmp_path, monkeypatch):
    written = {"n": 0}
    real_write = hlog.writer.GuardedFile.write

    def failing_write(self, b):  # the disk fills after 200 kB
        written["n"] += len(b)
        if written["n"] > 200_000:
            self.failed = OSError(errno.ENOSPC, "No space left on device")
            raise RunFailedError(f"{self._name}: writing the log failed: no space left on device")
        return real_write(self, b)

    monkeypatch.setattr(hlog.writer.GuardedFile, "write", failing_write)
    other = tmp_path / "other.txt"
    other.write_text("keep me")
    target = tmp_path / "full.mcap"
    with pytest.raises(RunFailedError, match="no space left on device"):
        log_ramp(ramp.RampSpec(0.05, "b", 25.0, duration_s=60.0), HorizonParams(), target)
    assert not target.exists() and not hlog.partial_path(target).exists()
    assert other.read_text() == "keep me"


def test_enospc_from_the_os_is_reported_as_disk_full(tmp_path):
    class Full:
        def __init__(self) -> None:
            self.n = 0

        def write(self, b):
            self.n += len(b)
            if self.n > 50_000:
                raise OSError(errno.ENOSPC, "No space left on device")
            return len(b)

        def flush(self):
            pass

        def tell(self):
            return self.n

    run = ramp.run_description(ramp.RampSpec(0.05, "b", 25.0, duration_s=30.0), HorizonParams())
    spec = ramp.RampSpec(0.05, "b", 25.0, duration_s=30.0)
    gh = GyroHorizon()
    from horizon_plugin.loop.runner import step_instrument

    with pytest.raises(RunFailedError, match="no space left on device"):
        with hlog.LogWriter(None, run, stream=Full()) as w:  # type: ignore[arg-type]
            for k, s in enumerate(ramp.samples(spec)):
                w.write_block(k, np.array([step_row(s, step_instrument(gh, k, spec.dt_s, s))]))


# -- interruptions ------------------------------------------------------------------------------
def _start_ramp(out: Path, duration_s: int) -> subprocess.Popen[str]:
    """`horizon ramp` writing a long log in the background."""
    args = [
        "ramp",
        "--c",
        "0.05",
        "--case",
        "b",
        "--bank-deg",
        "25",
        "--duration-s",
        str(duration_s),
        "--out",
        str(out),
    ]
    return subprocess.Popen(
        [sys.executable, "-m", "horizon_plugin", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_run_finishes_a_valid_log_marked_incomplete(tmp_path, sig):
    out = tmp_path / "long.mcap"
    proc = _start_ramp(out, 3600)
    partial = hlog.partial_path(out)
    deadline = time.time() + 60
    while time.time() < deadline and not (partial.exists() and partial.stat().st_size > 300_000):
        time.sleep(0.1)
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "incomplete" in err
    log = hlog.read_log(out)
    assert log.status == "incomplete" and log.metadata["reason"] == "interrupted"
    assert float(log.metadata["stopped_at_s"]) > 1.0
    assert not partial.exists()
    assert replay(out).max_abs_diff_rad == 0.0


def test_two_runs_on_the_same_path_never_interleave(tmp_path):
    out = tmp_path / "same.mcap"
    first = _start_ramp(out, 400)  # seconds of stepping: it outlasts the second's start (in this process)
    partial = hlog.partial_path(out)
    deadline = time.time() + 60
    while time.time() < deadline and not partial.exists():
        time.sleep(0.01)
    second = cli(
        "ramp", "--c", "0.04", "--case", "a", "--bank-deg", "20", "--duration-s", "5", "--out", str(out)
    )
    assert first.poll() is None, "the first run ended before the second started"
    assert second.returncode == 2 and "another run is writing it" in second.stderr
    first.communicate(timeout=120)
    assert first.returncode == 0
    assert hlog.read_log(out).run["c_rad_s2"] == 0.05  # the first run's, whole


# -- instrument input ---------------------------------------------------------------------------
big = st.floats(-1e6, 1e6, allow_nan=False)
ang = st.floats(-10.0, 10.0, allow_nan=False)


@settings(max_examples=500, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1.0), big, big, big, big, ang, ang), min_size=1, max_size=20))
def test_instrument_over_the_whole_input_space(steps):
    # any finite input - free fall, inverted, vertical, loops, rolls past the stops - no exception,
    # a unit spin axis, a finite indication; tumbled only ever set by a stop (documented)
    gh = GyroHorizon()
    for dt, w, fx, fy, fz, roll, pitch in steps:
        out = gh.step(dt, w, fx, fy, fz, roll, pitch)
        sx, sy, sz = gh.spin_axis
        assert math.sqrt(sx * sx + sy * sy + sz * sz) == pytest.approx(1.0, abs=1e-9)
        assert all(math.isfinite(v) for v in out[:8])
        assert abs(out.indicated_pitch_rad) <= gh.params.pitch_limit_rad + 1e-12
        assert abs(out.indicated_roll_rad) <= gh.params.roll_limit_rad + 1e-12


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_name_the_step_and_field(tmp_path, bad):
    from horizon_plugin.core.samples import FdmSample
    from horizon_plugin.loop.runner import step_instrument

    s = FdmSample(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, bad, (0.0, 0.0, -9.8), 80.0, 1000.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"step 7 \(t = 1.000000 s\).*turn_rate_rad_s"):
        step_instrument(GyroHorizon(), 7, 0.01, s)


def test_inverted_and_vertical_flight_tumble_as_documented():
    gh = GyroHorizon()
    out = gh.step(0.01, 0.0, 0.0, 0.0, 9.8, math.pi, 0.0)  # inverted: roll past the 100 deg stop
    assert out.tumbled
    gh = GyroHorizon()
    out = gh.step(0.01, 0.0, 9.8, 0.0, 0.0, 0.0, math.pi / 2)  # vertical climb: pitch past 60 deg
    assert out.tumbled and abs(out.indicated_pitch_rad) == pytest.approx(gh.params.pitch_limit_rad)


# -- scenario problems and determinism ---------------------------------------------------------
def test_study_reports_failed_scenarios_and_finishes_the_others(tmp_path):
    scripts = tmp_path / "scripts"
    scripts.mkdir()
    shutil.copy(INIT_FILE, scripts)
    (scripts / "ok.xml").write_text(
        (SCRIPTS / "turn_entry_25deg_1s_case_b.xml").read_text().replace('end="70.0"', 'end="15.0"')
    )
    (scripts / "stall.xml").write_text(
        (SCRIPTS / "turn_entry_25deg_1s_case_b.xml")
        .read_text()
        .replace('end="70.0"', 'end="15.0"')
        .replace('initialize="init_300kmh_2000m"', 'initialize="slow"')
    )
    (scripts / "slow.xml").write_text((INIT_FILE).read_text().replace("273.403325", "60.0"))
    p = cli("study", "--scripts", str(scripts), "--out", str(tmp_path / "out"))
    assert p.returncode == 1
    assert "ok" in p.stdout and "scenario stall failed" in p.stderr and "trim failed" in p.stderr
    report = (tmp_path / "out" / "report.md").read_text()
    assert "Scenarios that failed" in report and "stall" in report
    assert (tmp_path / "out" / "logs" / "ok.mcap").is_file()


def test_same_inputs_give_byte_identical_logs_across_processes(tmp_path):
    # the same flight in this process and in another (a subprocess: its own interpreter and JSBSim)
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    run = ["run", str(SCRIPTS / "turn_entry_25deg_1s_left.xml"), "--duration-s", "10"]
    for p in (cli(*run, "--out", str(a)), horizon(*run, "--out", str(b))):
        assert p.returncode == 0, p.stderr
    assert a.read_bytes() == b.read_bytes()
    # and the ramp, in this process and in another
    log_ramp(ramp.RampSpec(0.05, "a", 25.0, duration_s=5.0), HorizonParams(), tmp_path / "r1.mcap")
    p = horizon(
        "ramp",
        "--c",
        "0.05",
        "--case",
        "a",
        "--bank-deg",
        "25",
        "--duration-s",
        "5",
        "--out",
        str(tmp_path / "r2.mcap"),
    )
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "r1.mcap").read_bytes() == (tmp_path / "r2.mcap").read_bytes()
