"""Batch replay, the benchmark's structure, and sweeps. No timed assertions: speed is
measured by ``horizon bench``, not asserted here."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import SCRIPTS

import horizon_plugin
from horizon_plugin import log as hlog
from horizon_plugin.analysis.replay import replay_rows
from horizon_plugin.instrument import batch
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.rows import outputs_from_rows
from horizon_plugin.paper import ramp
from horizon_plugin.study.sweep import load_config, run_sweep


@pytest.fixture(scope="module")
def flight_log(tmp_path_factory: pytest.TempPathFactory) -> Path:

    path = tmp_path_factory.mktemp("flight") / "flight.mcap"
    horizon_plugin.run_script(SCRIPTS / "turn_entry_25deg_1s_uncoordinated.xml", path, duration_s=20.0)
    return path


def test_batch_replay_equals_scalar_replay_for_every_set(flight_log):
    # The batch replay equals the scalar replay for every set to 1e-12 rad (the same
    # arithmetic over arrays; only transcendental functions may differ in the last bit).
    log = hlog.read_log(flight_log, topics=("/fdm", "/horizon"))
    samples = list(hlog.iter_fdm_samples(log))
    sets = [
        HorizonParams(eps_per_s=e, alpha_rad=math.radians(a))
        for e in (1 / 6, 1 / 12, 1 / 24)
        for a in (2.0, 3.0, 5.0)
    ] + [HorizonParams(pitch_limit_rad=math.radians(1.0))]  # one that tumbles
    res = batch.replay_batch(batch.prepare(samples, log.dt_s, 0.5), sets, times_s=[6.0], record=True)
    assert (
        res.indicated_roll_rad is not None
        and res.indicated_pitch_rad is not None
        and res.tilt_rad is not None
    )
    for i, p in enumerate(sets):
        outs = outputs_from_rows(replay_rows(log, p))
        for name, arr in (
            ("indicated_roll_rad", res.indicated_roll_rad),
            ("indicated_pitch_rad", res.indicated_pitch_rad),
            ("tilt_rad", res.tilt_rad),
        ):
            scalar = np.array([getattr(o, name) for o in outs])
            assert np.abs(scalar - arr[:, i]).max() <= 1e-12, (i, name)
        assert bool(res.tumbled[i]) == any(o.tumbled for o in outs[-1:]) or res.tumbled[i]
    assert res.tumbled[-1]  # the 1-deg pitch stop is hit


def test_batch_fast_path_equals_the_recorded_replay(flight_log):
    # without record the batch steps the sets' RK4 stages vectorised over blocks (the stage angles
    # by a series from the step's carried ones); with record, on the kernel to the last bit: the
    # two agree to 1e-12 rad for sets that saturate, tumble, carry a compensating tilt or erect
    # laterally only, over more sets than one block holds
    log = hlog.read_log(flight_log, topics=("/fdm",))
    inputs = batch.prepare(list(hlog.iter_fdm_samples(log)), log.dt_s, 0.5)
    sets = [
        HorizonParams(eps_per_s=e, alpha_rad=math.radians(a))
        for e in (1 / 6, 1 / 24, 2.0)
        for a in (0.5, 3.0, 10.0)
    ] + [
        HorizonParams(pitch_limit_rad=math.radians(1.0)),
        HorizonParams(roll_limit_rad=math.radians(10.0)),
        HorizonParams(compensating_tilt_rad=0.08),
        HorizonParams(fore_aft_erection=False),
    ]
    sets = sets * (batch.BLOCK_SETS // len(sets) + 1)
    times = [0.0, 3.0, 6.0, 10.0, 19.0, 1e9]
    fast = batch.replay_batch(inputs, sets, times_s=times)
    rec = batch.replay_batch(inputs, sets, times_s=times, record=True)
    assert rec.tilt_rad is not None
    np.testing.assert_allclose(fast.tilt_at_rad, rec.tilt_at_rad, atol=1e-12, rtol=0)
    np.testing.assert_allclose(fast.max_tilt_rad, rec.max_tilt_rad, atol=1e-12, rtol=0)
    np.testing.assert_allclose(rec.max_tilt_rad, rec.tilt_rad.max(axis=0), atol=0, rtol=0)
    np.testing.assert_array_equal(fast.tumbled, rec.tumbled)
    assert fast.tumbled.any() and not fast.tumbled.all()


def test_bench_reports_every_variant_and_the_ratios():
    # a tiny bench (1 repeat, 3 s at 120 Hz, batches of 1 and 10 sets over 50 steps): its structure,
    # each figure consistent with the others, and each ratio the ratio of the steps/s it reports
    import os
    import platform

    import numpy

    from horizon_plugin.study.bench import run_bench, to_text

    res = run_bench(repeats=1, duration_s=3.0, batch_sizes=(1, 10), batch_steps=50)
    v = res["variants"]
    assert set(v) == {
        "a_bare",
        "b_coupled",
        "c_logged",
        "d_jsbsim_csv",
        "g_native_bare",
        "e_ramp",
        "e_replay",
    }
    for key, r in v.items():
        # 3 s of flight at 120 Hz (the ramp's samples hold both ends), timed once
        assert r["steps"] == (361 if key == "e_ramp" else 360) and r["repeats"] == 1, key
        assert r["median_s"] > 0 and math.isfinite(r["median_s"]), key
        assert r["steps_per_s"] == pytest.approx(r["steps"] / r["median_s"], rel=1e-12), key
        assert r["min_steps_per_s"] == r["steps_per_s"] == r["max_steps_per_s"], key  # one repeat
    assert v["c_logged"]["log_bytes"] > 0 and v["d_jsbsim_csv"]["csv_bytes"] > 0  # both really wrote
    a, b, c, d, g = (
        v[k]["steps_per_s"] for k in ("a_bare", "b_coupled", "c_logged", "d_jsbsim_csv", "g_native_bare")
    )
    # the ratios are of run times (lower is faster): the inverse ratios of the steps/s
    assert res["coupled_over_bare"] == a / b
    assert res["logged_over_bare"] == a / c
    assert res["logged_over_jsbsim_csv"] == d / c
    assert res["native_over_bare"] == a / g
    assert res["targets"] == {
        "coupled_over_bare<=1.35": a / b <= 1.35,
        "logged_over_bare<=2.2": a / c <= 2.2,
        "logged_faster_than_jsbsim_csv": c > d,
        "batch_10000_under_120ns": False,  # no batch of 10,000 sets was timed
        "native_over_bare<=1.25": a / g <= 1.25,
    }
    assert set(res["batch_replay"]) == {"1", "10"}
    for n, r in res["batch_replay"].items():
        assert r["steps"] == 50 and r["repeats"] == 1, n
        assert r["ns_per_set_step"] == pytest.approx(r["median_s"] / (int(n) * 50) * 1e9, rel=1e-12), n
    assert res["duration_s"] == 3.0
    m = res["machine"]
    assert m["cpus"] == os.cpu_count() and m["python"] == platform.python_version()
    assert m["numpy"] == numpy.__version__
    assert m.get("cpu_model", "?") != ""  # where /proc/cpuinfo names it
    text = to_text(res)
    assert f"coupled/bare {a / b:.2f}" in text and f"logged/jsbsim-csv {d / c:.2f}" in text


SWEEP = """
[defaults]
duration_s = 9.0

[grid]
kind = "jsbsim"
script = "turn_entry_25deg_1s_case_b.xml"
alpha_deg = [2, 3]

[[point]]
kind = "ramp"
bank_deg = 25
case = "a"
duration_s = 4.0

[[point]]
kind = "jsbsim"
script = "no_such_script.xml"
"""


def _table(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(open(path)))


@pytest.fixture(scope="module")
def pool_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("sweep")
    cfg = d / "sweep.toml"
    cfg.write_text(SWEEP)
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "horizon_plugin",
            "sweep",
            str(cfg),
            "--out",
            str(d / "pool"),
            "-j",
            "2",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 1, p.stderr  # one point fails (bad script): reported, the others finish
    obj = json.loads(p.stdout)
    assert obj["points"] == 4 and obj["failed"] == 1
    return cfg, d / "pool"


def test_failed_point_is_reported_and_the_others_finish(pool_sweep):
    _cfg, out = pool_sweep
    rows = _table(out / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "failed"]
    assert "no such script" in rows[3]["error"]
    assert (out / "summary.png").is_file()
    assert float(rows[0]["E_1s_rad"]) < float(rows[1]["E_1s_rad"])  # alpha 2 < alpha 3


def test_dask_local_cluster_gives_the_same_table(pool_sweep, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    cfg, pool_out = pool_sweep
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        run_sweep(cfg, tmp_path / "dask", executor=client.get_executor(), progress=False)
    assert (tmp_path / "dask" / "results.csv").read_text() == (pool_out / "results.csv").read_text()


def test_results_do_not_depend_on_order_or_executor(pool_sweep, tmp_path):
    # the same points in reverse order, run serially in-process: the same rows, keyed by the point's
    # parameters (ids), with identical numbers
    from concurrent.futures import ThreadPoolExecutor

    cfg, pool_out = pool_sweep
    points, _ = load_config(cfg)
    with ThreadPoolExecutor(1) as ex:
        run_sweep(cfg, tmp_path / "serial", executor=ex, progress=False)
    a = {r["id"]: r for r in _table(pool_out / "results.csv")}
    b = {r["id"]: r for r in _table(tmp_path / "serial" / "results.csv")}
    assert a == b and len(a) == len(points)


def test_interrupted_sweep_resumes_where_it_stopped(pool_sweep, tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    cfg, _ = pool_sweep
    out = tmp_path / "resume"
    seen: list[int] = []

    class Stop(Exception):
        pass

    def stop_after_first(point, result):
        seen.append(point.index)
        raise Stop

    with ThreadPoolExecutor(1) as ex, pytest.raises(Stop):
        run_sweep(cfg, out, executor=ex, progress=False, on_result=stop_after_first)
    assert len(list((out / "points").glob("*.json"))) == 1
    ran: list[int] = []
    with ThreadPoolExecutor(1) as ex:
        run_sweep(cfg, out, executor=ex, progress=False, on_result=lambda p, r: ran.append(p.index))
    assert seen[0] not in ran and len(ran) == 3  # only the points not done yet
    assert len(_table(out / "results.csv")) == 4


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[grid]\nalpha_deg = [-1]\n", "alpha_deg"),
        ("[grid]\nbogus = 1\n", "unknown key"),
        ("[grid\n", "not valid TOML"),
        ("[defaults]\nduration_s = 5\n", "no points"),
        ("[grid]\ncase = ['c']\n", "case"),
    ],
)
def test_bad_sweep_configs(tmp_path, text, needle):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    p = subprocess.run(
        [sys.executable, "-m", "horizon_plugin", "sweep", str(cfg), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_ramp_sweep_point_matches_the_ramp_module(tmp_path):
    from horizon_plugin.study.sweep import run_point

    params = {
        "kind": "ramp",
        "script": "",
        "bank_deg": 25.0,
        "roll_in_time_s": 1.0,
        "speed_kmh": 300.0,
        "case": "b",
        "aircraft": "a5m4",
        "eps_per_s": 1 / 12,
        "alpha_deg": 3.0,
        "duration_s": 5.0,
        "left": False,
    }
    res = run_point(params)
    from horizon_plugin.paper import model as paper

    c = paper.c_for_bank(25.0, 1.0, "b")
    s = ramp.run_ramp(ramp.RampSpec(c, "b", 25.0, 5.0), HorizonParams())
    assert res["status"] == "ok" and res["E_1s_rad"] == s.E_1s_rad
