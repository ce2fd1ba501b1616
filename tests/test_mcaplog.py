"""The MCAP log format: written, read back, replayed, validated by other readers, recovered."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import REPO, cli, rewrite_log
from mcap.reader import SeekingReader

from horizon_plugin import log as hlog
from horizon_plugin.analysis.replay import replay
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.rows import step_row
from horizon_plugin.log import NS_PER_S, read_log
from horizon_plugin.loop.runner import Collector
from horizon_plugin.paper import model as paper
from horizon_plugin.paper import ramp
from horizon_plugin.paper import tables as paper_tables

VALIDATOR = REPO / "tools" / "mcap_validate"


@pytest.fixture(scope="module")
def ramp_log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Collector, ramp.RampSpec]:
    """A 12 s ramp log, and every step the writer was given (the reference for the round trip)."""
    d = tmp_path_factory.mktemp("ramp")
    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=12.0)
    path = d / "r.mcap"
    col = Collector(keep_all=True)
    from horizon_plugin.instrument.gyro import GyroHorizon
    from horizon_plugin.loop.runner import step_instrument

    params = HorizonParams()
    gh = GyroHorizon(params)
    with hlog.LogWriter(path, ramp.run_description(spec, params)) as w:
        for k, s in enumerate(ramp.samples(spec)):
            out = step_instrument(gh, k, spec.dt_s, s)
            w.write_block(k, np.array([step_row(s, out)]))
            col.write_block(k, np.array([step_row(s, out)]))
    return path, col, spec


def test_round_trip_of_every_field(ramp_log):
    path, col, spec = ramp_log
    log = read_log(path)
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    n = spec.steps + 1
    assert len(fdm["t_s"]) == len(hor["t_s"]) == n
    for name in (
        "t_s",
        "roll_rad",
        "pitch_rad",
        "heading_rad",
        "p_rad_s",
        "q_rad_s",
        "r_rad_s",
        "turn_rate_rad_s",
        "tas_m_s",
        "altitude_m",
        "alpha_rad",
        "beta_rad",
        "load_factor",
    ):
        np.testing.assert_array_equal(fdm[name], [getattr(s, name) for s in col.fdm], err_msg=name)
    np.testing.assert_array_equal(
        fdm["specific_force_body_m_s2"], [s.specific_force_body_m_s2 for s in col.fdm]
    )
    assert "controls.aileron" not in fdm  # absent for runs without an FDM (the log schema's /fdm controls)
    for name in hlog.HORIZON_FLOAT_FIELDS:
        np.testing.assert_array_equal(hor[name], [getattr(o, name) for o in col.out], err_msg=name)
    assert list(hor["regime"]) == [o.regime for o in col.out]
    assert list(hor["tumbled"]) == [o.tumbled for o in col.out]
    np.testing.assert_array_equal(hor["spin_axis"], [o.spin_axis for o in col.out])
    tf = log.topic("/tf")
    assert set(tf["child_frame_id"]) == {"aircraft", "gyro"}
    q = np.stack([tf[f"rotation.{c}"] for c in "xyzw"], axis=1)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)


def test_log_times_are_integer_steps(ramp_log):
    path, _, spec = ramp_log
    log = read_log(path)
    dt_ns = round(spec.dt_s * NS_PER_S)
    for topic in ("/fdm", "/horizon"):
        t = log.log_time_ns[topic]
        assert t.dtype == np.int64
        np.testing.assert_array_equal(t, np.arange(spec.steps + 1, dtype=np.int64) * dt_ns)
        assert np.all(np.diff(t) > 0)
    tf = log.log_time_ns["/tf"]
    assert np.all(np.diff(tf) >= 0)


def test_metadata_and_attachments(ramp_log):
    path, _, spec = ramp_log
    log = read_log(path)
    m = log.metadata
    assert m["status"] == "complete" and m["source"] == "ramp"
    assert m["schema_version"] == str(hlog.SCHEMA_VERSION)
    for key in (
        "version",
        "aircraft",
        "script",
        "dt_s",
        "roll_in_start_s",
        "instrument",
        "c_rad_s2",
        "case",
        "bank_deg",
    ):
        assert key in m, key
    assert float(m["dt_s"]) == spec.dt_s
    assert HorizonParams.from_dict(json.loads(m["instrument"])) == HorizonParams()
    run = json.loads(log.attachments["run.json"])
    assert run["c_rad_s2"] == 0.05 and run["schema_version"] == hlog.SCHEMA_VERSION


def test_indexed_reader_summary_is_consistent(ramp_log):
    # The mcap package's SeekingReader reads through the summary: statistics, chunk indexes and
    # message indexes must be present and agree with a linear pass.
    path, _, spec = ramp_log
    with open(path, "rb") as fh:
        r = SeekingReader(fh, validate_crcs=True)
        summary = r.get_summary()
        assert summary is not None and summary.statistics is not None
        assert len(summary.chunk_indexes) >= int(spec.duration_s)  # a chunk per simulated second
        assert all(ci.message_index_offsets for ci in summary.chunk_indexes)
        counts: dict[str, int] = {}
        for _schema, ch, _msg in r.iter_messages():
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
        stats = {
            summary.channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()
        }
        assert (
            counts
            == stats
            == {"/fdm": spec.steps + 1, "/horizon": spec.steps + 1, "/tf": 2 * (spec.steps + 1)}
        )
        assert summary.statistics.message_count == sum(counts.values())
        assert [m.name for m in r.iter_metadata()] == ["horizon_plugin"]
        assert [a.name for a in r.iter_attachments()] == ["run.json"]


def _node_validate(path: Path) -> dict:
    if shutil.which("node") is None or not (VALIDATOR / "node_modules").exists():
        if os.environ.get("CI"):
            pytest.fail(
                "the independent MCAP validator is not installed (.ci/run runs npm ci in tools/mcap_validate)"
            )
        pytest.skip(
            "node or tools/mcap_validate/node_modules missing (run: npm ci --prefix tools/mcap_validate)"
        )
    p = subprocess.run(
        ["node", str(VALIDATOR / "validate.mjs"), str(path)], capture_output=True, text=True, timeout=120
    )
    return json.loads(p.stdout)


def test_independent_reader_validates_summary_and_crcs(ramp_log):
    # Foxglove's TypeScript reader (@mcap/core), an implementation that is not this project's:
    # indexed read with chunk CRCs, linear read with the data-section CRC, statistics agree.
    path, _, spec = ramp_log
    v = _node_validate(path)
    assert v["ok"], v
    n = spec.steps + 1
    want = {"/fdm": n, "/horizon": n, "/tf": 2 * n}
    assert v["statisticsCounts"] == v["indexedCounts"] == v["linearCounts"] == want
    assert v["chunkIndexes"] == v["chunkCount"] >= 12 and v["footer"] and v["logTimeOrdered"]
    assert v["dataSectionCrc"] not in (None, 0)
    assert {(s["name"], s["encoding"]) for s in v["schemas"]} == {
        ("horizon_plugin_msgs/msg/Fdm", "ros2msg"),
        ("horizon_plugin_msgs/msg/Horizon", "ros2msg"),
        ("foxglove_msgs/msg/FrameTransform", "ros2msg"),
    }


def test_foxgloves_own_decoder_decodes_every_message(ramp_log):
    # Foxglove's ROS 2 decoder (@foxglove/rosmsg + @foxglove/rosmsg2-serialization, what Foxglove
    # uses to open ros2msg/cdr channels) decodes every message of every topic, and the first /fdm
    # and /horizon messages decode to the values this project's reader returns (float64: exact)
    path, _, _ = ramp_log
    v = _node_validate(path)
    assert v["ok"], v
    assert v["decodedCounts"] == v["indexedCounts"]
    log = hlog.read_log(path)
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    first_fdm, first_hor = v["firstDecoded"]["/fdm"], v["firstDecoded"]["/horizon"]
    for name in ("t_s", "roll_rad", "tas_m_s", "altitude_m", "load_factor"):
        assert first_fdm[name] == fdm[name][0], name
    assert first_fdm["specific_force_body_m_s2"]["z"] == fdm["specific_force_body_m_s2"][0][2]
    for name in ("indicated_roll_rad", "tilt_rad", "tilt_x_rad"):
        assert first_hor[name] == hor[name][0], name
    assert hor["regime"][0] == first_hor["regime"]
    tf = v["firstDecoded"]["/tf"]
    assert tf["parent_frame_id"] == "world" and set(tf["rotation"]) == {"x", "y", "z", "w"}


def test_independent_reader_refuses_a_truncated_file(ramp_log, tmp_path):
    path, _, _ = ramp_log
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    v = _node_validate(cut)
    assert not v["ok"]


def test_ramp_cli_error_at_one_second_matches_paper_model(tmp_path):
    # `horizon ramp --c 0.05 --case a --bank-deg 25` gives E at 1 s equal to the paper
    # model's (paper.solve, c = 0.05 case a) within 1 %.
    out = tmp_path / "r.mcap"
    p = cli(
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
        str(out),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    for key in ("log", "steps", "dt_s", "roll_in_start_s", "bank_at_1s_deg", "E_1s_rad", "max_tilt_rad"):
        assert key in obj
    ref = paper_tables.reproduce_case(0.05, "a").E_1s_rad
    assert obj["E_1s_rad"] == pytest.approx(ref, rel=0.01)
    assert obj["steps"] == 600 and obj["dt_s"] == pytest.approx(1 / 120)
    # bank at 1 s: eq. (5) at t = 1 s with c = 0.05 (the ramp reaches 25 deg at 1.044 s)
    assert obj["bank_at_1s_deg"] == pytest.approx(math.degrees(paper.bank_rad(1.0, 0.05, "a")), abs=1e-6)
    info = cli("info", str(out), "--json")
    assert info.returncode == 0, info.stderr
    d = json.loads(info.stdout)
    assert d["summary"]["E_1s_rad"] == obj["E_1s_rad"]
    assert d["status"] == "complete"
    assert not list(tmp_path.glob("*.partial"))


def test_ramp_minutes_and_left(tmp_path):
    out = tmp_path / "l.mcap"
    p = cli(
        "ramp",
        "--c",
        "0.04",
        "--case",
        "b",
        "--bank-deg",
        "20",
        "--left",
        "--duration-s",
        "180",
        "--out",
        str(out),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["steps"] == 180 * 120
    log = read_log(out)
    assert log.topic("/fdm")["roll_rad"][-1] == pytest.approx(-math.radians(20))
    assert log.topic("/horizon")["tilt_x_rad"][-1000:].mean() < 0  # left: the gyro tilts left


def test_replay_is_bit_exact(ramp_log, tmp_path):
    path, _, _ = ramp_log
    res = replay(path)
    assert res.max_abs_diff_rad == 0.0 and res.regime_mismatches == 0 and res.same_params
    out = tmp_path / "same.mcap"
    res2 = replay(path, out_path=out)
    a, b = read_log(path), read_log(out)
    for name in hlog.HORIZON_FLOAT_FIELDS:
        np.testing.assert_array_equal(a.topic("/horizon")[name], b.topic("/horizon")[name])
    assert res2.max_abs_diff_rad == 0.0


def test_replay_with_other_parameters(ramp_log, tmp_path):
    path, _, _ = ramp_log
    out = tmp_path / "alpha5.mcap"
    p = cli("replay", str(path), "--alpha-deg", "5", "--eps-per-s", "0.1", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    obj = json.loads(p.stdout)
    assert obj["max_abs_diff_rad"] > 1e-3 and not obj["same_params"]
    log = read_log(out)
    assert log.metadata["source"] == "replay"
    parent = json.loads(log.metadata["parent"])
    assert parent["file"] == path.name and parent["source"] == "ramp" and len(parent["sha256"]) == 64
    inst = HorizonParams.from_dict(json.loads(log.metadata["instrument"]))
    assert inst.alpha_rad == pytest.approx(math.radians(5)) and inst.eps_per_s == 0.1
    # and a replay of the replay with its own parameters is bit-exact again
    assert replay(out).max_abs_diff_rad == 0.0


def _chunk_ends(path: Path) -> list[int]:
    with open(path, "rb") as fh:
        s = SeekingReader(fh).get_summary()
        return sorted(ci.chunk_start_offset + ci.chunk_length for ci in s.chunk_indexes)


def test_truncation_at_many_cut_points_recovers_every_whole_chunk(ramp_log, tmp_path):
    path, _, _ = ramp_log
    data = path.read_bytes()
    full = read_log(path)
    ends = _chunk_ends(path)
    with open(path, "rb") as fh:
        s = SeekingReader(fh).get_summary()
        per_chunk = {ci.chunk_start_offset + ci.chunk_length: ci.message_end_time for ci in s.chunk_indexes}
    rng = np.random.default_rng(1)
    cuts = sorted(set(rng.integers(200, len(data) - 1, 25).tolist()) | {ends[0] + 1, ends[3], ends[3] - 1})
    for cut in cuts:
        src = tmp_path / f"cut{cut}.mcap"
        src.write_bytes(data[:cut])
        with pytest.raises(hlog.TruncatedLogError) as ei:
            read_log(src)
        assert "messages could be read" in str(ei.value)
        complete_chunks = [e for e in ends if e <= cut]
        expect_last_ns = per_chunk[complete_chunks[-1]] if complete_chunks else None
        dst = tmp_path / f"rec{cut}.mcap"
        if expect_last_ns is None:
            rep = hlog.recover(src, dst)
            assert rep.messages == 0
            continue
        rep = hlog.recover(src, dst)
        rec = read_log(dst)
        n_expect = int(np.count_nonzero(full.log_time_ns["/fdm"] <= expect_last_ns))
        assert len(rec.topic("/fdm")["t_s"]) == n_expect, cut
        assert len(rec.topic("/horizon")["t_s"]) == n_expect
        assert rep.messages == 4 * n_expect
        np.testing.assert_array_equal(
            rec.topic("/horizon")["tilt_rad"], full.topic("/horizon")["tilt_rad"][:n_expect]
        )
        assert rec.status == "incomplete" and "truncated" in rec.metadata["reason"]
        assert float(rec.metadata["stopped_at_s"]) == pytest.approx(expect_last_ns / NS_PER_S)
        # and the recovered log replays bit for bit
        assert replay(dst).max_abs_diff_rad == 0.0


def test_cli_on_truncated_and_bad_files(ramp_log, tmp_path):
    path, _, _ = ramp_log
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size * 2 // 3])
    for cmd in (("info", str(cut)), ("replay", str(cut))):
        p = cli(*cmd)
        assert p.returncode == 2
        line = p.stderr.strip()
        assert len(line.splitlines()) == 1 and "Traceback" not in line
        assert "messages could be read" in line and "up to t =" in line
    fixed = tmp_path / "fixed.mcap"
    p = cli("recover", str(cut), "--out", str(fixed))
    assert p.returncode == 0 and "saved" in p.stdout
    assert cli("info", str(fixed)).returncode == 0

    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    text = tmp_path / "text.mcap"
    text.write_text("not a log\n")
    for f, expect in (
        (empty, "empty file"),
        (text, "not an MCAP file"),
        (tmp_path / "missing.mcap", "cannot open"),
    ):
        p = cli("info", str(f))
        assert p.returncode == 2 and expect in p.stderr and "Traceback" not in p.stderr


def test_newer_schema_and_missing_fdm_are_clear_errors(ramp_log, tmp_path):
    path, _, _ = ramp_log
    newer = tmp_path / "newer.mcap"
    rewrite_log(path, newer, run_patch={"schema_version": 99}, meta_patch={"schema_version": "99"})
    p = cli("info", str(newer))
    assert p.returncode == 2 and "schema version 99 is newer" in p.stderr
    nofdm = tmp_path / "nofdm.mcap"
    rewrite_log(path, nofdm, drop_topic="/fdm")
    for cmd in ("info", "replay"):
        p = cli(cmd, str(nofdm))
        assert p.returncode == 2 and "no /fdm messages" in p.stderr and "Traceback" not in p.stderr


def test_writer_refuses_a_second_writer_on_the_same_path(tmp_path):
    target = tmp_path / "x.mcap"
    run = {"source": "ramp", "dt_s": 0.01, "roll_in_start_s": 0.0, "instrument": HorizonParams().to_dict()}
    w1 = hlog.LogWriter(target, run)
    with pytest.raises(UserInputError, match="another run is writing it"):
        hlog.LogWriter(target, run)
    w1.close()
    assert target.exists() and not hlog.partial_path(target).exists()


def test_interrupted_run_is_a_finished_log_marked_incomplete(tmp_path):
    target = tmp_path / "x.mcap"
    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=10.0)
    from horizon_plugin.instrument.gyro import GyroHorizon
    from horizon_plugin.loop.runner import step_instrument

    gh = GyroHorizon()
    with (
        pytest.raises(KeyboardInterrupt),
        hlog.LogWriter(target, ramp.run_description(spec, HorizonParams())) as w,
    ):
        for k, s in enumerate(ramp.samples(spec)):
            w.write_block(k, np.array([step_row(s, step_instrument(gh, k, spec.dt_s, s))]))
            if k == 500:
                raise KeyboardInterrupt
    log = read_log(target)
    assert log.status == "incomplete" and log.metadata["reason"] == "interrupted"
    assert float(log.metadata["stopped_at_s"]) == pytest.approx(500 * spec.dt_s)
    assert len(log.topic("/fdm")["t_s"]) == 501


CHILD = textwrap.dedent("""
    import os, sys
    from horizon_plugin.paper import ramp
    from horizon_plugin import log as hlog
    from horizon_plugin.instrument.gyro import GyroHorizon, HorizonParams
    from horizon_plugin.loop.runner import step_instrument
    from horizon_plugin.instrument.rows import step_row
    import numpy as np
    target, progress = sys.argv[1], sys.argv[2]
    spec = ramp.RampSpec(0.05, 'a', 25.0, duration_s=3600.0)
    gh = GyroHorizon()
    fd = os.open(progress, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    w = hlog.LogWriter(target, ramp.run_description(spec, HorizonParams()))
    for k, s in enumerate(ramp.samples(spec)):
        w.write_block(k, np.array([step_row(s, step_instrument(gh, k, spec.dt_s, s))]))
        os.pwrite(fd, repr(s.t_s).ljust(32).encode(), 0)
""")


def test_killed_writer_loses_at_most_the_last_second(tmp_path):
    target = tmp_path / "long.mcap"
    progress = tmp_path / "progress"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(target), str(progress)])
    try:
        # killed once it has written 8.7 s of steps (past eight 1 s chunks, inside the ninth)
        deadline = time.time() + 120
        while not (progress.exists() and progress.read_text().strip() and float(progress.read_text()) > 8.7):
            assert time.time() < deadline and child.poll() is None, "the writer never reached 8.7 s"
            time.sleep(0.01)
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    reached = float(progress.read_text())
    assert not target.exists()  # never renamed: it was not finished
    partial = hlog.partial_path(target)
    p = cli("info", str(partial))
    assert p.returncode == 2 and "truncated" in p.stderr
    rep = hlog.recover(partial, tmp_path / "fixed.mcap")
    assert rep.last_time_s >= reached - 1.0 - 2 / 120, (rep.last_time_s, reached)
    assert read_log(tmp_path / "fixed.mcap").status == "incomplete"


def test_json_log_is_deterministic_and_decodes_to_the_values_written(tmp_path):
    # the JSON encoding (logs written before the binary one stay writable): the same steps written
    # twice give the same file byte for byte (two outputs of this run, so no stored hash of float
    # output that holds on one CPU only), and every field decodes to the float written (orjson's
    # shortest round-trip repr: tolerance zero)
    import io

    from horizon_plugin.instrument.gyro import GyroHorizon
    from horizon_plugin.loop.runner import step_instrument

    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=3.0)
    samples = list(ramp.samples(spec))

    def write() -> tuple[bytes, list]:
        gh = GyroHorizon(HorizonParams())
        buf = io.BytesIO()
        w = hlog.LogWriter(None, ramp.run_description(spec, HorizonParams()), stream=buf, encoding="json")
        outs = []
        for k, s in enumerate(samples):
            outs.append(step_instrument(gh, k, spec.dt_s, s))
            w.write_block(k, np.array([step_row(s, outs[-1])]))
        w.close()
        return buf.getvalue(), outs

    (a, outs), (b, _) = write(), write()
    assert a == b
    path = tmp_path / "json.mcap"
    path.write_bytes(a)
    log = read_log(path)
    assert {c.message_encoding for c in hlog.scan(path).channels.values()} == {"json"}
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    assert len(fdm["t_s"]) == len(samples) == spec.steps + 1
    for name in ("t_s", "roll_rad", "pitch_rad", "turn_rate_rad_s", "tas_m_s"):
        np.testing.assert_array_equal(fdm[name], [getattr(s, name) for s in samples], err_msg=name)
    for name in ("indicated_roll_rad", "roll_error_rad", "tilt_rad", "tilt_x_rad", "tilt_y_rad"):
        np.testing.assert_array_equal(hor[name], [getattr(o, name) for o in outs], err_msg=name)


def test_cdr_log_decodes_with_mcap_ros2_to_the_readers_values(ramp_log):
    # a standard reader (mcap with mcap-ros2-support) decodes every message of a CDR log from its
    # ros2msg schemas, to the values the project's reader gives as numpy columns
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path, _col, _spec = ramp_log
    log = read_log(path)
    assert log.metadata["schema_version"] == "2"
    fdm, hor, tf = log.topic("/fdm"), log.topic("/horizon"), log.topic("/tf")
    seen = {"/fdm": 0, "/horizon": 0, "/tf": 0}
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, ch, msg, m in reader.iter_decoded_messages():
            i = seen[ch.topic]
            seen[ch.topic] += 1
            assert schema.encoding == "ros2msg" and ch.message_encoding == "cdr"
            assert msg.log_time == msg.publish_time == log.log_time_ns[ch.topic][i]
            if ch.topic == "/fdm":
                for k in ("t_s", "roll_rad", "heading_rad", "turn_rate_rad_s", "load_factor"):
                    assert getattr(m, k) == fdm[k][i], k
                f = m.specific_force_body_m_s2
                assert [f.x, f.y, f.z] == fdm["specific_force_body_m_s2"][i].tolist()
                assert m.has_controls is False  # ramps have no controls
            elif ch.topic == "/horizon":
                for k in ("t_s", *hlog.HORIZON_FLOAT_FIELDS):
                    assert getattr(m, k) == hor[k][i], k
                assert m.regime == hor["regime"][i]
                assert m.tumbled == hor["tumbled"][i]
                s = m.spin_axis
                assert [s.x, s.y, s.z] == hor["spin_axis"][i].tolist()
            else:
                assert schema.name == "foxglove_msgs/msg/FrameTransform"
                assert m.parent_frame_id == "world" and m.child_frame_id == tf["child_frame_id"][i]
                assert m.timestamp.sec * NS_PER_S + m.timestamp.nanosec == msg.log_time
                q = m.rotation
                assert [q.x, q.y, q.z, q.w] == [tf[f"rotation.{a}"][i] for a in "xyzw"]
    assert seen == log.message_counts


def test_json_logs_still_read_replay_and_recover(tmp_path, ramp_log):
    # logs written before the binary format (JSON, schema version 1) keep working
    _path, col, spec = ramp_log
    old = tmp_path / "old.mcap"
    with hlog.LogWriter(old, ramp.run_description(spec, HorizonParams()), encoding="json") as w:
        for k, (s, o) in enumerate(zip(col.fdm, col.out)):
            w.write_block(k, np.array([step_row(s, o)]))
    log = read_log(old)
    assert log.metadata["schema_version"] == "1" and log.run["schema_version"] == 1
    new = read_log(_path)
    for t in ("/fdm", "/horizon"):
        for k, v in new.topic(t).items():
            assert np.array_equal(log.topic(t)[k], v, equal_nan=v.dtype.kind == "f"), (t, k)
    res = replay(old, out_path=tmp_path / "re.mcap")
    assert res.max_abs_diff_rad == 0.0
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(old.read_bytes()[: old.stat().st_size * 2 // 3])
    rep = hlog.recover(cut, tmp_path / "fixed.mcap")
    fixed = read_log(tmp_path / "fixed.mcap")
    assert rep.messages > 0 and fixed.metadata["schema_version"] == "1"
    assert {c.message_encoding for c in hlog.scan(tmp_path / "fixed.mcap").channels.values()} == {"json"}


def test_binary_logs_from_before_the_suction_field_still_read_and_replay(tmp_path, ramp_log):
    # a CDR log as written before /fdm gained suction_inhg (165-byte records: the same layout
    # without the last field, its schema text without it): read with the suction NaN, every other
    # column equal, replayed exactly
    from mcap.writer import Writer

    from horizon_plugin.log import cdr

    src, _col, _spec = ramp_log
    res = hlog.scan(src)
    v1_text = cdr.FDM_MSG.replace(
        "# suction of the instrument's air supply, inHg; NaN where the aircraft has no vacuum system\n"
        "float64 suction_inhg\n",
        "",
    )
    assert v1_text != cdr.FDM_MSG
    old = tmp_path / "v1.mcap"
    with open(old, "wb") as fh:
        w = Writer(fh)
        w.start(profile="horizon_plugin", library="test")
        sch = {
            sid: w.register_schema(
                s.name, s.encoding, v1_text.encode() if s.name == cdr.FDM_SCHEMA_NAME else s.data
            )
            for sid, s in res.schemas.items()
        }
        chans = {
            cid: w.register_channel(c.topic, c.message_encoding, sch[c.schema_id])
            for cid, c in res.channels.items()
        }
        for a in res.attachments:
            w.add_attachment(0, 0, a.name, a.media_type, a.data)
        for m in res.messages:
            topic = res.channels[m.channel_id].topic
            data = m.data[: cdr.FDM_DTYPE_V1.itemsize] if topic == "/fdm" else m.data
            w.add_message(chans[m.channel_id], m.log_time, data, m.publish_time)
        for md in res.metadata:
            w.add_metadata(md.name, md.metadata)
        w.finish()
    a, b = read_log(old).topic("/fdm"), read_log(src).topic("/fdm")
    assert cdr.FDM_DTYPE_V1.itemsize == 165 and np.isnan(a["suction_inhg"]).all()
    for k, v in b.items():
        assert np.array_equal(a[k], v, equal_nan=v.dtype.kind == "f"), k
    assert replay(old).max_abs_diff_rad == 0.0


def test_a_json_log_keeps_an_optional_field_measured_in_its_middle_only(tmp_path):
    # JSON messages carry the suction only where it was measured: the reader takes the field from
    # every message, not only the first and last (review finding)
    spec = ramp.RampSpec(0.05, "a", 25.0, duration_s=0.05, lead_in_s=0.0)
    from horizon_plugin.instrument.gyro import GyroHorizon
    from horizon_plugin.loop.runner import step_instrument

    gh = GyroHorizon()
    suction = [math.nan, 4.0, 3.0, math.nan, 2.5, math.nan, math.nan]
    path = tmp_path / "j.mcap"
    with hlog.LogWriter(path, ramp.run_description(spec, HorizonParams()), encoding="json") as w:
        for k, s in enumerate(ramp.samples(spec)):
            s = s._replace(suction_inhg=suction[k])
            w.write_block(k, np.array([step_row(s, step_instrument(gh, k, spec.dt_s, s))]))
    got = read_log(path).topic("/fdm")["suction_inhg"]
    np.testing.assert_array_equal(got, np.array(suction[: len(got)]))
    assert len(got) == 7
