"""No data lost, ever: commands write only what they create and delete nothing else,
refuse to overwrite finished outputs without --force, stop promptly on signals without storing
interrupted work as failed, never call a damaged log complete, answer hostile input with one line
and the documented exit status, and refuse unbounded runs before they start."""

from __future__ import annotations

import fcntl
import http.server
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import INIT_FILE, SCRIPTS, cli, rewrite_log

from horizon_plugin import log as hlog
from horizon_plugin.analysis.runs import log_ramp
from horizon_plugin.core import interrupts
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.paper import ramp

ENTRY = SCRIPTS / "turn_entry_25deg_1s_case_b.xml"
RAMP = ["ramp", "--c", "0.05", "--case", "b", "--bank-deg", "25"]
#: A folder no process may write in, even root's (sysfs is mounted read-only).
READ_ONLY = Path("/sys/horizon-test")


def one_line(p: subprocess.CompletedProcess[str], status: int, needle: str = "") -> None:
    """The documented error: one line on stderr (naming what was wrong), the exit status, no traceback."""
    assert p.returncode == status, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert needle in p.stderr, p.stderr


@pytest.fixture(scope="module")
def seed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 3 s ramp log."""
    path = tmp_path_factory.mktemp("seed") / "seed.mcap"
    log_ramp(ramp.RampSpec(0.05, "b", 25.0, duration_s=3.0, lead_in_s=0.5), HorizonParams(), path)
    return path


def _script(tmp_path: Path, name: str, old: str, new: str) -> Path:
    shutil.copy(INIT_FILE, tmp_path)
    f = tmp_path / name
    f.write_text(ENTRY.read_text().replace(old, new))
    return f


def _start(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "horizon_plugin", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _wait_for(cond, timeout_s: float = 60.0) -> None:
    deadline = time.time() + timeout_s
    while time.time() < deadline and not cond():
        time.sleep(0.05)
    assert cond(), "timed out"


def _session_alive(sid: int) -> list[int]:
    """Processes of a session still alive (the workers of a killed sweep)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if os.getsid(int(d.name)) == sid and "Z" not in (d / "stat").read_text().split(")")[1][:3]:
                    pids.append(int(d.name))
            except (OSError, IndexError):
                pass
    return pids


# -- deletion ---------------------------------------------------------------------------------
def _failing_study_scripts(tmp_path: Path) -> Path:
    """A scenario folder whose one script fails at once (no such aircraft): a fast, real study."""
    d = tmp_path / "scripts"
    d.mkdir()
    _script(d, "quick.xml", 'aircraft="a5m4"', 'aircraft="nosuchplane"')
    return d


def test_study_refuses_a_foreign_folder_and_deletes_nothing(tmp_path):
    out = tmp_path / "mine"
    (out / "logs").mkdir(parents=True)
    (out / "photo.png").write_bytes(b"\x89PNG my photo")
    (out / "logs" / "flight.mcap").write_bytes(b"my flight")
    p = cli("study", "--scripts", str(_failing_study_scripts(tmp_path)), "--out", str(out))
    one_line(p, 2, "not made by horizon study")
    assert (out / "photo.png").read_bytes() == b"\x89PNG my photo"
    assert (out / "logs" / "flight.mcap").read_bytes() == b"my flight"


def test_study_rerun_replaces_only_its_own_files(tmp_path):
    scripts, out = _failing_study_scripts(tmp_path), tmp_path / "out"
    p = cli("study", "--scripts", str(scripts), "--out", str(out))
    assert p.returncode == 1 and "scenario quick failed" in p.stderr, p.stderr
    manifest = json.loads((out / ".horizon-study.json").read_text())
    assert manifest["state"] == "complete" and "report.md" in manifest["files"]
    (out / "notes.txt").write_text("mine")
    p = cli("study", "--scripts", str(scripts), "--out", str(out))
    assert p.returncode == 1, p.stderr
    assert (out / "notes.txt").read_text() == "mine" and (out / "report.md").is_file()
    # a user's file of a kind the study writes, put there later: refused, kept; --force keeps it too
    (out / "photo.png").write_bytes(b"mine")
    one_line(cli("study", "--scripts", str(scripts), "--out", str(out)), 2, "photo.png")
    assert cli("study", "--scripts", str(scripts), "--out", str(out), "--force").returncode == 1
    assert (out / "photo.png").read_bytes() == b"mine" and (out / "notes.txt").is_file()


def test_two_studies_on_one_folder_the_second_is_refused(tmp_path):
    scripts, out = _failing_study_scripts(tmp_path), tmp_path / "out"
    out.mkdir()
    with open(out / ".horizon-study.lock", "ab") as lock:  # held as a running study holds it
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        one_line(cli("study", "--scripts", str(scripts), "--out", str(out)), 2, "another horizon study")
    assert cli("study", "--scripts", str(scripts), "--out", str(out)).returncode == 1


def test_recover_refuses_a_path_a_live_run_is_writing(seed, tmp_path):
    live = tmp_path / "LIVE.mcap"
    partial = hlog.partial_path(live)
    partial.write_bytes(seed.read_bytes()[:20_000])  # a run still writing LIVE
    before = partial.read_bytes()
    one_line(cli("recover", str(seed), "--out", str(live)), 2, "another run is writing it")
    assert partial.read_bytes() == before and not live.exists()


def test_recover_of_x_partial_into_x_never_touches_its_input(seed, tmp_path):
    x = tmp_path / "X.mcap"
    src = hlog.partial_path(x)
    src.write_bytes(seed.read_bytes()[:30_000])
    before = src.read_bytes()
    p = cli("recover", str(src), "--out", str(x))
    assert p.returncode == 0, p.stderr
    assert src.read_bytes() == before and hlog.read_log(x).status == "incomplete"


@pytest.fixture(scope="module")
def big_partial(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """The .partial of a long ramp killed mid-run (SIGKILL: never finished)."""
    d = tmp_path_factory.mktemp("killed")
    out = d / "long.mcap"
    proc = _start(*RAMP, "--duration-s", "3600", "--out", str(out))
    partial = hlog.partial_path(out)
    _wait_for(lambda: partial.exists() and partial.stat().st_size > 1_500_000)
    proc.kill()
    proc.communicate(timeout=30)
    return partial.read_bytes()


@pytest.mark.parametrize("how", ["sigkill", "double_ctrl_c"])
def test_killed_or_double_interrupted_recovery_loses_nothing(big_partial, tmp_path, how):
    x = tmp_path / "X.mcap"
    src = hlog.partial_path(x)
    src.write_bytes(big_partial)
    proc = _start("recover", str(src), "--out", str(x))
    # signalled as it writes its copy (or after it finished: then the copy must be whole)
    copy = x.with_name(x.name + ".recovering.partial")
    _wait_for(lambda: copy.exists() or proc.poll() is not None, 120)
    if how == "sigkill":
        proc.kill()
    else:
        proc.send_signal(signal.SIGINT)
        time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert src.read_bytes() == big_partial  # the input, whole
    assert "Traceback" not in err
    if x.exists():  # finished before the signal: then whole
        assert hlog.read_log(x).metadata["recovered_from"] == src.name
    p = cli("recover", str(src), "--out", str(tmp_path / "again.mcap"))
    assert p.returncode == 0, p.stderr


# -- overwrite --------------------------------------------------------------------------------
def test_finished_outputs_are_refused_without_force(seed, tmp_path):
    log = tmp_path / "r.mcap"
    assert cli(*RAMP, "--duration-s", "3", "--out", str(log)).returncode == 0
    first = log.read_bytes()
    cases = [
        ([*RAMP, "--duration-s", "4", "--out", str(log)], log),
        (["run", str(ENTRY), "--duration-s", "5", "--out", str(log)], log),
        (["replay", str(seed), "--out", str(log)], log),
        (["recover", str(seed), "--out", str(log)], log),
    ]
    for args, path in cases:
        one_line(cli(*args), 2, "pass --force")
        assert path.read_bytes() == first, args
    sysf = tmp_path / "gyro.xml"
    sysf.write_text("mine")
    one_line(cli("export-system", "--out", str(sysf)), 2, "pass --force")
    assert sysf.read_text() == "mine"
    assert cli("export-system", "--out", str(sysf), "--force").returncode == 0
    assert cli("replay", str(seed), "--out", str(log), "--force").returncode == 0
    assert hlog.read_log(log).run["source"] == "replay"
    assert cli("paper", "--out", str(tmp_path / "p")).returncode == 0
    one_line(cli("paper", "--out", str(tmp_path / "p")), 2, "pass --force")
    bench = tmp_path / "b.json"
    bench.write_text("mine")
    one_line(cli("bench", "--out", str(bench)), 2, "pass --force")


def test_compare_names_each_logs_outputs_uniquely(seed, tmp_path):
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
        bank = "25" if d == "x" else "20"
        p = cli(
            "ramp",
            "--c",
            "0.05",
            "--case",
            "b",
            "--bank-deg",
            bank,
            "--duration-s",
            "4",
            "--out",
            str(tmp_path / d / "run.mcap"),
        )
        assert p.returncode == 0, p.stderr
    logs = [str(tmp_path / "x" / "run.mcap"), str(tmp_path / "y" / "run.mcap")]
    out = tmp_path / "cmp"
    p = cli("compare", *logs, "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert (out / "y_run_first2s.png").is_file() and not (out / "run_first2s.png").exists()
    report = (out / "report.md").read_bytes()
    one_line(cli("compare", *logs, "--out", str(out)), 2, "pass --force")
    assert (out / "report.md").read_bytes() == report
    assert cli("compare", *logs, "--out", str(out), "--force").returncode == 0


SWEEP = '[grid]\nkind = "ramp"\nbank_deg = [20, 25]\nduration_s = {d}\n'


def test_sweep_refuses_a_folder_of_another_sweep_or_other_files(tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text(SWEEP.format(d=3))
    b.write_text(SWEEP.format(d=4))
    out = tmp_path / "out"
    assert cli("sweep", str(a), "--out", str(out), "-j", "1").returncode == 0
    table = (out / "results.csv").read_text()
    one_line(cli("sweep", str(b), "--out", str(out), "-j", "1"), 2, "another sweep")
    assert (out / "results.csv").read_text() == table
    assert cli("sweep", str(a), "--out", str(out), "-j", "1").returncode == 0  # resume: its own
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "results.csv").write_text("mine")
    one_line(cli("sweep", str(a), "--out", str(tmp_path / "other")), 2, "not a sweep's folder")
    assert (tmp_path / "other" / "results.csv").read_text() == "mine"


# -- signals ----------------------------------------------------------------------------------
def _points(out: Path) -> list[dict]:
    return [json.loads(f.read_text())["result"] for f in (out / "points").glob("*.json")]


@pytest.mark.parametrize("how", ["group_sigterm", "main_sigterm", "main_sigint", "main_sigkill"])
def test_a_signalled_sweep_stores_no_unfinished_point_and_leaves_no_worker(tmp_path, how):
    cfg = tmp_path / "s.toml"
    cfg.write_text('[grid]\nkind = "ramp"\nbank_deg = [10, 15, 20, 25]\nduration_s = 3000\n')
    out = tmp_path / "out"
    proc = _start("sweep", str(cfg), "--out", str(out), "-j", "2")
    _wait_flying(proc.pid)
    t0 = time.time()
    if how == "group_sigterm":
        os.killpg(proc.pid, signal.SIGTERM)
    elif how == "main_sigkill":
        proc.kill()
    else:
        proc.send_signal(signal.SIGTERM if how == "main_sigterm" else signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    if how != "main_sigkill":
        assert time.time() - t0 < 20, "not prompt"
        assert proc.returncode in (130, 143) and "resume" in err and "Traceback" not in err, err
    _wait_for(lambda: not _session_alive(proc.pid), 30)  # no worker outlives the sweep
    assert all(r["status"] == "ok" for r in _points(out))  # nothing interrupted stored as failed


def _workers(sid: int, main: int) -> list[int]:
    """The sweep's pool workers: its session's Python processes other than the main one."""
    out = []
    for pid in _session_alive(sid):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if pid != main and b"spawn_main" in cmd:
            out.append(pid)
    return out


def _cpu_s(pid: int) -> float:
    """The CPU time a process has used, s (0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait_flying(main: int) -> None:
    """Until the sweep's two workers are flying their points: each has used 3 s of CPU, more than its
    start (the imports, the compiled instrument loaded) takes."""
    _wait_for(lambda: len(w := _workers(main, main)) == 2 and all(_cpu_s(p) > 3.0 for p in w), 120)


@pytest.mark.parametrize("how", ["group_sigterm", "worker_sigkill"])
def test_unfinished_points_are_re_run_by_a_resume(tmp_path, how):
    # a group SIGTERM (systemd, docker, Slurm) or a worker killed (BrokenProcessPool): the
    # unfinished points are not stored, failed or otherwise; the same command runs them
    cfg = tmp_path / "s.toml"
    cfg.write_text('[grid]\nkind = "ramp"\nbank_deg = [10, 15, 20, 25]\nduration_s = 300\n')
    out = tmp_path / "out"
    proc = _start("sweep", str(cfg), "--out", str(out), "-j", "2")
    # signalled once a point is stored: the others are flying or waiting (two workers, four points)
    _wait_for(lambda: any((out / "points").glob("*.json")) or proc.poll() is not None, 120)
    assert proc.poll() is None, "the sweep ended before it was signalled"
    if how == "group_sigterm":
        os.killpg(proc.pid, signal.SIGTERM)
    else:
        os.kill(_workers(proc.pid, proc.pid)[0], signal.SIGKILL)
    _out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err, err
    if how == "group_sigterm":
        assert proc.returncode == 143, err
    else:
        assert proc.returncode == 1 and "not stored as failed" in err, err
    stored = _points(out)
    assert len(stored) < 4 and all(r["status"] == "ok" for r in stored)
    p = cli("sweep", str(cfg), "--out", str(out), "-j", "2")
    assert p.returncode == 0, p.stderr
    assert len(_points(out)) == 4 and all(r["status"] == "ok" for r in _points(out))


def test_study_interrupted_leaves_no_unmarked_partial(tmp_path):
    d = tmp_path / "scripts"
    d.mkdir()
    _script(d, "a.xml", 'end="70.0"', 'end="3000.0"')
    _script(d, "b.xml", 'end="70.0"', 'end="3000.0"')
    out = tmp_path / "out"
    proc = _start("study", "--scripts", str(d), "--out", str(out))
    # signalled once a flight is stepping: its unfinished log holds more than its header
    _wait_for(lambda: any(f.stat().st_size > 200_000 for f in (out / "logs").glob("*.partial")), 120)
    proc.send_signal(signal.SIGTERM)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "Traceback" not in err, err
    _wait_for(lambda: not _session_alive(proc.pid), 30)
    assert not list((out / "logs").glob("*.partial"))
    for log in (out / "logs").glob("*.mcap"):
        assert hlog.read_log(log).status == "incomplete"
    assert json.loads((out / ".horizon-study.json").read_text())["state"] == "interrupted"


def test_an_interrupt_before_the_first_step_leaves_no_log(tmp_path):
    out = tmp_path / "early.mcap"
    previous = interrupts.install()
    try:
        interrupts._handler(signal.SIGINT, None)  # Ctrl-C as the run starts
        with pytest.raises(KeyboardInterrupt):
            log_ramp(ramp.RampSpec(0.05, "b", 25.0, duration_s=3.0), HorizonParams(), out)
    finally:
        interrupts.restore(previous)
    assert not out.exists() and not hlog.partial_path(out).exists()


# -- damaged summaries ------------------------------------------------------------------------
def _damaged(seed: Path) -> dict[str, bytes]:
    b = seed.read_bytes()
    cases = {"doubled": b + b, "garbage": b + b"garbage", "second_magic": b + b"\x89MCAP0\r\n"}
    for i in (len(b) - 12, len(b) - 30, len(b) - 60, len(b) - 150):
        flipped = bytearray(b)
        flipped[i] ^= 0x04
        cases[f"flip_{len(b) - i}_from_end"] = bytes(flipped)
    return cases


def test_damaged_summaries_are_never_complete(seed, tmp_path):
    for name, data in _damaged(seed).items():
        f = tmp_path / f"{name}.mcap"
        f.write_bytes(data)
        assert not hlog.scan(f).complete, name
        for args in (["info", str(f)], ["replay", str(f)], ["compare", str(f), "--out", str(tmp_path / "c")]):
            p = cli(*args)
            one_line(p, 2, "damaged")
            assert "complete" not in p.stdout


# -- tracebacks -------------------------------------------------------------------------------
def _hostile_logs(seed: Path, d: Path) -> list[Path]:
    res = hlog.scan(seed)
    fdm = next(m.data for m in res.messages if res.channels[m.channel_id].topic == "/fdm")
    if fdm[:4] == b"\x00\x01\x00\x00":  # a CDR record: t_s at bytes 4-12, roll_rad at 12-20
        import struct

        t_bad = fdm[:4] + struct.pack("<d", float("nan")) + fdm[12:]
        roll_bad = fdm[:12] + struct.pack("<d", float("inf")) + fdm[20:]
    else:
        obj = json.loads(fdm)
        t_bad = json.dumps({**obj, "t_s": "x"}).encode()
        roll_bad = json.dumps({**obj, "roll_rad": None}).encode()
    out = []
    for name, kw in {
        "dt_abc": {"run_patch": {"dt_s": "abc"}},
        "t_str": {"payload": {"/fdm": t_bad}},
        "roll_null": {"payload": {"/fdm": roll_bad}},
        "no_horizon": {"drop_topic": "/horizon"},
    }.items():
        rewrite_log(seed, d / f"{name}.mcap", **kw)
        out.append(d / f"{name}.mcap")
    return out


def test_hostile_logs_get_one_line(seed, tmp_path):
    for f in _hostile_logs(seed, tmp_path):
        for args in (
            ["info", str(f)],
            ["replay", str(f)],
            ["recover", str(f), "--out", str(tmp_path / "o.mcap")],
        ):
            p = cli(*args)
            assert "Traceback" not in p.stderr and p.returncode in (0, 2), (f.name, args, p.stderr)
            if p.returncode:
                one_line(p, 2)
            (tmp_path / "o.mcap").unlink(missing_ok=True)


def test_horizon_shorter_than_fdm_and_missing_dt(seed, tmp_path):
    import mcap.writer

    res = hlog.scan(seed)
    for name in ("short", "no_dt"):
        f = tmp_path / f"{name}.mcap"
        with open(f, "wb") as fh:
            w = mcap.writer.Writer(fh)
            w.start(profile="horizon_plugin", library="test")
            sch = {i: w.register_schema(s.name, s.encoding, s.data) for i, s in res.schemas.items()}
            ch = {
                i: w.register_channel(c.topic, c.message_encoding, sch[c.schema_id])
                for i, c in res.channels.items()
            }
            for a in res.attachments:
                data = a.data
                if a.name == "run.json" and name == "no_dt":
                    run = json.loads(data)
                    run.pop("dt_s")
                    data = json.dumps(run).encode()
                w.add_attachment(0, 0, a.name, a.media_type, data)
            hor = 0
            for m in res.messages:
                if res.channels[m.channel_id].topic == "/horizon":
                    hor += 1
                    if name == "short" and hor > 50:
                        continue
                w.add_message(ch[m.channel_id], m.log_time, m.data, m.publish_time)
            for md in res.metadata:
                meta = dict(md.metadata)
                if name == "no_dt":
                    meta.pop("dt_s", None)
                w.add_metadata(md.name, meta)
            w.finish()
        for args in (["info", str(f)], ["replay", str(f)], ["compare", str(f), "--out", str(tmp_path / "c")]):
            one_line(cli(*args), 2, "/horizon has" if name == "short" else "dt_s")


def _http_server() -> tuple[http.server.HTTPServer, int]:
    srv = http.server.HTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return srv, srv.server_address[1]


def test_the_44_tracebacks_are_one_line(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(d=3))
    (tmp_path / "s5.toml").write_text("[grid]\nscript = 5\n")
    (tmp_path / "a_file").write_text("x")
    dt10 = _script(tmp_path, "dt10.xml", 'dt="0.008333333333333333"', 'dt="10"')
    assert 'dt="10"' in dt10.read_text()
    srv, port = _http_server()
    try:
        cases = [
            (["sweep", str(tmp_path), "--out", "o"], "is a directory"),
            (["compare", str(SCRIPTS / "x.mcap"), "--out", str(READ_ONLY)], "--out"),
            (["sweep", str(cfg), "--out", str(READ_ONLY)], "--out"),
            (["study", "--out", str(READ_ONLY)], "--out"),
            (["paper", "--out", str(READ_ONLY)], "--out"),
            (["export-system", "--out", "/sys/gyro.xml"], "--out"),
            (["compare", str(cfg), "--out", str(tmp_path / "a_file")], "not a directory"),
            ([*RAMP, "--duration-s", "4", "--out", str(tmp_path)], "is a directory"),
            (["sweep", str(cfg), "--out", "o", "-j", "-1"], "-j/--jobs"),
            (["bench", "--repeats", "0"], "--repeats"),
            (["bench", "--duration-s", "nan"], "--duration-s"),
            (["bench", "--out", str(tmp_path / "missing" / "b.json")], "does not exist"),
            (["sweep", str(tmp_path / "s5.toml"), "--out", "o"], "script = 5"),
            (["run", str(dt10)], 'dt="10"'),
            (["run", str(_script(tmp_path, "b89.xml", 'value="25" action', 'value="89" action'))], "89"),
            (["run", str(_script(tmp_path, "b180.xml", 'value="25" action', 'value="180" action'))], "180"),
            (["run", str(_script(tmp_path, "e308.xml", 'end="70.0"', 'end="1e308"'))], "end="),
            (["sweep", str(cfg), "--out", "o", "--scheduler", "garbage"], "--scheduler"),
            (["sweep", str(cfg), "--out", "o", "--scheduler", "http://127.0.0.1:8787"], "http://"),
            (["sweep", str(cfg), "--out", "o", "--scheduler", f"tcp://127.0.0.1:{port}"], "not a Dask"),
        ]
        for args, needle in cases:
            one_line(cli(*args), 2, needle)
    finally:
        srv.shutdown()


# -- unbounded input --------------------------------------------------------------------------
def test_unbounded_runs_are_refused_before_they_start_with_the_estimate(tmp_path):
    big = tmp_path / "big.toml"
    banks = ", ".join(str(1 + i * 0.07) for i in range(1000))
    alphas = ", ".join(str(1 + i * 0.04) for i in range(1000))
    big.write_text(f"[grid]\nkind = 'ramp'\nbank_deg = [{banks}]\nalpha_deg = [{alphas}]\n")
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(d=3))
    e9 = _script(tmp_path, "e9.xml", 'end="70.0"', 'end="1e9"')
    cases = [
        (["run", str(ENTRY), "--duration-s", "0"], "--duration-s"),
        (["run", str(ENTRY), "--duration-s", "-1"], "--duration-s"),
        (["run", str(ENTRY), "--duration-s", "nan"], "--duration-s"),
        ([*RAMP, "--duration-s", "1e9", "--out", "r.mcap"], "TB"),
        ([*RAMP, "--dt-s", "1e-12", "--out", "r.mcap"], "steps"),
        (["run", str(e9), "--out", "r.mcap"], "--max-steps"),
        (["study", "--scripts", str(tmp_path), "--out", "st"], "--max-steps"),
        (["sweep", str(big), "--out", "o"], "1e+06 points"),
        (["sweep", str(cfg), "--out", "o", "-j", "0"], "-j/--jobs"),
        (["sweep", str(cfg), "--out", "o", "--scheduler", ""], "--scheduler"),
        ([*RAMP, "--eps-per-s", "1e9", "--out", "r.mcap"], "--eps-per-s"),
        (["export-system", "--out", "s.xml", "--prefix", "../x"], "--prefix"),
    ]
    for args, needle in cases:
        t0 = time.time()
        one_line(cli(*args), 2, needle)
        assert time.time() - t0 < 30
    assert not Path("r.mcap").exists() and not Path("o").exists()
    # each bound is an option: a lower one refuses a small run, the default lets it run
    one_line(cli(*RAMP, "--duration-s", "3", "--out", "ok.mcap", "--max-steps", "100"), 2, "limit of 100")
    assert cli(*RAMP, "--duration-s", "3", "--out", "ok.mcap").returncode == 0
    one_line(cli("sweep", str(cfg), "--out", "o", "--max-points", "1"), 2, "--max-points")


def test_remote_scheduler_without_security_is_warned_about(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(d=3))
    # 0.0.0.0 is not a loopback address (nothing leaves this machine: the port is closed)
    p = cli("sweep", str(cfg), "--out", "o", "--scheduler", "tcp://0.0.0.0:1")
    assert p.returncode == 2 and "warning" in p.stderr and "neither encrypted nor authenticated" in p.stderr
    p = cli("sweep", str(cfg), "--out", "o", "--scheduler", "tls://0.0.0.0:1", "--tls-ca-file", "nope.pem")
    one_line(p, 2, "--tls-ca-file")


def test_a_real_scheduler_on_127_0_0_1_passes_the_checks(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(d=3))
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        dashboard_address=None,
        host="127.0.0.1",
        protocol="tcp",
    ) as cluster:
        p = cli("sweep", str(cfg), "--out", "o", "--scheduler", cluster.scheduler_address, "--json")
    assert p.returncode == 0 and "warning" not in p.stderr, p.stderr
    assert json.loads(p.stdout)["points"] == 2
