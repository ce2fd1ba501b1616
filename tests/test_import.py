"""``horizon import``: PX4 ULog and ROS 2 MCAP flights through the instrument.

Each format's frames and signs are checked with a known attitude and a known specific force
written in that format's own convention (scipy's rotations, not the importer's quaternion code);
a JSBSim run written as a ROS 2 Imu recording imports back to that run's /horizon within 1e-6 rad;
the two real PX4 logs (tests/data/flight_logs, copied from the shared data with their licence)
import and replay bit-exactly; bad input is refused in one
line with exit status 2 and nothing left behind."""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest
from flight_files import (
    F_FLU_FRD,
    UlogTopic,
    px4_flight,
    truth_to_px4,
    truth_to_ros,
    write_imu_mcap,
    write_ulog,
)
from helpers import REPO, SCRIPTS, cli

from horizon_plugin import log as hlog

FLIGHT_LOGS = REPO / "tests" / "data" / "flight_logs"
needs_logs = pytest.mark.skipif(
    not (FLIGHT_LOGS / "sample_log_small.ulg").exists(), reason=f"no real PX4 logs at {FLIGHT_LOGS}"
)

#: A known attitude (roll 20, pitch 5, heading 30 deg), specific force and body rates (FRD).
ROLL, PITCH, HEADING = math.radians(20.0), math.radians(5.0), math.radians(30.0)
F_FRD = np.array([1.0, 2.0, -9.0])
W_FRD = np.array([0.01, 0.02, 0.03])


def _import(*args: str) -> tuple[dict, hlog.LogData]:
    p = cli("import", *args, "--json")
    assert p.returncode == 0, p.stderr
    out = args[args.index("--out") + 1]
    return json.loads(p.stdout), hlog.read_log(out)


def _constant(n: int, v: np.ndarray) -> np.ndarray:
    return np.tile(v, (n, 1))


def _known_ulog(path: Path, n: int = 500, rate_hz: float = 250.0, att_every: int = 5) -> None:
    t_us = 5_000_000 + np.arange(n, dtype=np.int64) * int(1e6 / rate_hz)
    q = truth_to_px4(np.full(n, ROLL), np.full(n, PITCH), np.full(n, HEADING))
    px4_flight(path, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q, att_every=att_every)


def test_px4_known_attitude_and_specific_force_come_through(tmp_path):
    # PX4: FRD body, NED earth, q = (w, x, y, z) FRD -> NED, accelerometer sign as the project's:
    # no conversion, only float32 rounding (ULog stores float)
    src = tmp_path / "known.ulg"
    _known_ulog(src)
    out = tmp_path / "known.mcap"
    s, log = _import(str(src), "--out", str(out))
    fdm = log.topic("/fdm")
    f32 = 2e-6
    assert np.allclose(fdm["roll_rad"], ROLL, atol=f32) and np.allclose(fdm["pitch_rad"], PITCH, atol=f32)
    assert np.allclose(fdm["heading_rad"], HEADING, atol=f32)
    assert np.allclose(fdm["specific_force_body_m_s2"], F_FRD, atol=1e-6)
    assert np.allclose(np.column_stack([fdm[k] for k in ("p_rad_s", "q_rad_s", "r_rad_s")]), W_FRD, atol=1e-9)
    psi_dot = (W_FRD[1] * math.sin(ROLL) + W_FRD[2] * math.cos(ROLL)) / math.cos(PITCH)
    assert np.allclose(fdm["turn_rate_rad_s"], psi_dot, atol=1e-8)
    assert np.allclose(fdm["load_factor"], 9.0 / 9.80665)
    # 500 IMU samples at 250 Hz, the attitude at 50 Hz (samples 0, 5, ..., 495): the time both cover,
    # 1.98 s, 495 steps of 4 ms (nothing extrapolated past the last attitude sample)
    assert s["steps"] == 495 and s["dt_s"] == pytest.approx(0.004) and s["duration_s"] == pytest.approx(1.98)
    assert s["start_time_s"] == pytest.approx(5.0)
    for k in ("max_tilt_rad", "largest_roll_error_rad", "largest_pitch_error_rad", "largest_roll_error_t_s"):
        assert math.isfinite(s[k])
    assert s["largest_roll_rad"] == pytest.approx(ROLL, abs=f32)
    run = json.loads(log.attachments["run.json"])
    assert run["source"] == "import" and run["format"] == "ulog" and run["file"] == "known.ulg"
    assert run["sha256"] == hashlib.sha256(src.read_bytes()).hexdigest()
    assert run["topics"]["attitude"] == "vehicle_attitude.q"
    assert run["topics"]["body_rates"] == "sensor_combined.gyro_rad"
    assert "as the project's" in run["frames"]["body"] and run["start_time_s"] == pytest.approx(5.0)
    assert log.attachments["known.ulg"] == src.read_bytes()
    assert log.metadata["source"] == "import"


def test_ros_known_attitude_and_specific_force_come_through(tmp_path):
    # ROS: FLU body, ENU world, q = (x, y, z, w); specific force in FLU (at rest about +9.8 up):
    # converted to FRD/NED exactly (float64)
    n = 400
    t_ns = 1_700_000_000_000_000_000 + np.arange(n, dtype=np.int64) * 5_000_000  # 200 Hz, epoch stamps
    q = truth_to_ros(np.full(n, ROLL), np.full(n, PITCH), np.full(n, HEADING))
    src = tmp_path / "known.mcap"
    write_imu_mcap(src, t_ns, _constant(n, F_FLU_FRD @ W_FRD), _constant(n, F_FLU_FRD @ F_FRD), q)
    s, log = _import(str(src), "--out", str(tmp_path / "out.mcap"))
    fdm = log.topic("/fdm")
    assert np.allclose(fdm["roll_rad"], ROLL, atol=1e-12) and np.allclose(fdm["pitch_rad"], PITCH, atol=1e-12)
    assert np.allclose(fdm["heading_rad"], HEADING, atol=1e-12)
    assert np.allclose(fdm["specific_force_body_m_s2"], F_FRD, atol=1e-12)
    assert np.allclose(fdm["q_rad_s"], W_FRD[1], atol=1e-15) and np.allclose(
        fdm["r_rad_s"], W_FRD[2], atol=1e-15
    )
    assert s["steps"] == n - 1 and s["dt_s"] == pytest.approx(0.005)
    run = json.loads(log.attachments["run.json"])
    assert run["format"] == "mcap" and run["topics"]["attitude"] == "/imu orientation"
    assert run["start_time_ns"] == int(t_ns[0]) and "header.stamp" in run["clock"]
    assert "FLU" in run["frames"]["body"] and "ENU" in run["frames"]["earth"]


def test_ros_level_at_rest_reads_the_projects_accelerometer_sign(tmp_path):
    # REP-145: an IMU at rest reads +9.81 along FLU z; the project's level flight is (0, 0, -9.8) FRD
    n = 100
    t_ns = np.arange(n, dtype=np.int64) * 10_000_000
    q = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))  # FLU = ENU: facing east, level
    src = tmp_path / "rest.mcap"
    write_imu_mcap(src, t_ns, np.zeros((n, 3)), _constant(n, np.array([0.0, 0.0, 9.81])), q)
    _, log = _import(str(src), "--out", str(tmp_path / "rest_out.mcap"))
    fdm = log.topic("/fdm")
    assert np.allclose(fdm["specific_force_body_m_s2"], [0.0, 0.0, -9.81])
    assert np.allclose(fdm["heading_rad"], math.pi / 2) and np.allclose(fdm["roll_rad"], 0.0, atol=1e-15)
    assert np.allclose(log.topic("/horizon")["tilt_rad"], 0.0, atol=1e-12)


def test_ros_attitude_from_a_pose_topic(tmp_path):
    # the Imu gives no orientation (covariance[0] = -1): the attitude comes from a PoseStamped
    n = 300
    t_ns = np.arange(n, dtype=np.int64) * 4_000_000
    tp = t_ns[::10]
    qp = truth_to_ros(np.full(len(tp), ROLL), np.full(len(tp), PITCH), np.full(len(tp), HEADING))
    src = tmp_path / "pose.mcap"
    write_imu_mcap(
        src,
        t_ns,
        _constant(n, F_FLU_FRD @ W_FRD),
        _constant(n, F_FLU_FRD @ F_FRD),
        None,
        pose=("/pose", tp, qp),
    )
    _, log = _import(str(src), "--out", str(tmp_path / "pose_out.mcap"))
    fdm = log.topic("/fdm")
    assert np.allclose(fdm["roll_rad"], ROLL, atol=1e-12) and np.allclose(
        fdm["heading_rad"], HEADING, atol=1e-12
    )
    assert np.allclose(fdm["altitude_m"], 100.0)
    run = json.loads(log.attachments["run.json"])
    assert run["topics"]["attitude"] == "/pose pose orientation"
    # --attitude-topic names it explicitly; a topic of the wrong type is refused
    _import(str(src), "--out", str(tmp_path / "named.mcap"), "--attitude-topic", "/pose")
    bad = cli("import", str(src), "--out", str(tmp_path / "x.mcap"), "--attitude-topic", "/nope")
    assert bad.returncode == 2 and "no topic '/nope'" in bad.stderr


def test_heading_rate_from_body_rates_and_from_the_attitude_agree_in_a_steady_turn(tmp_path):
    # a coordinated level turn: bank 30 deg, heading rate 0.1 rad/s, p = 0, q = w sin(phi), r = w cos(phi)
    n, dt = 2000, 0.005
    t = np.arange(n) * dt
    phi, omega = math.radians(30.0), 0.1
    heading = np.mod(1.0 + omega * t, 2 * math.pi)
    q = truth_to_ros(np.full(n, phi), np.zeros(n), heading)
    w_frd = np.array([0.0, omega * math.sin(phi), omega * math.cos(phi)])
    f_frd = np.array([0.0, 0.0, -9.80665 / math.cos(phi)])
    src = tmp_path / "turn.mcap"
    write_imu_mcap(
        src,
        (t * 1e9).round().astype(np.int64),
        _constant(n, F_FLU_FRD @ w_frd),
        _constant(n, F_FLU_FRD @ f_frd),
        q,
    )
    _, a = _import(str(src), "--out", str(tmp_path / "a.mcap"))
    _, b = _import(str(src), "--out", str(tmp_path / "b.mcap"), "--heading-rate", "attitude")
    assert np.allclose(a.topic("/fdm")["turn_rate_rad_s"], omega, atol=1e-12)
    assert np.allclose(b.topic("/fdm")["turn_rate_rad_s"], omega, atol=1e-9)
    assert "Euler kinematics" in json.loads(a.attachments["run.json"])["heading_rate"]
    # the same inputs: the two instruments agree
    assert np.max(np.abs(a.topic("/horizon")["tilt_rad"] - b.topic("/horizon")["tilt_rad"])) < 1e-9


def test_a_jsbsim_run_written_as_a_ros2_imu_log_imports_back_to_its_horizon(tmp_path):
    run_log = tmp_path / "jsb.mcap"
    p = cli(
        "run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--duration-s", "12", "--out", str(run_log)
    )
    assert p.returncode == 0, p.stderr
    orig = hlog.read_log(run_log)
    fdm = orig.topic("/fdm")
    t_ns = 1_700_000_000_000_000_000 + np.round(fdm["t_s"] * 1e9).astype(np.int64)
    w = np.column_stack([fdm["p_rad_s"], fdm["q_rad_s"], fdm["r_rad_s"]])
    q = truth_to_ros(fdm["roll_rad"], fdm["pitch_rad"], fdm["heading_rad"])
    src = tmp_path / "jsb_imu.mcap"
    write_imu_mcap(src, t_ns, w @ F_FLU_FRD, fdm["specific_force_body_m_s2"] @ F_FLU_FRD, q)
    s, imp = _import(str(src), "--out", str(tmp_path / "imported.mcap"))
    a, b = orig.topic("/horizon"), imp.topic("/horizon")
    assert len(b["t_s"]) == len(a["t_s"])
    for k in ("indicated_roll_rad", "indicated_pitch_rad", "tilt_rad", "roll_error_rad", "pitch_error_rad"):
        diff = float(np.max(np.abs(a[k] - b[k])))
        assert diff < 1e-6, (k, diff)
    assert s["max_tilt_rad"] == pytest.approx(float(np.max(a["tilt_rad"])), abs=1e-6)
    # JSBSim's heading rate is the Euler kinematics of its body rates: the importer's reproduces it
    assert np.max(np.abs(imp.topic("/fdm")["turn_rate_rad_s"] - fdm["turn_rate_rad_s"])) < 1e-6
    # the imported log replays bit-exactly; beside a replay with another erection constant it opens
    # in the study's comparison figures
    imported = tmp_path / "imported.mcap"
    rep = cli("replay", str(imported), "--out", str(tmp_path / "eps02.mcap"), "--eps-per-s", "0.2", "--json")
    assert rep.returncode == 0, rep.stderr
    same = cli("replay", str(imported), "--json")
    assert json.loads(same.stdout)["max_abs_diff_rad"] == 0.0
    cmp = cli("compare", str(imported), str(tmp_path / "eps02.mcap"), "--out", str(tmp_path / "cmp"))
    assert cmp.returncode == 0, cmp.stderr
    assert {p.name for p in (tmp_path / "cmp").iterdir()} >= {"report.md", "eps02_whole.png", "eps02_xy.png"}


def test_a_gap_splits_the_flight_and_nothing_is_interpolated_across_it(tmp_path):
    n = 1000
    t_us = np.arange(n, dtype=np.int64) * 4000
    t_us[600:] += 100_000  # a 0.1 s gap (26 periods) after sample 599
    q = truth_to_px4(np.full(n, ROLL), np.full(n, PITCH), np.full(n, HEADING))
    src = tmp_path / "gap.ulg"
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q, dropouts=[(int(t_us[599]), 100)])
    s, log = _import(str(src), "--out", str(tmp_path / "longest.mcap"))
    assert s["segment"] == 0 and len(s["segments"]) == 2 and s["steps"] == 599
    split = [g for g in s["gaps"] if g["split"]]
    assert split and all(g["start_s"] == pytest.approx(599 * 0.004) for g in split)
    assert split[0]["duration_s"] == pytest.approx(0.104)
    assert s["dropouts"] == [{"t_s": pytest.approx(599 * 0.004), "duration_s": pytest.approx(0.1)}]
    assert json.loads(log.attachments["run.json"])["gaps"] == s["gaps"]
    s1, _ = _import(str(src), "--out", str(tmp_path / "second.mcap"), "--segment", "1")
    assert s1["segment"] == 1 and s1["steps"] == 399
    assert s1["start_time_s"] == pytest.approx(600 * 0.004 + 0.1)
    bad = cli("import", str(src), "--out", str(tmp_path / "x.mcap"), "--segment", "5")
    assert bad.returncode == 2 and "--segment 5" in bad.stderr


def test_the_rate_option_and_the_cap(tmp_path):
    # a 500 Hz IMU is resampled to 250 Hz by default, and to what --rate-hz asks
    n = 1000
    t_us = np.arange(n, dtype=np.int64) * 2000
    q = truth_to_px4(np.full(n, ROLL), np.full(n, PITCH), np.full(n, HEADING))
    src = tmp_path / "fast.ulg"
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q)
    s, _ = _import(str(src), "--out", str(tmp_path / "a.mcap"))
    assert s["rate_hz"] == pytest.approx(250.0) and s["imu_rate_hz"] == pytest.approx(500.0)
    s, _ = _import(str(src), "--out", str(tmp_path / "b.mcap"), "--rate-hz", "100")
    assert s["dt_s"] == pytest.approx(0.01) and s["steps"] == 199
    bad = cli("import", str(src), "--out", str(tmp_path / "c.mcap"), "--rate-hz", "5")
    assert bad.returncode == 2 and "--rate-hz" in bad.stderr


def test_instrument_options_apply_and_replay(tmp_path):
    src = tmp_path / "known.ulg"
    _known_ulog(src)
    out = tmp_path / "opts.mcap"
    _, log = _import(
        str(src), "--out", str(out), "--position", "0.5,0,-0.2", "--inertial-rotation", "--latitude-deg", "35"
    )
    inst = json.loads(log.attachments["run.json"])["instrument"]
    assert inst["position_m"] == [0.5, 0.0, -0.2] and inst["inertial_rotation"] is True
    rep = cli("replay", str(out), "--json")
    assert rep.returncode == 0 and json.loads(rep.stdout)["max_abs_diff_rad"] == 0.0
    # what only a flown aircraft resolves is refused in one line
    for args in (("--position", "HORIZON"), ("--inertial-rotation",)):
        p = cli("import", str(src), "--out", str(tmp_path / "x.mcap"), *args)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_a_large_file_is_hashed_not_attached(tmp_path, monkeypatch):
    from horizon_plugin.importers import flight_import

    src = tmp_path / "known.ulg"
    _known_ulog(src)
    monkeypatch.setattr(flight_import, "ATTACH_MAX_BYTES", 1000)
    r = flight_import.import_flight(src, tmp_path / "out.mcap")
    log = hlog.read_log(tmp_path / "out.mcap")
    run = json.loads(log.attachments["run.json"])
    assert not r.attached and not run["file_attached"] and sorted(log.attachments) == ["run.json"]
    assert run["sha256"] == hashlib.sha256(src.read_bytes()).hexdigest()


@needs_logs
@pytest.mark.parametrize("name", ["sample_log_small.ulg", "sample_px4_events.ulg"])
def test_the_real_px4_logs_import_replay_bit_exactly_and_open(tmp_path, name):
    out = tmp_path / "flight.mcap"
    s, log = _import(str(FLIGHT_LOGS / name), "--out", str(out))
    fdm = log.topic("/fdm")
    # the README of the logs: near level (roll <= 1.1 deg); level flight reads about (0, 0, -9.8)
    assert abs(s["largest_roll_rad"]) < math.radians(1.2)
    assert np.median(fdm["specific_force_body_m_s2"][:, 2]) == pytest.approx(-9.7, abs=0.2)
    assert s["max_tilt_rad"] < math.radians(0.5)
    if name == "sample_log_small.ulg":
        # a 0.16 s pause after the first sample of every topic, and the recorder's dropout
        assert any(g["split"] and g["duration_s"] > 0.15 for g in s["gaps"]) and s["dropouts"]
    rep = cli("replay", str(out), "--json")
    assert rep.returncode == 0, rep.stderr
    assert json.loads(rep.stdout)["max_abs_diff_rad"] == 0.0
    info = cli("info", str(out), "--json")
    assert info.returncode == 0 and json.loads(info.stdout)["source"] == "import"
    frames = cli("frames", str(out), "--at", "2", "--out", str(tmp_path / "faces"))
    assert frames.returncode == 0, frames.stderr
    # Foxglove's own reader and ROS 2 decoder (tools/mcap_validate) read every message
    validator = REPO / "tools" / "mcap_validate"
    if shutil.which("node") and (validator / "node_modules").exists():
        v = subprocess.run(
            ["node", str(validator / "validate.mjs"), str(out)], capture_output=True, text=True, timeout=120
        )
        res = json.loads(v.stdout)
        assert res["ok"] and res["decodedCounts"] == res["indexedCounts"] == res["statisticsCounts"], res
    elif os.environ.get("CI"):
        pytest.fail(
            "the independent MCAP validator is not installed (.ci/run runs npm ci in tools/mcap_validate)"
        )


# -- bad input: one line naming the file, exit 2, nothing left behind --------------------------
def _refused(tmp_path: Path, src: Path, *expected: str, args: tuple[str, ...] = ()) -> None:
    out = tmp_path / "out" / "flight.mcap"
    out.parent.mkdir(exist_ok=True)
    p = cli("import", str(src), "--out", str(out), *args)
    assert p.returncode == 2, (p.returncode, p.stderr)
    line = p.stderr.strip()
    assert len(line.splitlines()) == 1 and str(src) in line, line
    for e in expected:
        assert e in line, line
    assert p.stdout == ""
    assert list(out.parent.iterdir()) == [], list(out.parent.iterdir())


def test_an_unknown_format_is_refused(tmp_path):
    src = tmp_path / "flight.csv"
    src.write_text("t,roll\n0,0\n")
    _refused(tmp_path, src, "unknown format", "ULog", "MCAP")


def test_a_ulog_without_an_imu_or_an_attitude_is_refused(tmp_path):
    n = 50
    t_us = np.arange(n, dtype=np.int64) * 4000
    q = truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n))
    no_imu = tmp_path / "no_imu.ulg"
    write_ulog(
        no_imu,
        [
            UlogTopic(
                "vehicle_attitude",
                [("uint64_t", "timestamp", 0), ("float", "q", 4)],
                {"timestamp": t_us, "q": q},
            )
        ],
    )
    _refused(tmp_path, no_imu, "no IMU", "sensor_combined")
    no_att = tmp_path / "no_att.ulg"
    px4_flight(no_att, t_us, _constant(n, W_FRD), _constant(n, F_FRD), None)
    _refused(tmp_path, no_att, "no attitude", "vehicle_attitude")


def test_an_mcap_without_an_imu_or_an_attitude_is_refused(tmp_path):
    # one of this project's own logs: MCAP, but no sensor_msgs/msg/Imu
    ramp = tmp_path / "ramp.mcap"
    p = cli("ramp", "--c", "0.05", "--case", "b", "--bank-deg", "20", "--duration-s", "3", "--out", str(ramp))
    assert p.returncode == 0, p.stderr
    _refused(tmp_path, ramp, "no IMU", "sensor_msgs/msg/Imu", "/fdm")
    n = 50
    t_ns = np.arange(n, dtype=np.int64) * 4_000_000
    src = tmp_path / "no_orientation.mcap"
    write_imu_mcap(src, t_ns, np.zeros((n, 3)), _constant(n, np.array([0.0, 0.0, 9.8])), None)
    _refused(tmp_path, src, "no attitude", "--attitude-topic")


def test_nan_samples_are_refused(tmp_path):
    n = 50
    t_us = np.arange(n, dtype=np.int64) * 4000
    q = truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n))
    gyro = _constant(n, W_FRD)
    gyro[17, 1] = np.nan
    src = tmp_path / "nan.ulg"
    px4_flight(src, t_us, gyro, _constant(n, F_FRD), q)
    _refused(tmp_path, src, "sensor_combined.gyro_rad sample 17", "expected finite numbers")
    accel = _constant(n, np.array([0.0, 0.0, 9.8]))
    accel[3, 2] = np.inf
    mc = tmp_path / "nan.mcap"
    write_imu_mcap(mc, t_us * 1000, np.zeros((n, 3)), accel, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    _refused(tmp_path, mc, "/imu linear_acceleration sample 3", "expected finite numbers")


def test_timestamps_that_go_back_are_refused(tmp_path):
    n = 50
    t_us = np.arange(n, dtype=np.int64) * 4000
    t_us[30] = t_us[28] - 1000
    q = truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n))
    src = tmp_path / "back.ulg"
    # the rows as recorded, the clock going back at row 30
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q, as_given=True)
    _refused(tmp_path, src, "timestamps go back", "expected increasing times")
    mc = tmp_path / "back.mcap"
    t_ns = t_us * 1000
    write_imu_mcap(
        mc, t_ns, np.zeros((n, 3)), np.zeros((n, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), as_given=True
    )
    _refused(tmp_path, mc, "/imu angular_velocity timestamps go back at sample 30")


def test_a_truncated_ulog_or_mcap_is_refused(tmp_path):
    src = tmp_path / "whole.ulg"
    _known_ulog(src)
    data = src.read_bytes()
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[: len(data) - 7])
    _refused(tmp_path, cut, "truncated ULog", "expected whole messages")
    n = 100
    mc = tmp_path / "whole.mcap"
    write_imu_mcap(
        mc,
        np.arange(n, dtype=np.int64) * 4_000_000,
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
    )
    cut_mc = tmp_path / "cut.mcap"
    cut_mc.write_bytes(mc.read_bytes()[:-200])
    _refused(tmp_path, cut_mc, "truncated MCAP", "expected a finished MCAP file")


def test_a_zero_quaternion_a_corrupt_ulog_and_streams_that_never_overlap_are_refused(tmp_path):
    n = 50
    t_us = np.arange(n, dtype=np.int64) * 4000
    q = truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n))
    q[7] = 0.0
    src = tmp_path / "zero_q.ulg"
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q)
    _refused(tmp_path, src, "vehicle_attitude.q sample 7", "expected a unit quaternion")
    # an infinite one: the same one line, no numpy warning beside it (_refused checks one line)
    q[7] = [np.inf, 0.0, 0.0, 0.0]
    inf_q = tmp_path / "inf_q.ulg"
    px4_flight(inf_q, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q)
    _refused(tmp_path, inf_q, "vehicle_attitude.q sample 7")
    # a data message for a topic never subscribed: well framed, but pyulog finds the file corrupt
    ok = tmp_path / "ok.ulg"
    px4_flight(
        ok,
        t_us,
        _constant(n, W_FRD),
        _constant(n, F_FRD),
        truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n)),
    )
    bad = tmp_path / "corrupt.ulg"
    bad.write_bytes(ok.read_bytes() + struct.pack("<HBH", 10, ord("D"), 99) + bytes(8))
    _refused(tmp_path, bad, "corrupt ULog")
    # the attitude recorded only after the IMU stopped
    t_ns = np.arange(n, dtype=np.int64) * 4_000_000
    late = tmp_path / "late.mcap"
    qp = np.tile([0.0, 0.0, 0.0, 1.0], (10, 1))
    write_imu_mcap(
        late, t_ns, np.zeros((n, 3)), np.zeros((n, 3)), None, pose=("/pose", t_ns[-1] + 10**9 + t_ns[:10], qp)
    )
    _refused(tmp_path, late, "never overlap")


def test_an_existing_output_is_refused_without_force_and_the_input_is_never_the_output(tmp_path):
    src = tmp_path / "known.ulg"
    _known_ulog(src)
    out = tmp_path / "o.mcap"
    out.write_bytes(b"mine")
    p = cli("import", str(src), "--out", str(out))
    assert p.returncode == 2 and "--force" in p.stderr and out.read_bytes() == b"mine"
    p = cli("import", str(src), "--out", str(src), "--force")
    assert p.returncode == 2 and "must differ" in p.stderr
