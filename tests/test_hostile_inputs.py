"""Garbage refused, work bounded: hostile logs, options and files each get one line on stderr and
exit status 2 before anything is computed, never a traceback or output that looks complete."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import SCRIPTS, cli, rewrite_log

from horizon_plugin import log as hlog
from horizon_plugin.analysis.runs import log_ramp
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.log import cdr
from horizon_plugin.log.checks import DT_TOLERANCE
from horizon_plugin.paper import ramp


@pytest.fixture(scope="module")
def seed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 3 s ramp log at 60 Hz."""
    path = tmp_path_factory.mktemp("seed") / "seed.mcap"
    spec = ramp.RampSpec(0.05, "b", 25.0, duration_s=3.0, lead_in_s=0.5, dt_s=1 / 60)
    log_ramp(spec, HorizonParams(), path)
    return path


def _rewrite(src: Path, dst: Path, t_s=None, run_patch: dict | None = None) -> Path:
    """``src`` copied with /fdm's and /horizon's ``t_s`` set by ``t_s(i, t)`` and run.json patched
    (a dict value is merged into the field's object)."""
    run = json.loads(next(a.data for a in hlog.scan(src).attachments if a.name == "run.json"))
    merged = {k: {**run.get(k, {}), **v} if isinstance(v, dict) else v for k, v in (run_patch or {}).items()}
    dtypes = {"/fdm": cdr.FDM_DTYPE, "/horizon": cdr.HORIZON_DTYPE}

    def message(topic: str, i: int, data: bytes) -> bytes:
        if t_s is None or topic not in dtypes:
            return data
        rec = np.frombuffer(data, dtypes[topic]).copy()
        rec["t_s"] = t_s(i, float(rec["t_s"][0]))
        return rec.tobytes()

    rewrite_log(src, dst, run_patch=merged or None, message=message)
    return dst


def _refused(p, *needles: str) -> None:
    """One line on stderr holding ``needles``, exit status 2, nothing on stdout."""
    err = p.stderr.strip()
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "\n" not in err and "Traceback" not in err and "Warning" not in err, err
    assert p.stdout == "", p.stdout
    for n in needles:
        assert n in err, err


# -- logs ------------------------------------------------------------------------------------
TIME_CASES = {
    "backwards": (lambda i, t: 3.5 - t, "expected time to run forward"),
    "all zero": (lambda i, t: 0.0, "expected time to run forward"),
    "alternating": (lambda i, t: (i % 2) / 60, "expected time to run forward"),
    "twice the step": (lambda i, t: 2 * t, "expected every step within"),
}


@pytest.mark.parametrize("case", sorted(TIME_CASES))
def test_log_whose_time_does_not_run_by_its_step_is_refused(seed, tmp_path, case):
    fn, needle = TIME_CASES[case]
    path = _rewrite(seed, tmp_path / "bad.mcap", t_s=fn)
    with pytest.raises(hlog.LogError, match=needle):
        hlog.read_log(path)
    for cmd in (["info"], ["replay"], ["frames", "--at", "1", "--out", str(tmp_path / "frames")]):
        _refused(cli(cmd[0], str(path), *cmd[1:]), str(path), "t_s", needle)
    assert not (tmp_path / "frames").exists()


def test_steps_within_the_tolerance_are_read(seed, tmp_path):
    # time a float sum would drift, well inside the stated tolerance: read as it is
    path = _rewrite(seed, tmp_path / "jitter.mcap", t_s=lambda i, t: t * (1 + DT_TOLERANCE / 10))
    assert hlog.read_log(path).complete


@pytest.mark.parametrize(
    ("patch", "needles"),
    [
        ({"dt_s": 1e6}, ("dt_s = 1000000.0", "expected a step in seconds in (0, 1]")),
        ({"dt_s": 1e-300}, ("dt_s = 1e-300", "steps by 0.0166667 s", "within 1% of dt_s")),
        ({"dt_s": 1 / 120}, ("dt_s = 0.00833333", "steps by 0.0166667 s")),
        ({"instrument": {"eps_per_s": 1e9}}, ("instrument.eps_per_s", "in [0, 10] 1/s")),
        ({"instrument": {"alpha_rad": -1.0}}, ("instrument.alpha_rad",)),
        ({"instrument": {"warp": 1}}, ("unknown field(s) ['warp']",)),
        ({"instrument": [1, 2]}, ("instrument = [1, 2], expected an object",)),
    ],
)
def test_run_description_out_of_range_is_refused(seed, tmp_path, patch, needles):
    path = _rewrite(seed, tmp_path / "bad.mcap", run_patch=patch)
    for cmd in ("info", "replay"):
        _refused(cli(cmd, str(path)), "run.json", *needles)


def test_fifo_and_device_are_refused_not_read(tmp_path):
    fifo = tmp_path / "log.mcap"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero")):
        for cmd in ("info", "replay"):
            _refused(cli(cmd, str(path)), str(path), "not a regular file")


def test_valid_log_still_reads(seed):
    log = hlog.read_log(seed)
    assert log.complete and len(log.topic("/fdm")["t_s"]) == 181


# -- a run shortened before its roll-in ------------------------------------------------------
def test_run_ending_before_its_roll_in_says_so(tmp_path):
    # the roll-in is at 5 s: a 4 s run flies none of it, and says so instead of figures at 1 s
    out = tmp_path / "short.mcap"
    p = cli("run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--duration-s", "4", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert (
        "the roll-in at 5.000 s lies beyond the run, which ends at 3.992 s: no roll-in was flown" in p.stdout
    )
    assert "bank at 1 s" not in p.stdout and "E at 1 s 0" not in p.stdout
    assert hlog.read_log(out).run["roll_in_start_s"] == 5.0


# -- options that asked for unbounded or meaningless work ------------------------------------
@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["compensate", "--c", "1e-300"], ("--c 1e-300", "not within the 120 s turn")),
        (["compensate", "--turn-s", "1e6"], ("1.2e+08 steps", "--max-steps")),
        (["bench", "--duration-s", "1e-300"], ("--duration-s 1e-300", "lead-in")),
    ],
)
def test_option_asking_for_no_answer_or_unbounded_work_is_refused(args, needles):
    _refused(cli(*args), *needles)


def test_compensate_bound_is_raised_by_max_steps():
    p = cli("compensate", "--turn-s", "120", "--max-steps", "1000")
    _refused(p, "1.46e+04 steps", "limit of 1000")


def test_animation_and_frames_are_bounded(seed, tmp_path):
    _refused(
        cli("animate", str(seed), "--speed", "5e-324", "--out", str(tmp_path / "a.gif")),
        "unboundedly many frames",
        "--max-frames",
    )
    at = ",".join(f"{1 + i / 1000:g}" for i in range(3000))
    _refused(
        cli("frames", str(seed), "--at", at, "--out", str(tmp_path / "f")),
        "--at: 3000 instants, more than the limit of 2000",
    )
    assert not (tmp_path / "a.gif").exists() and not (tmp_path / "f").exists()
    p = cli("frames", str(seed), "--at", "1,2", "--max-frames", "1", "--out", str(tmp_path / "f"))
    _refused(p, "2 instants, more than the limit of 1")


# -- sweep -----------------------------------------------------------------------------------
RAMPS = '[grid]\nkind = "ramp"\nbank_deg = [20, 25]\nduration_s = {d}\n'


def test_sweep_config_that_is_no_file_or_too_big_is_refused(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (1 << 20) + "\n" + RAMPS.format(d=3))
    out = tmp_path / "out"
    for cfg in ("/dev/zero", "/dev/urandom", str(fifo)):
        _refused(cli("sweep", cfg, "--out", str(out)), cfg, "not a regular file")
    _refused(cli("sweep", str(big), "--out", str(out)), "more than 1048576 bytes")
    assert not out.exists()


def test_sweep_point_over_the_step_bound_is_refused_before_any_runs(tmp_path):
    cfg = tmp_path / "long.toml"
    cfg.write_text(RAMPS.format(d=36000))
    out = tmp_path / "out"
    _refused(cli("sweep", str(cfg), "--out", str(out)), "point 0: 36000 s", "4.32e+06 steps", "--max-steps")
    assert not out.exists()


def test_sweep_resume_runs_a_damaged_point_again(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(RAMPS.format(d=3))
    out = tmp_path / "out"
    assert cli("sweep", str(cfg), "--out", str(out), "-j", "1").returncode == 0
    table = (out / "results.csv").read_bytes()
    cut, bad = sorted((out / "points").glob("*.json"))
    cut.write_bytes(cut.read_bytes()[:30])  # a point file cut mid-write
    obj = json.loads(bad.read_text())
    obj["result"]["max_tilt_rad"] = "evil"  # one damaged value
    bad.write_text(json.dumps(obj))
    p = cli("sweep", str(cfg), "--out", str(out), "-j", "1")
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert f"{cut}: not valid JSON (cut or damaged); point" in p.stderr
    assert f"{bad}: max_tilt_rad = 'evil', expected a number or null; point" in p.stderr
    assert (out / "results.csv").read_bytes() == table  # both run again, the same table
    p = cli("sweep", str(cfg), "--out", str(out), "-j", "1")
    assert p.returncode == 0 and "run again" not in p.stderr, p.stderr


# -- signals to a sweep ----------------------------------------------------------------------
def _alive(sid: int) -> list[int]:
    """The session's processes that still run (a zombie waiting for its reaping is not)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if os.getsid(int(d.name)) == sid and "Z" not in (d / "stat").read_text().split(")")[1][:3]:
                    pids.append(int(d.name))
            except (OSError, IndexError):
                pass
    return pids


def _wait(cond, timeout_s: float) -> float:
    """Poll ``cond`` until it holds; the seconds it took."""
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout_s, "timed out"
        time.sleep(0.01)
    return time.monotonic() - t0


def _sweep_analysing(tmp_path: Path) -> subprocess.Popen[str]:
    """A one-point sweep whose worker has just finished its run and is analysing its log."""
    cfg = tmp_path / "s.toml"
    cfg.write_text('[grid]\nkind = "ramp"\nbank_deg = [25]\nduration_s = 1500\n')
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "horizon_plugin",
            "sweep",
            str(cfg),
            "--out",
            str(out),
            "-j",
            "1",
            "--keep-logs",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    # the kept log is renamed from its .partial when the run ends: the analysis starts then
    _wait(lambda: proc.poll() is not None or bool(list(out.glob("logs/*.mcap"))), 120)
    assert proc.poll() is None, proc.communicate()
    return proc


def test_sigterm_to_a_sweep_analysing_ends_it_within_a_second(tmp_path):
    proc = _sweep_analysing(tmp_path)
    proc.send_signal(signal.SIGTERM)
    took_s = _wait(lambda: proc.poll() is not None, 30)
    _out, err = proc.communicate()
    assert proc.returncode == 143 and "resume" in err and "Traceback" not in err, err
    assert took_s < 1.5, f"{took_s:.2f} s to end"  # measured 0.5-0.6 s (main: 11.4 s)
    _wait(lambda: not _alive(proc.pid), 3)
    assert not list((tmp_path / "out" / "points").glob("*.json"))  # the interrupted point: not stored


def test_workers_end_with_a_killed_sweep(tmp_path):
    proc = _sweep_analysing(tmp_path)
    proc.kill()
    took_s = _wait(lambda: not _alive(proc.pid), 10)
    proc.communicate()
    assert took_s < 3, f"workers lived {took_s:.2f} s after the sweep"  # measured 0.4 s (main: 10 s)
